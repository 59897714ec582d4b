"""Ctrl-C during `racesim solve`: it stops within seconds, saves the last iterate marked incomplete,
and exits non-zero; the saved solution loads."""

from __future__ import annotations

import json
import signal
from pathlib import Path

import pytest

from racesim import csvio, yamlio
from tests.hardening.test_interrupts import STOP_WITHIN, Run

ROOT = Path(__file__).resolve().parents[2]


def _scenario(tmp_path: Path, **solver: float) -> Path:
    """The Darlington scenario on a 60-interval mesh (extra ``solver`` keys merged in)."""
    scenario = tmp_path / "scenario.yaml"
    yamlio.dump(
        scenario,
        {
            "schema_version": 1,
            "car": str(ROOT / "cars" / "nascar_cup.yaml"),
            "track": str(ROOT / "tracks" / "darlington.yaml"),
            "surface": "curved",
            "solver": {"intervals": 60, "qss_step": 50.0, **solver},
        },
    )
    return scenario


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_during_solve_keeps_the_last_iterate(tmp_path, signum):
    scenario = _scenario(tmp_path, output_step=5.0, max_iter=3000)
    out = tmp_path / "out"
    run = Run(["solve", str(scenario), "--out", str(out)], ready="  5  ")  # IPOPT's 5th iteration line
    took = run.signal_when_ready(signum)
    assert took < STOP_WITHIN
    assert run.proc.returncode == 130
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] is False
    assert summary["incomplete"] is True
    assert summary["status"] == "interrupted"
    table = csvio.read_csv(out / "solution.csv")
    assert any("NOT CONVERGED" in c for c in table.comments)
    assert table.rows > 100 and "u" in table.header
    assert not list(out.glob(".*.tmp"))


def test_sigterm_while_building_exits_130_and_writes_no_solution(tmp_path):
    scenario = _scenario(tmp_path)
    out = tmp_path / "out"
    run = Run(["solve", str(scenario), "--out", str(out)], ready="initial guess")  # during the QSS guess
    took = run.signal_when_ready(signal.SIGTERM)
    assert took < STOP_WITHIN
    assert run.proc.returncode == 130
    assert "Traceback" not in run.proc.stderr.read()
    assert not (out / "summary.json").exists() and not (out / "solution.csv").exists()


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_during_the_initial_guess_stops_the_solve(tmp_path, signum):
    """A signal while the quasi-steady guess runs its station solves (inside IPOPT, where CasADi turns a
    KeyboardInterrupt into a failed station) stops the command: before, the guess went on, the lap was
    solved in full and only then did the command exit 130."""
    scenario = _scenario(tmp_path, qss_step=10.0)  # the guess runs for several seconds
    out = tmp_path / "out"
    run = Run(["solve", str(scenario), "--out", str(out)], ready="initial guess: ")
    took = run.signal_when_ready(signum)
    err = run.proc.stderr.read()
    assert took < STOP_WITHIN, err
    assert run.proc.returncode == 130 and "Traceback" not in err and "interrupted" in err, err
    text = "".join(run.lines)
    assert "the guess took" not in text and "-- solve" not in text, text  # neither the guess nor the solve ran on
    assert sorted(p.name for p in out.iterdir()) == [".racesim-output"]  # nothing half-done was written
