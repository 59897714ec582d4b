"""Existing output folders for `racesim sweep`, `racesim report` and `racesim tyre-rig`: refused without
--force (exit 2, one line naming --force), --force replaces a racesim folder whole (no old file left)
and never empties a folder racesim did not make. A sweep folder of the *same* model is resumed (its
finished points are kept: that is the documented resume, not mixing); any other sweep is refused."""

from __future__ import annotations

import json

import pytest

from racesim.cli import main
from racesim.io import outdir
from racesim.sweep.store import Store
from tests.hardening.strategies import CAR, ROOT, SCENARIO

SWEEP = ROOT / "scenarios" / "darlington_springs_sweep.yaml"


def _old_run(out, **files):
    outdir.prepare_output_dir(out, force=False)
    for name, text in files.items():
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        (out / name).write_text(text)
    outdir.finish_outputs()  # the old run ended: its marker lists these files
    return out


def _one_line_force(capsys):
    err = capsys.readouterr().err
    assert "--force" in err and err.count("\n") == 1, err
    return err


@pytest.mark.parametrize("kind", ["other_sweep", "simulate_folder"])
def test_sweep_refuses_a_folder_of_another_run(tmp_path, capsys, kind):
    if kind == "other_sweep":
        out = _old_run(tmp_path / "out", **{"sweep.json": json.dumps({"model_key": "another"}), "parts/a.json": "{}"})
    else:
        out = _old_run(tmp_path / "out", **{"summary.json": '{"complete": true}'})
    before = sorted(p.name for p in out.rglob("*"))
    assert main(["sweep", str(SWEEP), "--out", str(out)]) == 2
    _one_line_force(capsys)
    assert sorted(p.name for p in out.rglob("*")) == before


def test_sweep_force_never_empties_a_users_folder(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    assert main(["sweep", str(SWEEP), "--out", str(out), "--force"]) == 2
    assert "did not create" in capsys.readouterr().err
    assert (out / "thesis.tex").read_text() == "precious"


def test_sweep_store_force_replaces_and_resume_keeps_only_its_points(tmp_path):
    out = tmp_path / "out"
    plan = {"model_key": "m1", "key": "m1"}
    store = Store(out)
    assert store.open(plan, force=False) == {}
    store.write_part("m1", {"point": "p1", "lap_time_s": 30.0})
    store.write_part("m0", {"point": "p0", "lap_time_s": 31.0})  # another point set-up of the same model
    (out / "results.parquet").write_text("old table")
    outdir.finish_outputs()  # each open below is a run of its own
    assert set(Store(out).open(plan, force=False)) == {"p1"}  # resume: only this plan's points count
    outdir.finish_outputs()
    assert set(Store(out).open({"model_key": "m1", "key": "m1"}, force=True)) == set()
    outdir.finish_outputs()
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*")) == [".racesim-output", "parts", "sweep.json"]


@pytest.fixture(scope="module")
def sim_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim") / "run"
    assert main(["simulate", str(SCENARIO), "--laps", "1", "--out", str(out)]) == 0
    return out


@pytest.mark.slow
def test_report_existing_folder_needs_force_and_force_replaces(sim_folder, tmp_path, capsys):
    out = _old_run(tmp_path / "rep", **{"index.md": "old report", "stale_page.png": "old"})
    assert main(["report", str(sim_folder), "--out", str(out)]) == 2
    _one_line_force(capsys)
    assert (out / "index.md").read_text() == "old report"
    assert main(["report", str(sim_folder), "--out", str(out), "--force"]) == 0
    names = {p.name for p in out.iterdir()}
    assert "stale_page.png" not in names and {"index.md", "report.json", ".racesim-output"} <= names
    assert (out / "index.md").read_text() != "old report"
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("precious")
    assert main(["report", str(sim_folder), "--out", str(mine), "--force"]) == 2
    assert "did not create" in capsys.readouterr().err and (mine / "notes.txt").read_text() == "precious"


def test_tyre_rig_uses_the_marker(tmp_path, capsys):
    out = tmp_path / "rig"
    assert main(["tyre-rig", str(CAR), "--corner", "fr", "--out", str(out)]) == 0
    first = sorted(p.name for p in out.iterdir())
    assert first == [".racesim-output", "fr_curves.png", "fr_ellipse.png"]
    assert main(["tyre-rig", str(CAR), "--corner", "rr", "--out", str(out)]) == 2
    _one_line_force(capsys)
    assert sorted(p.name for p in out.iterdir()) == first  # nothing mixed in
    assert main(["tyre-rig", str(CAR), "--corner", "rr", "--out", str(out), "--force"]) == 0
    assert sorted(p.name for p in out.iterdir()) == [".racesim-output", "rr_curves.png", "rr_ellipse.png"]
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("precious")
    assert main(["tyre-rig", str(CAR), "--corner", "fr", "--out", str(mine), "--force"]) == 2
    assert (mine / "notes.txt").read_text() == "precious"


@pytest.mark.slow
def test_report_into_the_results_it_reads_is_refused(sim_folder, capsys):
    before = sorted(p.name for p in sim_folder.iterdir())
    assert main(["report", str(sim_folder), "--out", str(sim_folder), "--force"]) == 2
    assert "also an input" in capsys.readouterr().err
    assert sorted(p.name for p in sim_folder.iterdir()) == before
