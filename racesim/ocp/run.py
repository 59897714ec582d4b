"""Running a CasADi ``nlpsol`` with progress lines, last-iterate capture and clean interruption.

- Progress: IPOPT's own iteration table (``iter objective inf_pr inf_du ...``) is captured from the
  CasADi print stream and each iteration line handed to ``progress`` (a callable taking a str);
  other solvers get a line made by the iteration callback (iter, objective, inf_pr).
- Every iteration stores the current primal/dual iterate, so a failed or interrupted solve still
  returns its last iterate; it also keeps the best feasible one (the lowest objective among the
  iterates whose constraint violation is at most ``feasible``), from which a failed solve can be
  started again (:meth:`racesim.ocp.casadi_lgr.CasadiLGR.solve`).
- SIGINT (Ctrl-C) or SIGTERM during the solve sets a flag (the handler is installed for the solve only, main
  thread only); the iteration callback then asks the solver to stop, so it returns within one
  iteration. A ``KeyboardInterrupt`` raised by ``progress`` is treated the same way.
- Memory: the linear solver's work arrays stay on the heap during the solve
  (:mod:`racesim.ocp.heap`).
"""

from __future__ import annotations

import contextlib
import io
import math
import re
import signal
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np

from racesim.ocp.heap import heap_workspace

_ITER_LINE = re.compile(r"^\s*\d+r?\s+[-+]?\d")


class _LineWriter(io.TextIOBase):
    """A stdout replacement that hands complete lines to a sink."""

    def __init__(self, sink: Callable[[str], None]) -> None:
        self.sink = sink
        self.buf = ""

    def write(self, text: str) -> int:
        self.buf += text
        while "\n" in self.buf:
            line, self.buf = self.buf.split("\n", 1)
            self.sink(line)
        return len(text)

    def flush(self) -> None:
        pass


#: status of a solve stopped by :class:`StallWatch` (a breakdown: :data:`racesim.ocp.casadi_lgr.BREAKDOWNS`)
STALLED = "Stalled"


