"""Ctrl-C during `racesim solve`: it stops within seconds, saves the last iterate marked incomplete,
and exits non-zero; the saved solution loads."""

from __future__ import annotations

import json
import signal
from pathlib import Path

from racesim import csvio, yamlio
from tests.hardening.test_interrupts import STOP_WITHIN, Run

ROOT = Path(__file__).resolve().parents[2]


def test_sigint_during_solve_keeps_the_last_iterate(tmp_path):
    scenario = tmp_path / "scenario.yaml"
    yamlio.dump(
        scenario,
        {
            "schema_version": 1,
            "car": str(ROOT / "cars" / "nascar_cup.yaml"),
            "track": str(ROOT / "tracks" / "darlington.yaml"),
            "surface": "curved",
            "solver": {"intervals": 60, "qss_step": 50.0, "output_step": 5.0, "max_iter": 3000},
        },
    )
    out = tmp_path / "out"
    run = Run(["solve", str(scenario), "--out", str(out)], ready="  5  ")  # IPOPT's 5th iteration line
    took = run.signal_when_ready(signal.SIGINT)
    assert took < STOP_WITHIN
    assert run.proc.returncode != 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] is False
    assert summary["incomplete"] is True
    assert summary["status"] == "interrupted"
    table = csvio.read_csv(out / "solution.csv")
    assert any("NOT CONVERGED" in c for c in table.comments)
    assert table.rows > 100 and "u" in table.header
    assert not list(out.glob(".*.tmp"))
