"""Ctrl-C / SIGTERM while `racesim simulate` is still loading and compiling (before the first step):
the handler is already installed, so the command exits 130 within seconds without a traceback and
leaves only a ``summary.json`` saying incomplete (no trajectory)."""

from __future__ import annotations

import json
import signal

import pytest

from tests.hardening.strategies import SCENARIO
from tests.hardening.test_interrupts import STOP_WITHIN, Run


@pytest.mark.parametrize("name", ["SIGINT", "SIGTERM"])
def test_signal_during_compile(tmp_path, name):
    out = tmp_path / "out"
    # an empty JIT cache: the C compiler runs for seconds right after the "simulate:" line
    run = Run(
        ["simulate", str(SCENARIO), "--laps", "1", "--out", str(out)],
        ready="simulate: ",
        env={"RACESIM_CACHE_DIR": str(tmp_path / "cache")},
    )
    took = run.signal_when_ready(getattr(signal, name))
    err = run.proc.stderr.read()
    assert took < STOP_WITHIN, err
    assert run.proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted during set-up" in err, "".join(run.lines) + str(list(out.iterdir()))
    assert sorted(p.name for p in out.iterdir()) == [".racesim-output", "summary.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["stop_reason"] == "interrupted" and summary["phase"] == "setup"
    assert not any("  t = " in line for line in run.lines)  # it really was stopped before simulating
