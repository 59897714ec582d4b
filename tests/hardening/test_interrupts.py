"""Ctrl-C (SIGINT) and SIGTERM stop `racesim simulate` and `racesim qss` promptly; what is saved
loads and says it is incomplete; no half-written file (atomic writes); --force cleared the old run.

The runs start together (they overlap their set-up) and each is signalled once it has printed
progress. By default `simulate` gets SIGINT and `qss` SIGTERM (each command installs one handler for
both signals; the qss handler is also driven with SIGINT in-process below); set
``RACESIM_HARDENING_FULL=1`` to run all four combinations (about twice as long).
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from racesim.io import csvio, outdir
from tests.hardening.strategies import SCENARIO

EXE = str(Path(sys.executable).parent / "racesim")
#: Seconds a signalled run may take to exit before the test calls it a hang. Not a speed bound (tests are
#: never timing assertions; ``bench/interrupt_latency.py`` measures how fast each phase stops): each test
#: shows the stop was early by what was written (rows, iterations, files), which no load can change.
HANG_S = 60.0


class Run:
    """A racesim subprocess whose stdout is read line by line in a thread."""

    def __init__(self, args: list[str], ready: str, env: dict[str, str] | None = None) -> None:
        env = {**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})}
        self.proc = subprocess.Popen([EXE, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        self.lines: list[str] = []
        self.ready = threading.Event()
        self._pattern = ready
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line)
            if self._pattern in line:
                self.ready.set()

    def signal_when_ready(self, signum: int, timeout: float = 120.0) -> float:
        assert self.ready.wait(timeout), "".join(self.lines) + self.proc.stderr.read()
        self.proc.send_signal(signum)
        t0 = time.perf_counter()
        self.proc.wait(timeout=HANG_S)
        return time.perf_counter() - t0


def _stale(out: Path) -> Path:
    outdir.prepare_output_dir(out, force=False)
    (out / "stale_from_an_older_run.csv").write_text("old")
    outdir.finish_outputs()  # the older run ended: its marker lists the file
    return out


CASES = [("simulate", "SIGINT"), ("qss", "SIGTERM")]
if os.environ.get("RACESIM_HARDENING_FULL"):
    CASES += [("simulate", "SIGTERM"), ("qss", "SIGINT")]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("interrupts")
    started = {}
    for command, name in CASES:
        out = _stale(base / f"{command}_{name}")
        if command == "simulate":
            args, ready = ["simulate", str(SCENARIO), "--laps", "30"], "  t = "
        else:
            args, ready = ["qss", str(SCENARIO), "--step", "4"], "QSS lap:"  # 4 m: long enough to be interrupted
        started[(command, name)] = (Run([*args, "--out", str(out), "--force"], ready), getattr(signal, name), out)
    results = {}
    for key, (run, sig, out) in started.items():
        if key[0] == "qss":
            run.ready.wait(120)
            time.sleep(1.0)  # well inside the station solves
        results[key] = (run, run.signal_when_ready(sig), out)
    return results


@pytest.mark.parametrize("name", [n for c, n in CASES if c == "simulate"])
def test_simulate_stops_and_saves_an_incomplete_run(runs, name):
    run, _, out = runs[("simulate", name)]
    assert run.proc.returncode == 130
    assert sorted(p.name for p in out.iterdir()) == [".racesim-output", "summary.json", "trajectory.csv"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["stop_reason"] == "interrupted"
    table = csvio.read_csv(out / "trajectory.csv", required=("time", "s"))
    assert any("INCOMPLETE" in c for c in table.comments)
    assert table.rows > 10
    assert table.column("time")[-1] <= summary["simulated_time_s"] + 1e-9
    assert table.column("time")[-1] < 30 * 52.0  # far short of the 30 laps asked for
    with (out / "trajectory.csv").open() as fh:  # every row complete: no truncated last line
        widths = {len(r) for r in csv.reader(line for line in fh if not line.startswith("#"))}
    assert widths == {len(table.header)}


@pytest.mark.parametrize("name", [n for c, n in CASES if c == "qss"])
def test_qss_stops_and_writes_only_an_incomplete_summary(runs, name):
    run, _, out = runs[("qss", name)]
    assert run.proc.returncode == 130
    assert sorted(p.name for p in out.iterdir()) == [".racesim-output", "summary.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["stop_reason"] == "interrupted"
    assert "lap_time_s" not in summary


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_qss_guard_raises_at_the_next_python_call(signum):
    """The qss guard turns either signal into KeyboardInterrupt in Python code, or only records it when deferred."""
    from racesim.commands.qss import _Interrupts

    def work():
        return 1

    with _Interrupts() as guard:
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signum)
            for _ in range(1000):
                work()
        assert guard.signum == signum
        guard.deferred = True
        os.kill(os.getpid(), signum)
        work()  # recorded, not raised, while the results are being written
    assert signal.getsignal(signum) != guard._handler  # the previous handlers are back


def test_a_caught_interrupt_is_raised_once_more_unless_acknowledged():
    """In set-up mode the guard raises from its handler and once more at the next Python call (CasADi may
    swallow the first); code that catches it on purpose and returns what it has calls ``acknowledge()``."""
    from racesim.core.interrupts import SignalGuard, acknowledge

    def work():
        return 1

    with SignalGuard() as guard:
        with pytest.raises(KeyboardInterrupt):  # the second raise, at the first call after the first was caught
            try:
                os.kill(os.getpid(), signal.SIGTERM)
            except KeyboardInterrupt:
                pass
            work()
    with SignalGuard() as guard:
        try:
            os.kill(os.getpid(), signal.SIGTERM)
        except KeyboardInterrupt:
            acknowledge()
        assert work() == 1 and guard.stopped() and not guard.pending
        guard.set_mode("defer")  # no pending raise either: the results can be written
    assert guard.mode == "defer"


def test_a_signal_while_held_is_only_recorded_and_told():
    """``held()``: a signal while a compiler is being started is recorded, not raised (a KeyboardInterrupt
    inside ``subprocess.Popen`` after the fork lost the compiler's pid, and it ran on); the caller then
    raises it itself, once the process is known."""
    from racesim.core.interrupts import SignalGuard, held

    with SignalGuard() as guard:
        with held() as signalled:
            assert not signalled()
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(1000):  # Python calls: nothing is raised
                len("x")
        assert signalled() and guard.mode == "raise" and not guard.pending
    with SignalGuard():
        with held() as signalled:
            pass
        assert not signalled()