class StallWatch:
    """Tells, from IPOPT's iteration lines, when a solve has stalled: for :attr:`window` iterations its steps
    were cut to almost nothing (median primal step ``alpha_pr`` below :attr:`tiny_step`) while its primal
    infeasibility stayed above :attr:`no_progress` times the lowest it had reached before them.

    That is the wandering that ended 1500 iterations later at the iteration limit, or in a breakdown
    (the barrier parameter held at 1e-3.6 or raised to 0.1, steps of 1e-3, the dual infeasibility growing
    to 1e5-1e6; Sochi reverse, Silverstone, Sakhir): nothing after it came back. A converging solve
    takes full steps near its end, and a slow one still lowers its infeasibility. Never before
    :attr:`min_iterations`.
    """

    window = 200
    min_iterations = 400
    tiny_step = 1e-2
    no_progress = 0.1

    def __init__(self) -> None:
        self.inf_pr: list[float] = []
        self.alpha_pr: list[float] = []
        #: the lowest infeasibility before the current window (kept as iterations leave the window)
        self.best_before = math.inf

    def add(self, line: str) -> bool:
        """Read one IPOPT output line; True once the solve has stalled."""
        fields = line.split()
        if len(fields) < 9 or not _ITER_LINE.match(line) or fields[0].endswith("r"):
            return False  # not an iteration line, or a restoration-phase one (another problem's numbers)
        try:
            inf_pr, alpha_pr = float(fields[2]), float(fields[8].rstrip("fhknrwst"))
        except ValueError:
            return False
        self.inf_pr.append(inf_pr)
        self.alpha_pr.append(alpha_pr)
        if len(self.inf_pr) > self.window:
            self.best_before = min(self.best_before, self.inf_pr[-self.window - 1])
        return self.stalled()

    def stalled(self) -> bool:
        if len(self.inf_pr) < max(self.min_iterations, self.window + 1):
            return False
        steps = sorted(self.alpha_pr[-self.window :])
        if steps[len(steps) // 2] >= self.tiny_step:
            return False
        return min(self.inf_pr[-self.window :]) > self.no_progress * self.best_before


class IterationRecorder(ca.Callback):
    """CasADi iteration callback: records the iterate and stops the solver when asked."""

    def __init__(
        self,
        nx: int,
        ng: int,
        np_: int,
        *,
        line: Callable[[int], None] | None,
        violation: Callable[[np.ndarray, np.ndarray], float] | None = None,
        feasible: float = 0.0,
    ) -> None:
        ca.Callback.__init__(self)
        self.nx, self.ng, self.np_ = nx, ng, np_
        self.line = line
        self.stop = False
        self.interrupted = False
        #: stopped by a :class:`StallWatch`
        self.stalled = False
        self.count = 0
        #: last iterate as CasADi DMs (converted to numpy only when used: keeps the callback cheap)
        self.last: dict[str, Any] = {}
        #: constraint violation (scaled units) of an iterate that counts as feasible, and the function measuring it
        self.violation, self.feasible = violation, feasible
        #: the feasible iterate of lowest objective so far (numpy arrays, plus ``iteration`` and ``violation``)
        self.best: dict[str, Any] = {}
        self.construct("racesim_iteration", {})

    def reset(self) -> None:
        """Ready for another solve."""
        self.count, self.stop, self.interrupted, self.last, self.best = 0, False, False, {}, {}
        self.stalled = False

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        name = ca.nlpsol_out(i)
        n = {"x": self.nx, "lam_x": self.nx, "g": self.ng, "lam_g": self.ng, "f": 1, "lam_p": self.np_}[name]
        return ca.Sparsity.dense(n, 1)

    def eval(self, arg: list[Any]) -> list[Any]:
        names = [ca.nlpsol_out(i) for i in range(ca.nlpsol_n_out())]
        self.last = dict(zip(names, arg))
        it = self.count
        self.count += 1
        if self.violation is not None:
            self._keep_if_best(it)
        if self.line is not None:
            try:
                self.line(it)
            except KeyboardInterrupt:
                self.interrupted = True
        return [1 if (self.stop or self.interrupted or self.stalled) else 0]

    def _keep_if_best(self, it: int) -> None:
        f = float(self.last["f"])
        if not np.isfinite(f) or ("f" in self.best and f >= self.best["f"]):
            return
        x, g = np.array(self.last["x"]).reshape(-1), np.array(self.last["g"]).reshape(-1)
        assert self.violation is not None
        v = self.violation(x, g)
        if v <= self.feasible and np.all(np.isfinite(x)):
            self.best = {"x": x, "g": g, "f": f, "lam_x": np.array(self.last["lam_x"]).reshape(-1),
                         "lam_g": np.array(self.last["lam_g"]).reshape(-1), "iteration": it, "violation": v}  # fmt: skip


@contextlib.contextmanager
def _sigint_sets(flag_holder: IterationRecorder):
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        flag_holder.interrupted = True

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def run_nlpsol(
    plugin: str,
    nlp: dict[str, Any],
    options: dict[str, Any],
    args: dict[str, Any],
    *,
    violation: Callable[[np.ndarray, np.ndarray], float],
    progress: Callable[[str], None] | None = None,
    solver_cache: dict[str, Any] | None = None,
    feasible: float | None = None,
    stall: bool = False,
) -> dict[str, Any]:
    """Build (or reuse from ``solver_cache``) and run one ``nlpsol``; return the result dict.

    ``solver_cache`` keeps one solver: one with other options replaces the one before, which is freed before the
    new one is built. An IPOPT instance keeps its linear solver's factors until it is destroyed: after a cold
    solve at 1000 intervals, freeing its instance returned 211 MiB, and a warm re-solve beside it (other options)
    had peaked 100 MiB above the cold solve at 2000. Building an ``nlpsol`` from given derivatives takes about 2 ms.

    With ``stall`` (IPOPT only), a solve that has stalled (:class:`StallWatch`) is stopped, with status
    :data:`STALLED`.

    Keys: x, f, g, lam_x, lam_g (last iterate if the solver failed or stopped), status, success,
    interrupted, iterations, stats, build_time (nlpsol construction; 0 for a cached solver), solve_time,
    and ``best``: with ``feasible`` (a constraint violation in the units of ``violation``), the feasible
    iterate of lowest objective (x, g, f, lam_x, lam_g, iteration, violation; empty if there was none).
    """
    nx = int(nlp["x"].numel())
    ng = int(nlp["g"].numel())
    np_ = int(nlp["p"].numel())
    ipopt = plugin == "ipopt"

    def own_line(it: int) -> None:
        """Progress line for solvers without IPOPT's table: iter, objective, inf_pr (scaled)."""
        if progress is not None and not ipopt:
            rec = recorder.last
            inf = violation(np.array(rec["x"]), np.array(rec["g"]))
            with contextlib.redirect_stdout(real_stdout):
                progress(f"{it:4d}  {float(rec['f']): .10e}  {inf:.2e}")

    keep = {"violation": violation, "feasible": feasible} if feasible is not None else {}
    recorder = IterationRecorder(nx, ng, np_, line=own_line, **keep)
    opts = dict(options)
    opts["iteration_callback"] = recorder
    opts.setdefault("print_time", False)
    lines: list[str] = []
    real_stdout = sys.stdout

    watch = StallWatch() if stall and ipopt else None

    def sink(line: str) -> None:
        lines.append(line)
        if watch is not None and watch.add(line):
            recorder.stalled = True
        if progress is not None and ipopt and (_ITER_LINE.match(line) or line.lstrip().startswith("iter")):
            try:
                with contextlib.redirect_stdout(real_stdout):  # progress may print
                    progress(line)
            except KeyboardInterrupt:
                recorder.interrupted = True

    t0 = time.perf_counter()
    key = plugin + repr(sorted((k, repr(v)) for k, v in options.items())) + repr(feasible)
    writer = _LineWriter(sink)
    with contextlib.redirect_stdout(writer):
        solver = None if solver_cache is None else solver_cache.get(key)
        if solver is None:
            if solver_cache is not None:
                solver_cache.clear()  # the solver with other options (and its factors) goes first
            solver = ca.nlpsol("racesim_nlp", plugin, nlp, opts)
            built = time.perf_counter() - t0
            if solver_cache is not None:
                solver_cache[key] = (solver, recorder)
        else:
            solver, recorder_cached = solver
            recorder = recorder_cached
            built = 0.0
            recorder.reset()
            recorder.line = own_line
        t1 = time.perf_counter()
        with _sigint_sets(recorder), heap_workspace():
            try:
                res = solver(**args)
                failed = None
            except RuntimeError as exc:  # some solvers raise on failure (error_on_fail)
                res = None
                failed = str(exc)
    t2 = time.perf_counter()
    stats = dict(solver.stats())
    out: dict[str, Any] = {}
    if res is not None and not recorder.interrupted:
        out.update({k: np.array(v, dtype=float).reshape(-1) for k, v in res.items()})
    elif recorder.last:
        out.update({k: np.array(v, dtype=float).reshape(-1) for k, v in recorder.last.items()})
    elif res is not None:
        out.update({k: np.array(v, dtype=float).reshape(-1) for k, v in res.items()})
    else:
        out.update({"x": np.asarray(args["x0"], dtype=float).reshape(-1)})
    out["f"] = float(np.asarray(out.get("f", np.nan)).reshape(-1)[0])
    status = str(stats.get("return_status", "unknown"))
    if recorder.interrupted:
        status = "interrupted"
    elif recorder.stalled:
        status = STALLED
    elif failed is not None:
        status = f"failed: {failed.splitlines()[0] if failed else ''}"
    out["status"] = status
    out["success"] = bool(stats.get("success", False)) and not recorder.interrupted and failed is None
    out["interrupted"] = recorder.interrupted
    out["iterations"] = int(stats.get("iter_count", recorder.count))
    out["stats"] = stats
    out["build_time"] = built
    out["solve_time"] = t2 - t1
    out["log"] = lines
    out["best"] = recorder.best
    return out
