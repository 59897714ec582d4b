"""Re-running into an existing output: refused without --force, a user's folder is never emptied,
--force on a racesim folder removes every old file (no mixing); fit-aero's single files are atomic."""

from __future__ import annotations

import pytest

from racesim.cli import main
from racesim.io import outdir
from tests.hardening.strategies import CAR, SCENARIO, WIND_TUNNEL

COMMANDS = {
    "demo": ["demo", str(SCENARIO)],
    "qss": ["qss", str(SCENARIO)],
    "simulate": ["simulate", str(SCENARIO)],
}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_existing_results_need_force(tmp_path, capsys, command):
    out = tmp_path / "out"
    outdir.prepare_output_dir(out, force=False)
    (out / "summary.json").write_text('{"old": true}')
    outdir.finish_outputs()
    assert main([*COMMANDS[command], "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--force" in err and err.count("\n") == 1
    assert (out / "summary.json").read_text() == '{"old": true}'


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_force_never_empties_a_users_folder(tmp_path, capsys, command):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    assert main([*COMMANDS[command], "--out", str(out), "--force"]) == 2
    assert "did not create" in capsys.readouterr().err
    assert (out / "thesis.tex").read_text() == "precious"


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_out_that_is_a_file_is_refused(tmp_path, capsys, command):
    out = tmp_path / "out"
    out.write_text("a file")
    assert main([*COMMANDS[command], "--out", str(out), "--force"]) == 2
    assert out.read_text() == "a file"


def test_folder_holding_only_the_marker_is_reusable(tmp_path):
    """A run that failed before writing anything leaves only the marker: the next run may use the folder."""
    out = outdir.prepare_output_dir(tmp_path / "out", force=False)
    outdir.finish_outputs()
    assert outdir.prepare_output_dir(out, force=False) == out
    outdir.finish_outputs()


def test_demo_force_replaces_everything(tmp_path, capsys):
    out = tmp_path / "out"
    outdir.prepare_output_dir(out, force=False)
    (out / "stale_from_old_run.csv").write_text("old")
    outdir.finish_outputs()
    assert main(["demo", str(SCENARIO), "--quick", "--out", str(out), "--force"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == [".racesim-output", "recording.rrd", "setup.json"]


def test_fit_aero_out_file_is_replaced_whole_or_not_at_all(tmp_path, capsys):
    target = tmp_path / "aero.yaml"
    target.write_text("old: content\n")
    bad = tmp_path / "bad.csv"
    bad.write_text(WIND_TUNNEL.read_text().replace("\n", "\nnan,", 1))
    assert main(["fit-aero", str(bad), "--out", str(target)]) == 2
    assert target.read_text() == "old: content\n"  # a failed fit leaves the old file as it was
    small = tmp_path / "wt.csv"
    lines = WIND_TUNNEL.read_text().splitlines(keepends=True)
    small.write_text("".join(lines[:400]))
    assert main(["fit-aero", str(small), "--out", str(target)]) == 0
    text = target.read_text()
    assert "old: content" not in text and text.rstrip().endswith(text.rstrip().splitlines()[-1])
    from racesim.io.loading import load_component

    aero = load_component("aero", str(target), file=str(CAR), key="aero")
    assert type(aero).__name__ == "PolynomialAero"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temporary left behind
