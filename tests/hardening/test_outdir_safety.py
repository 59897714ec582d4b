"""Output folders never lose what they should keep: an output folder that is also an input is refused before
anything is emptied, a second run into a folder being written stops at once, and ``--force`` removes only
the files the last run listed in its marker (a user's later file stays)."""

from __future__ import annotations

import pytest

from racesim.cli import main
from racesim.io import outdir
from tests.hardening.strategies import CAR, SCENARIO


def _rig(out, corner="fr", *extra):
    return main(["tyre-rig", str(CAR), "--corner", corner, "--out", str(out), *extra])


def test_force_removes_only_the_files_the_last_run_wrote(tmp_path, capsys):
    out = tmp_path / "rig"
    assert _rig(out) == 0
    assert outdir.written_files(out) == ["fr_curves.png", "fr_ellipse.png"]
    (out / "notes.txt").write_text("mine")
    (out / "sub").mkdir()
    (out / "sub" / "data.csv").write_text("mine too")
    assert _rig(out, "rr", "--force") == 0
    names = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert names == [".racesim-output", "notes.txt", "rr_curves.png", "rr_ellipse.png", "sub/data.csv"]
    assert outdir.written_files(out) == ["rr_curves.png", "rr_ellipse.png"]  # the kept files are not the run's
    assert _rig(out, "fl", "--force") == 0
    assert (out / "notes.txt").read_text() == "mine" and (out / "sub" / "data.csv").read_text() == "mine too"


def test_force_help_says_what_it_removes(capsys):
    with pytest.raises(SystemExit):
        main(["tyre-rig", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "removes the files that run wrote" in text and "keeps any other file" in text


def test_a_folder_whose_last_run_did_not_finish_is_not_emptied(tmp_path, capsys):
    out = tmp_path / "rig"
    out.mkdir()
    (out / outdir.MARKER).write_text(f"{outdir.HEADER}\nrun in progress (pid 1)\n")
    (out / "fr_curves.png").write_text("from a killed run, or not")
    assert _rig(out, "fr", "--force") == 2
    err = capsys.readouterr().err
    assert "did not finish" in err and str(out) in err and err.count("\n") == 1
    assert (out / "fr_curves.png").read_text() == "from a killed run, or not"


def test_a_second_run_into_a_folder_being_written_is_refused(tmp_path, capsys):
    out = tmp_path / "rig"
    outdir.prepare_output_dir(out, force=False)  # a run in progress (it holds the folder's lock)
    try:
        (out / "summary.json").write_text("{}")
        assert _rig(out, "fr", "--force") == 2
        err = capsys.readouterr().err
        assert "another racesim run is writing into this output folder" in err and str(out) in err
        assert (out / "summary.json").read_text() == "{}"
    finally:
        outdir.finish_outputs()
    assert _rig(out, "fr", "--force") == 0  # once it has finished, the folder is free
    assert not (out / "summary.json").exists()


def test_warm_start_from_the_output_folder_is_refused_before_anything_is_emptied(tmp_path, capsys):
    out = tmp_path / "run"
    outdir.prepare_output_dir(out, force=False)
    (out / "solution.csv").write_text("s,u\n0,1\n")
    (out / "summary.json").write_text("{}")
    outdir.finish_outputs()
    for warm in (out, out / "solution.csv"):
        assert main(["solve", str(SCENARIO), "--warm-start", str(warm), "--out", str(out), "--force"]) == 2
        err = capsys.readouterr().err
        assert "also an input" in err and err.count("\n") == 1
    assert sorted(p.name for p in out.iterdir()) == [".racesim-output", "solution.csv", "summary.json"]


def test_an_output_folder_holding_an_input_is_refused(tmp_path, capsys):
    out = tmp_path / "work"
    assert _rig(out) == 0
    car = out / "car.yaml"
    car.write_text(CAR.read_text())
    assert main(["tyre-rig", str(car), "--corner", "fr", "--out", str(out), "--force"]) == 2
    assert "also an input" in capsys.readouterr().err and car.exists()


def test_fit_track_never_replaces_a_track_it_was_not_asked_to(tmp_path, capsys):
    track = tmp_path / "mytrack.yaml"
    track.write_text("precious: track\n")
    survey = tmp_path / "survey.csv"
    survey.write_text("not a survey\n")
    assert main(["fit-track", str(survey), "--out", str(track), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--force" in err and str(track) in err and err.count("\n") == 1
    report = tmp_path / "other_fit_report.json"
    report.write_text("{}")
    assert main(["fit-track", str(survey), "--out", str(tmp_path / "other.yaml"), "--quiet"]) == 2
    assert str(report) in capsys.readouterr().err  # its report would be replaced too
    assert main(["fit-track", str(survey), "--out", str(tmp_path), "--quiet"]) == 2  # a folder: before any fit
    assert "is a folder" in capsys.readouterr().err
    assert main(["fit-track", str(survey), "--out", str(track), "--quiet", "--force"]) == 2  # now it reads the survey
    assert str(survey) in capsys.readouterr().err
    assert track.read_text() == "precious: track\n" and report.read_text() == "{}"


def test_fit_aero_writes_through_a_linked_car_file_and_keeps_its_mode(tmp_path, capsys):
    from tests.hardening.strategies import WIND_TUNNEL

    real = tmp_path / "cars" / "real.yaml"
    real.parent.mkdir()
    real.write_text(CAR.read_text())
    real.chmod(0o640)
    link = tmp_path / "link.yaml"
    link.symlink_to(real)
    small = tmp_path / "wt.csv"
    small.write_text("".join(WIND_TUNNEL.read_text().splitlines(keepends=True)[:400]))
    assert main(["fit-aero", str(small), "--car", str(link)]) == 0
    assert link.is_symlink() and link.resolve() == real.resolve()
    assert real.read_text() != CAR.read_text() and "fit-aero" in real.read_text()
    assert (real.stat().st_mode & 0o777) == 0o640
