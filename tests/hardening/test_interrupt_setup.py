"""Ctrl-C / SIGTERM while `racesim simulate` is still compiling (before the first step): the handler is
already installed, so the command exits 130 without a traceback, leaves only a ``summary.json`` saying
incomplete (no trajectory), and takes the compiler down with it.

The compiler is a stand-in (``$CC``) that records its process ids and sleeps for ten minutes, so the
signal always lands inside the compile, whatever the machine's load: a run that waited for its compiler
would take ten minutes, and one that killed only the compiler driver would leave its child running.
"""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import pytest

from tests.hardening.strategies import SCENARIO
from tests.hardening.test_interrupts import HANG_S, Run

#: the stand-in compiler: its pid, then a child's pid (as gcc runs cc1), then a long wait
FAKE_COMPILER = """#!/bin/sh
echo $$ > "$FAKE_CC_PIDS/driver.pid"
sleep 600 &
echo $! > "$FAKE_CC_PIDS/child.pid"
wait
"""


def _alive(pid: int) -> bool:
    """Whether a process runs (a zombie, killed but not yet reaped by its new parent, does not)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != "Z"


@pytest.mark.parametrize("name", ["SIGINT", "SIGTERM"])
def test_signal_during_compile(tmp_path, name):
    out, pids = tmp_path / "out", tmp_path / "pids"
    pids.mkdir()
    cc = tmp_path / "cc"
    cc.write_text(FAKE_COMPILER)
    cc.chmod(0o755)
    run = Run(
        ["simulate", str(SCENARIO), "--laps", "1", "--out", str(out)],
        ready="simulate: ",
        env={"RACESIM_CACHE_DIR": str(tmp_path / "cache"), "CC": str(cc), "FAKE_CC_PIDS": str(pids)},
    )
    assert run.ready.wait(120), "".join(run.lines)
    deadline = time.monotonic() + 120
    while not (pids / "child.pid").exists() or not (pids / "child.pid").read_text().strip():
        assert time.monotonic() < deadline and run.proc.poll() is None, "".join(run.lines) + run.proc.stderr.read()
        time.sleep(0.05)
    run.proc.send_signal(getattr(signal, name))
    run.proc.wait(timeout=HANG_S)  # far inside the stand-in compiler's 600 s
    err = run.proc.stderr.read()
    assert run.proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted during set-up" in err, "".join(run.lines) + str(list(out.iterdir()))
    for which in ("driver", "child"):
        pid = int((pids / f"{which}.pid").read_text())
        for _ in range(50):  # SIGKILL is asynchronous: give the kernel a moment
            if not _alive(pid):
                break
            time.sleep(0.02)
        else:
            os.kill(pid, signal.SIGKILL)
            pytest.fail(f"the compiler's {which} process outlived the interrupted run")
    assert sorted(p.name for p in out.iterdir()) == [".racesim-output", "summary.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["stop_reason"] == "interrupted" and summary["phase"] == "setup"
    assert not any("  t = " in line for line in run.lines)  # it really was stopped before simulating
    assert not list((tmp_path / "cache").rglob("*.so*"))  # no library (nor a half one) left in the cache
