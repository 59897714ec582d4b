"""Ctrl-C during `racesim solve`: it stops at once (shown by what it wrote, not by a clock), saves the last iterate marked incomplete,
and exits non-zero; the saved solution loads."""

from __future__ import annotations

import json
import signal
from pathlib import Path

import pytest

from racesim.io import csvio, yamlio
from tests.hardening.test_interrupts import Run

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
    run.signal_when_ready(signum)
    assert run.proc.returncode == 130
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] is False
    assert summary["incomplete"] is True
    assert summary["status"] == "interrupted"
    assert summary["iterations"] < 100  # stopped near the 5th iteration, not at the 3000-iteration budget
    table = csvio.read_csv(out / "solution.csv")
    assert any("NOT CONVERGED" in c for c in table.comments)
    assert table.rows > 100 and "u" in table.header
    assert not list(out.glob(".*.tmp"))


def test_sigterm_while_building_exits_130_and_writes_no_solution(tmp_path):
    scenario = _scenario(tmp_path)
    out = tmp_path / "out"
    run = Run(["solve", str(scenario), "--out", str(out)], ready="initial guess")  # during the QSS guess
    run.signal_when_ready(signal.SIGTERM)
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
    run.signal_when_ready(signum)
    err = run.proc.stderr.read()
    assert run.proc.returncode == 130 and "Traceback" not in err and "interrupted" in err, err
    text = "".join(run.lines)
    assert "the guess took" not in text and "-- solve" not in text, text  # neither the guess nor the solve ran on
    assert sorted(p.name for p in out.iterdir()) == [".racesim-output"]  # nothing half-done was written


def test_signal_while_the_fine_mesh_is_built_writes_the_coarse_level(tmp_path, monkeypatch):
    """A signal between two IPOPT runs (here while the fine mesh's NLP is built, in the command's own
    process and through its own signal guard) writes the finished coarse level, marked incomplete, and
    exits 130: before, the KeyboardInterrupt went through and the level's solution was lost."""
    import os

    from racesim import cli
    from racesim.ocp.casadi_lgr import CasadiLGR

    scenario = _scenario(tmp_path, coarse_intervals=30)
    out = tmp_path / "out"
    transcribe = CasadiLGR.transcribe
    coarse_asked, signalled = [], []

    def signalled_on_the_fine_mesh(self, mesh):
        if mesh.intervals == 30:
            coarse_asked.append(True)
        elif coarse_asked and not signalled:  # the fine mesh, after the coarse level
            signalled.append(True)
            os.kill(os.getpid(), signal.SIGTERM)  # the guard's handler raises here, as for a real signal
        return transcribe(self, mesh)

    monkeypatch.setattr(CasadiLGR, "transcribe", signalled_on_the_fine_mesh)
    assert cli.main(["solve", str(scenario), "--out", str(out)]) == 130
    summary = json.loads((out / "summary.json").read_text())
    assert summary["incomplete"] is True and summary["converged"] is False and summary["status"] == "interrupted"
    assert summary["intervals"] == 30 and [p["intervals"] for p in summary["passes"]] == [30]
    table = csvio.read_csv(out / "solution.csv")
    assert any("NOT CONVERGED" in c for c in table.comments) and table.rows > 50


def test_signal_while_the_results_are_written_finishes_the_set_first(tmp_path, monkeypatch):
    """A signal between writing ``solution.csv`` and ``summary.json`` waits until both are written (a result
    set is never cut half-way), then the command exits 130; the figures, written after, are not started."""
    import os

    from racesim import cli
    from racesim.lap import solve as lap_solve

    scenario = _scenario(tmp_path)
    out = tmp_path / "out"
    write_table = lap_solve.write_table

    def signalled_after_the_table(path, *args, **kwargs):
        write_table(path, *args, **kwargs)
        os.kill(os.getpid(), signal.SIGINT)  # deferred: the summary is still written

    monkeypatch.setattr(lap_solve, "write_table", signalled_after_the_table)
    assert cli.main(["solve", str(scenario), "--out", str(out)]) == 130
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] is True  # the solve had ended: its result is whole, and complete
    assert csvio.read_csv(out / "solution.csv").rows > 100
    assert not list(out.glob("*.png")) and not list(out.glob(".*.tmp"))
