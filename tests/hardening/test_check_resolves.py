"""``racesim check`` resolves every model a scenario names and checks sweep files as far as they can be
without solving; a sweep with a value out of its parameter's range is refused before the nominal solve."""

from __future__ import annotations

import re

import pytest

from racesim.cli import main
from tests.hardening.strategies import ROOT, SCENARIO

SWEEP = ROOT / "scenarios" / "darlington_springs_sweep.yaml"


def _scenario(tmp_path, extra: str):
    path = tmp_path / "scenario.yaml"
    path.write_text(f"schema_version: 1\ncar: {ROOT / 'cars' / 'nascar_cup.yaml'}\n"
                    f"track: {ROOT / 'tracks' / 'darlington.yaml'}\n{extra}")  # fmt: skip
    return path


@pytest.mark.parametrize(
    ("extra", "key", "near"),
    [
        ("driver: {model: path_followng}\n", "driver.model", "did you mean 'path_following'"),
        ("solver: {backend: casadi_lgrr}\n", "solver.backend", "did you mean 'casadi_lgr'"),
        ("driver: {model: 'racesim.core.errors:ConfigError'}\n", "driver.model", "not a"),
    ],
)
def test_check_resolves_the_models_a_scenario_names(tmp_path, capsys, extra, key, near):
    assert main(["check", str(_scenario(tmp_path, extra))]) == 2
    err = capsys.readouterr().err
    assert f"key '{key}'" in err and near in err and err.count("\n") == 1


def test_check_accepts_a_scenario_whose_models_resolve(tmp_path, capsys):
    assert main(["check", str(_scenario(tmp_path, "driver: {model: open_loop}\nsolver: {backend: casadi_lgr}\n"))]) == 0


@pytest.mark.parametrize("sweep", ["darlington_springs_sweep.yaml", "darlington_setup_lhs.yaml"])
def test_check_knows_the_shipped_sweep_files(capsys, sweep):
    assert main(["check", str(ROOT / "scenarios" / sweep)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("sweep: ") and "points" in out


@pytest.mark.parametrize(("values", "expected"), [("[0.5, 2.0]", "<= 1.0"), ("[-1.0, 0.5]", ">= 0")])
def test_a_sweep_value_out_of_range_is_refused_before_any_solve(tmp_path, capsys, values, expected):
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        f"schema_version: 1\nscenario: {SCENARIO}\nparameters:\n  car.powertrain.brake_balance: {values}\n"
    )
    assert main(["check", str(sweep)]) == 2
    err = capsys.readouterr().err
    assert "car.powertrain.brake_balance" in err and "out of the parameter's range" in err and expected in err
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o")]) == 2
    captured = capsys.readouterr()
    assert "out of the parameter's range" in captured.err and "nominal" not in captured.out


@pytest.mark.parametrize(
    ("extra", "key", "expected"),
    [
        ("qss: {stepp: 5}\n", "qss.stepp", "did you mean 'step'"),
        ("qss: {step: .nan}\n", "qss.step", "finite"),
        ("qss: {step: 0.1}\n", "qss.step", ">= 0.5"),
        ("recording: {fps: 30}\n", "recording", "unknown key"),
    ],
)
def test_the_qss_section_is_read_and_unknown_sections_are_refused(tmp_path, capsys, extra, key, expected):
    assert main(["check", str(_scenario(tmp_path, extra))]) == 2
    err = capsys.readouterr().err
    assert f"key '{key}'" in err and expected in err and err.count("\n") == 1


def test_the_qss_command_takes_its_step_from_the_scenario(tmp_path):
    from racesim.scenario import load_scenario

    assert load_scenario(_scenario(tmp_path, "qss: {step: 25}\n")).section("qss").step == 25.0


@pytest.mark.parametrize(
    ("reference", "key", "expected"),
    [
        ("[1, 2]", "reference", "a mapping"),
        ("abc", "reference", "a mapping"),
        ("{length_m: .nan}", "reference.length_m", "a finite number"),
        ("{lenght_m: 3}", "reference.lenght_m", "did you mean 'length_m'"),
    ],
)
def test_a_bad_track_reference_is_refused(tmp_path, capsys, reference, key, expected):
    text = (ROOT / "tracks" / "darlington.yaml").read_text()
    # the reference: mapping, with the lines a long flow mapping continues on
    entry = re.search(r"^reference:.*(?:\n  .*)*", text, flags=re.M).group(0)
    track = tmp_path / "track.yaml"
    track.write_text(text.replace(entry, f"reference: {reference}"))
    assert main(["check", str(track)]) == 2
    err = capsys.readouterr().err
    assert f"key '{key}'" in err and expected in err and "paper nan" not in err


def test_a_symlink_loop_named_by_a_scenario_is_exit_2(tmp_path, capsys):
    (tmp_path / "a.yaml").symlink_to(tmp_path / "b.yaml")
    (tmp_path / "b.yaml").symlink_to(tmp_path / "a.yaml")
    scenario = tmp_path / "s.yaml"
    scenario.write_text(f"schema_version: 1\ncar: a.yaml\ntrack: {ROOT / 'tracks' / 'darlington.yaml'}\n")
    assert main(["check", str(scenario)]) == 2
    err = capsys.readouterr().err
    assert "key 'car': symbolic link loop" in err and err.count("\n") == 1


def test_a_file_that_is_not_the_projects_is_never_echoed(tmp_path, capsys):
    secret = tmp_path / "secret.txt"
    secret.write_text("root:x:0:0:hunter2 a line that is no YAML mapping\n")
    scenario = _scenario(tmp_path, "").read_text().replace(str(ROOT / "tracks" / "darlington.yaml"), str(secret))
    (tmp_path / "s.yaml").write_text(scenario)
    assert main(["check", str(tmp_path / "s.yaml")]) == 2
    err = capsys.readouterr().err
    assert "must be a mapping" in err and "hunter2" not in err and "root:x" not in err


def test_a_fractional_count_in_the_solver_section_is_refused(tmp_path, capsys):
    assert main(["check", str(_scenario(tmp_path, "solver: {intervals: 30.5}\n"))]) == 2
    assert "key 'solver.intervals'" in capsys.readouterr().err
    assert main(["check", str(_scenario(tmp_path, "solver: {intervals: 30.0, max_iter: 500}\n"))]) == 0


def test_a_model_path_whose_import_exits_is_exit_2(tmp_path, capsys):
    assert main(["check", str(_scenario(tmp_path, "driver: {model: 'unittest.__main__:main'}\n"))]) == 2
    assert "cannot import module 'unittest.__main__' (SystemExit" in capsys.readouterr().err


@pytest.mark.parametrize("where", ["under_a_file", "too_long", "proc"])
def test_an_output_folder_that_cannot_be_made_is_exit_2(tmp_path, capsys, where):
    (tmp_path / "afile").write_text("x")
    out = {"under_a_file": tmp_path / "afile" / "sub", "too_long": tmp_path / ("a" * 300), "proc": "/proc/racesim"}
    assert main(["qss", str(SCENARIO), "--out", str(out[where])]) == 2
    err = capsys.readouterr().err
    assert "cannot create the output folder" in err and err.count("\n") == 1
