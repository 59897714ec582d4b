"""Quasi-steady-state lap: the g-g-v envelope of the full model, queried along a line.

1. Apex speed ``u_max(s)``: the largest steady speed at each station (banking, camber, aero and
   load transfer all in, since the steady states are the model's own equations).
2. Forward pass: ``d(u^2)/ds = 2 a_max(s, u) u / s_dot``, capped by ``u_max``, where ``a_max`` is
   the largest steady acceleration the car can hold at that station and speed (one small
   steady-state solve per step); up to two laps so the profile is periodic (the second lap stops
   where it meets the first one's speed: from there on it would repeat it).
3. Backward pass with the most negative acceleration ``a_min(s, u)``; the profile is the
   minimum of the two passes. The two passes do not depend on each other: where the platform can
   fork, the backward pass runs in a second process beside the forward one (same numbers).
4. Lap time ``∮ ds / s_dot`` and the steady states along the profile (the initial guess of the
   optimal-control solve).
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

import attrs
import numpy as np

from racesim.qss.envelope import SteadyStates

#: acceleration (m/s^2) by which a station's extreme acceleration may have the wrong sign below its
#: apex speed and still count as plausible (solver tolerance)
PLAUSIBLE_TOL = 1e-3


@attrs.frozen
class QSSResult:
    s: np.ndarray
    n: np.ndarray
    speed: np.ndarray
    apex_speed: np.ndarray
    ax: np.ndarray
    t: np.ndarray
    lap_time_s: float
    states: dict[str, np.ndarray]
    wall_s: float
    converged: bool
    failed_stations: int = 0
    #: s (m) of the stations where no plausible steady state was found (their states are interpolated
    #: from the neighbouring stations, their speed held from the station before)
    failed_s: tuple[float, ...] = ()


class _Envelope:
    """``a_max(i, u)`` / ``a_min(i, u)`` by steady-state solves, each accepted only if it is plausible.

    Every start is first tried under all the station rows (:func:`racesim.qss.envelope.station_constraints`,
    the splitter clearance included); only when none gives a plausible state is the station solved under
    the powertrain's rows alone (it is then in ``SteadyStates.relaxed``). One start's failure is not
    enough: braking from 95 m/s on Shanghai's back straight, the solve under the clearance failed from
    the kinematic guess at 60-70 m/s (where -8.5 m/s^2 is feasible), and once a relaxed state (-14 to
    -20 m/s^2, the splitter through its limit) was the neighbour's start, every station of the braking
    zone after it was relaxed too, and the cold start of the lap problem stalled there.

    Starts, in turn: the last state of this pass accepted under the same rows (the neighbour station),
    the kinematic guess, the apex state scaled to the speed; a relaxed state is itself a last start under
    all the rows (on a straight at 70 m/s that finds the clearance-limited braking the other starts
    missed). Plausible: IPOPT succeeded and, below the apex
    speed (where the steady state ``a_x = 0`` exists), the largest acceleration is not negative
    and the most negative one not positive. A solve that is not plausible is a local optimum of
    the station NLP (seen on road courses: "a_max" = -10 m/s^2 at 15 m/s in a hairpin whose apex
    speed is 17 m/s, which dropped the profile to 4 m/s). A station with no plausible answer holds
    the speed and is listed in ``failed`` (its state is interpolated from its neighbours later).
    """

    def __init__(self, ss: SteadyStates, apex: dict[str, Any]) -> None:
        self.ss = ss
        self.apex_w = apex["w"]
        self.u_max = apex["speed"]
        #: stations (index) whose envelope solve found no plausible answer
        self.failed: set[int] = set()
        #: the last accepted state by (maximise, relaxed)
        self.previous: dict[tuple[bool, bool], np.ndarray] = {}
        #: whether the acceleration solves have rows beyond the powertrain's (the two tiers of ``__call__``)
        self.tiers = (False, True) if bool(np.any(ss.apex_free)) else (False,)

    def _starts(self, i: int, u: float, maximise: bool, relax: bool) -> list[np.ndarray | None]:
        scaled = self.apex_w[:, i].copy()
        scaled[0] *= u / self.u_max[i]
        keys = [(maximise, relax)] + ([(maximise, False)] if relax else [])
        starts = [self.previous[k] for k in keys if k in self.previous]
        return [*starts, None, scaled]

    def _plausible(self, i: int, u: float, r: dict[str, Any], maximise: bool) -> bool:
        if not r["success"]:
            return False
        below_apex = u < self.u_max[i] * (1.0 - 1e-6)
        return not below_apex or (r["y"] >= -PLAUSIBLE_TOL if maximise else r["y"] <= PLAUSIBLE_TOL)

    def __call__(self, i: int, u: float, maximise: bool) -> tuple[float, np.ndarray]:
        listed = i in self.ss.relaxed  # by an earlier solve at this station (the other pass)
        for relax in self.tiers:
            for guess in self._starts(i, u, maximise, relax):
                r = self.ss.solve_station(i, speed=u, maximise=maximise, guess=guess, relax=relax)
                if relax and self._plausible(i, u, r, maximise):  # a last start under every row: this state
                    strict = self.ss.solve_station(i, speed=u, maximise=maximise, guess=r["w"], relax=False)
                    if self._plausible(i, u, strict, maximise):
                        if not listed:
                            self.ss.relaxed.discard(i)
                        r, relax = strict, False
                if self._plausible(i, u, r, maximise):
                    self.previous[(maximise, relax)] = r["w"]
                    return (r["y"], r["w"])
        if maximise and u >= self.u_max[i] * (1.0 - 1e-9):
            # the largest acceleration at the apex speed is the apex state's zero (the apex is the
            # fastest steady state); IPOPT can fail on this degenerate NLP, but its answer is known
            return (0.0, self.apex_w[:, i])
        self.failed.add(i)
        return (0.0, self.apex_w[:, i])  # hold the speed: never a wild step from a failed solve


def _pass(ds: np.ndarray, u_max: np.ndarray, env: _Envelope, forward: bool) -> tuple[np.ndarray, np.ndarray, list]:
    N = len(u_max)
    u = np.full(N, np.nan)  # NaN until the first lap reaches the station
    acc = np.zeros(N)
    states: list = [None] * N
    order = list(range(N)) * 2 if forward else list(range(N - 1, -1, -1)) * 2
    start = int(np.argmin(u_max))  # start where the speed is surely the apex limit
    k0 = order.index(start)
    order = order[k0:] + order[:k0]
    cur = u_max[start]
    prev = None
    for i in order:
        if prev is not None:
            a, w = env(prev, cur, forward)
            acc[prev] = a
            states[prev] = w
            step = ds[prev] if forward else ds[i]
            nxt2 = cur * cur + 2.0 * a * step * (1.0 if forward else -1.0)
            cur = min(u_max[i], float(np.sqrt(max(nxt2, 1.0))))
        if abs(cur - u[i]) <= 1e-12 * u[i]:
            break  # back at a station with the same speed: the rest of the second lap repeats the first
        u[i] = cur
        prev = i
    return u, acc, states


def fork_context() -> Any:
    """A ``fork`` multiprocessing context when a second process can help and is safe, else None.

    Safe: Linux (macOS system libraries are not fork-safe once initialised), this process is not a
    daemon (a pool or Dask worker, which may not have children) and runs no other thread (a forked
    child inherits locks held by other threads). Helps: at least two CPUs are available to it.
    """
    if not sys.platform.startswith("linux") or multiprocessing.current_process().daemon:
        return None
    if len(os.sched_getaffinity(0)) < 2 or threading.active_count() > 1:
        return None
    return multiprocessing.get_context("fork")


def _send_result(sender: Any, job: Callable[[], Any]) -> None:
    try:
        sender.send(job())
    except BaseException:  # the parent does the job itself
        sender.send(None)
    finally:
        sender.close()


def beside(here: Callable[[], Any], there: Callable[[], Any], parallel: bool) -> tuple[Any, Any]:
    """``(here(), there())``, with ``there`` in a forked second process when possible (:func:`fork_context`).

    ``there``'s result comes back through a pipe (it must pickle); if the child fails or dies without an
    answer, ``there`` runs here after ``here``. Either way the results are the same.
    """
    ctx = fork_context() if parallel else None
    if ctx is None:
        return here(), there()
    receiver, sender = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_send_result, args=(sender, there), daemon=True)
    child.start()
    sender.close()
    try:
        mine = here()
        try:
            while not receiver.poll(0.1):  # Python calls between polls: an interruption is raised here
                if not child.is_alive() and not receiver.poll(0):
                    raise EOFError
            message = receiver.recv()
        except EOFError:  # the child died without an answer
            message = None
    except BaseException:  # an interruption (SIGINT/SIGTERM): the child's half is not wanted, stop it now
        child.kill()  # (SIGTERM would reach the signal handler it inherited, which only records it)
        raise
    finally:
        receiver.close()
        child.join()
    return mine, (there() if message is None else message)


def _split_sweep(ss: SteadyStates, stations: np.ndarray, parallel: bool) -> tuple:
    """:meth:`SteadyStates.apex_sweep` over ``stations``, the second half in a second process when possible."""
    half = len(stations) // 2
    first, second = beside(lambda: ss.apex_sweep(stations[:half]), lambda: ss.apex_sweep(stations[half:]), parallel)
    return tuple(np.concatenate([a, b], axis=-1) for a, b in zip(first, second))


def _both_passes(ds: np.ndarray, u_max: np.ndarray, env: _Envelope, parallel: bool) -> tuple:
    """The forward and the backward pass; the backward one in a second process when possible."""

    def backward() -> tuple:  # in a child, ``env.failed`` is the child's copy: it comes back with the pass
        return _pass(ds, u_max, env, forward=False), env.failed

    forward, (result, failed) = beside(lambda: _pass(ds, u_max, env, forward=True), backward, parallel)
    env.failed |= failed
    return forward, result


def stations(length: float, step: float) -> np.ndarray:
    """The equally spaced stations (m) of a closed lap of ``length`` m about ``step`` m apart (at least 8)."""
    return np.linspace(0.0, length, max(round(length / step), 8), endpoint=False)


def solve_qss(model: Any, *, step: float = 10.0, n_line: Any = None, parallel: bool = True) -> QSSResult:
    """The quasi-steady lap of ``model`` along a line (default the centre line), every ``step`` metres.

    ``parallel`` lets half the apex sweep and the backward pass run in a second process (:func:`beside`); the
    result is the same either way.
    """
    t0 = time.perf_counter()
    L = float(model.surface.length)
    s = stations(L, step)
    N = s.size
    n = np.zeros(N) if n_line is None else np.asarray(n_line(s) if callable(n_line) else n_line, dtype=float)
    ss = SteadyStates(model, s, n)
    apex = ss.apex_speed(lambda idx: _split_sweep(ss, idx, parallel))
    u_max = apex["speed"]
    env = _Envelope(ss, apex)
    ds = np.diff(np.append(s, L))
    (u_fwd, a_fwd, w_fwd), (u_bwd, a_bwd, w_bwd) = _both_passes(ds, u_max, env, parallel)
    speed = np.minimum(u_fwd, u_bwd)
    ax = np.where(u_fwd <= u_bwd, a_fwd, a_bwd)
    W = np.empty_like(apex["w"])
    for i in range(N):
        src = w_fwd[i] if u_fwd[i] <= u_bwd[i] else w_bwd[i]
        W[:, i] = src if src is not None else apex["w"][:, i]
    failed = sorted(set(np.flatnonzero(~apex["station_success"]).tolist()) | env.failed)
    _interpolate_failed(W, failed)
    states = ss.unpack(W)
    s_dot = np.array(
        [
            float(ss.station(W[:, i], speed[i], 0.0, n[i], ss.dn_ds[i], ss.dchi_ds[i], ss.q[:, i], model.parameters)[2])
            for i in range(N)
        ]
    )
    dt = ds * 0.5 * (1 / s_dot + 1 / np.roll(s_dot, -1))
    t = np.concatenate([[0.0], np.cumsum(dt)[:-1]])
    states["u"] = speed
    states["n"] = n
    return QSSResult(
        s=s,
        n=n,
        speed=speed,
        apex_speed=u_max,
        ax=ax,
        t=t,
        lap_time_s=float(np.sum(dt)),
        states=states,
        wall_s=time.perf_counter() - t0,
        converged=not failed,
        failed_stations=len(failed),
        failed_s=tuple(float(s[i]) for i in failed),
    )


def _interpolate_failed(W: np.ndarray, failed: list[int]) -> None:
    """Replace (in place) the steady states of the ``failed`` stations by a periodic interpolation in the
    station index from the others (no interpolation when every station failed)."""
    N = W.shape[1]
    good = np.setdiff1d(np.arange(N), failed)
    if not failed or good.size == 0:
        return
    for row in W:
        row[failed] = np.interp(failed, good, row[good], period=N)
