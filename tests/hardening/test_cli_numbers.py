"""Numbers on the command line are checked when it is read: out of range, not finite or not a number is
exit 2 with one line naming the option, the range and what was found (these were tracebacks, exit 1, or
were silently ignored: ``solve --intervals 0``)."""

from __future__ import annotations

import pytest

from racesim.cli import main
from tests.hardening.strategies import SCENARIO, WIND_TUNNEL

CASES = [
    (["solve", str(SCENARIO), "--intervals", "-5"], "--intervals", "from 4 to 20000"),
    (["solve", str(SCENARIO), "--intervals", "3"], "--intervals", "from 4 to 20000"),
    (["solve", str(SCENARIO), "--intervals", "0"], "--intervals", "from 4 to 20000"),
    (["solve", str(SCENARIO), "--intervals", "99999999"], "--intervals", "from 4 to 20000"),
    (["solve", str(SCENARIO), "--intervals", "30.5"], "--intervals", "whole number"),
    (["solve", str(SCENARIO), "--degree", "50"], "--degree", "from 1 to 12"),
    (["demo", str(SCENARIO), "--intervals", "2"], "--intervals", "from 4 to 20000"),
    (["qss", str(SCENARIO), "--step", "0"], "--step", "from 0.5 to 1000 m"),
    (["qss", str(SCENARIO), "--step", "nan"], "--step", "finite"),
    (["qss", str(SCENARIO), "--step", "-1"], "--step", "finite"),
    (["qss", str(SCENARIO), "--step", "inf"], "--step", "finite"),
    (["fit-aero", str(WIND_TUNNEL), "--out", "x.yaml", "--rho", "-1"], "--rho", "above 0"),
    (["fit-aero", str(WIND_TUNNEL), "--out", "x.yaml", "--area", "nan"], "--area", "finite"),
    (["simulate", str(SCENARIO), "--laps", "0"], "--laps", "from 1 to 1000"),
    (["sweep", str(SCENARIO), "--workers", "100000"], "--workers", "whole number from 1 to"),
    (["sweep", str(SCENARIO), "--count", "abc"], "--count", "whole number"),
]


@pytest.mark.parametrize(("argv", "option", "expected"), CASES, ids=[" ".join(c[0][:1] + c[0][2:]) for c in CASES])
def test_bad_numbers_on_the_command_line_are_exit_2_naming_the_option(argv, option, expected, tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main([*argv, "--out" if "--out" not in argv else "--force", str(tmp_path / "o")][: len(argv) + 2])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    last = err.strip().splitlines()[-1]
    assert f"argument {option}" in last and expected in last and "Traceback" not in err
    assert not (tmp_path / "o").exists()  # refused before any folder is made


def test_sweep_workers_in_the_file_are_capped(tmp_path, capsys):
    from racesim.sweep.config import MAX_WORKERS

    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        f"schema_version: 1\nscenario: {SCENARIO}\nworkers: {MAX_WORKERS + 1}\n"
        "parameters:\n  car.suspension.k_rl: [250000, 260000]\n"
    )
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "workers" in err and f"from 1 to {MAX_WORKERS}" in err and err.count("\n") == 1
