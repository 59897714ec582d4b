"""Solve the minimum-lap-time problem of a scenario and write its results.

Pipeline: scenario -> car + surface -> :class:`~racesim.model.CarOnTrack` -> its
:class:`~racesim.ocp.problem.LapProblem` -> initial guess (the quasi-steady lap of
:mod:`racesim.qss`, or an earlier ``solution.csv`` for a warm start, also after a parameter
change) -> the optimal-control backend (default ``casadi_lgr``: Legendre-Gauss-Radau
collocation, IPOPT with MUMPS and the exact Hessian) -> ``summary.json``, ``solution.csv`` and
the paper-style figures. A solve that does not converge still writes its last iterate and says
so (``converged: false``); the CLI then exits with code 3.

The package splits the pipeline: :mod:`racesim.lap.options` (the ``solver:`` section),
:mod:`racesim.lap.guess` (initial guesses), this module (the backend, the slide check and retry, the
summary) and :mod:`racesim.lap.output` (the result table and its file).
"""

from __future__ import annotations

import contextlib
import inspect
import json
import time
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from racesim.core import interrupts, registry
from racesim.core.codegen import cache_dir, compiler_found
from racesim.core.errors import SolveError
from racesim.io.atomic import atomic_write_text
from racesim.io.yamlio import plain
from racesim.lap import track_defaults
from racesim.lap.guess import describe_failed_stations, guess_from_csv, guess_from_qss
from racesim.lap.options import (
    JIT_MIN_POINTS,
    LAP_IPOPT,
    SolverOptions,
)
from racesim.lap.output import solution_table, write_table
from racesim.lap.sliding import describe as describe_sliding
from racesim.lap.sliding import saws, sliding_spans
from racesim.model import CarOnTrack
from racesim.ocp import Radau
from racesim.track import reference_laps


@attrs.frozen
class LapResult:
    model: CarOnTrack
    solution: Any
    table: dict[str, np.ndarray]
    summary: dict[str, Any]
    qss_lap_s: float | None


def resolve_auto(model: CarOnTrack, opts: SolverOptions) -> tuple[SolverOptions, track_defaults.Chosen]:
    """The settings left at ``auto`` made concrete for ``model``'s track: ``opts`` with its guess step, and
    the chosen mesh and continuation (:mod:`racesim.lap.track_defaults`; ``note`` says what was chosen)."""
    chosen = track_defaults.choose(model.surface, intervals=opts.intervals, degree=opts.degree,
                                   coarse=opts.coarse_intervals, qss_step=opts.qss_step)  # fmt: skip
    return attrs.evolve(opts, qss_step=chosen.qss_step), chosen


def make_backend(model: CarOnTrack, opts: SolverOptions, progress: Any, chosen: Any = None) -> Any:
    """The scenario's backend for ``model``; ``chosen`` (from :func:`resolve_auto`, computed when None) gives
    the mesh and continuation of the ``auto`` settings."""
    from racesim.ocp.refine import MeshRefinement

    if chosen is None:
        _, chosen = resolve_auto(model, opts)

    cls = registry.resolve("ocp_backends", opts.backend, key="solver.backend")
    merged = {**LAP_IPOPT, **opts.ipopt}
    options = {"ipopt.max_iter": opts.max_iter, **{f"ipopt.{k}": v for k, v in merged.items()}}
    refinement = (
        MeshRefinement(
            tol=opts.mesh_tolerance, min_degree=opts.degree, max_degree=opts.max_degree, max_passes=opts.refine_passes
        )
        if opts.refine
        else None
    )
    accepts = inspect.signature(cls).parameters
    points = chosen.mesh.n_collocation if chosen.mesh is not None else opts.intervals * opts.degree
    jit = opts.jit if opts.jit is not None else ("jit" in accepts and points >= JIT_MIN_POINTS and compiler_found())
    extra: dict[str, Any] = {"jit": True} if jit else {}  # only a backend that compiles needs to accept it
    if chosen.mesh is not None and "mesh" in accepts:
        extra["mesh"] = chosen.mesh
    # continuation is an optimisation: backends without it start cold
    if chosen.continuation and "continuation" in accepts:
        extra["continuation"] = chosen.continuation
    elif opts.coarse_intervals and "coarse_intervals" in accepts:
        extra["coarse_intervals"] = opts.coarse_intervals
    if "cold_barrier" in accepts:
        extra["cold_barrier"] = opts.cold_barrier
    intervals = chosen.mesh.intervals if chosen.mesh is not None else opts.intervals
    return cls(
        model.lap_problem(),
        transcription=Radau(degree=opts.degree, intervals=intervals),
        refinement=refinement,
        options=options,
        progress=progress,
        **extra,
    )


#: the second solve of a slide retry stops after this multiple of the first one's iterations (at least
#: RETRY_MIN_ITER): it only has to find a better optimum than the first, and a start that has not found
#: one by then is crawling (Austin: the 4 m guess sat at a dual infeasibility of 1e9 after 260 iterations
#: where the first solve had converged in 427)
RETRY_ITER_FACTOR, RETRY_MIN_ITER = 1.5, 300


#: the steered axle, whose tyres sliding past their peak while the steering saws mark the spurious
#: optimum (racesim.lap.sliding). Other slides can belong to a real optimum of this model: the rear tyres
#: trail-braking into a road course's hairpins and counter-steered through its chicanes (the Perantoni tyre
#: keeps nearly 90 % of its peak side force at three times its peak slip angle, and the locked differential
#: resists turning in; Spielberg: rear slip angles of 0.13-0.18 rad with the front tyres below 1.1x), and
#: a front tyre loaded past its tabulated range in a steady corner, with the steer changing smoothly.
STEERED = ("fr", "fl")


def slide_spans(model: CarOnTrack, sol: Any, opts: SolverOptions) -> tuple[list[Any], list[Any]]:
    """The slides past ``opts.slide_limit`` in a converged ``sol``: those with the spurious optimum's mark (a
    steered-axle tyre while the steering saws) and the others (none when the check is off)."""
    spans = sliding_spans(model, sol, opts.slide_limit) if opts.slide_limit and sol.converged else []
    marked = [x for x in spans if x.corner in STEERED and saws(sol, x)]
    return marked, [x for x in spans if x not in marked]


def slides(model: CarOnTrack, sol: Any, opts: SolverOptions) -> list[Any]:
    """The slides that mark a spurious optimum in a converged ``sol`` (:func:`slide_spans`)."""
    return slide_spans(model, sol, opts)[0]


def _solve_again(
    model: CarOnTrack, backend: Any, sol: Any, spans: tuple[list[Any], list[Any]], opts: SolverOptions, progress: Any
) -> tuple[Any, list[Any], list[Any], dict[str, Any]]:
    """One more cold solve from a quasi-steady guess at finer stations; the better converged solution is kept.

    ``spans`` are ``sol``'s (:func:`slide_spans`). Returns the kept solution, its marked and other slides
    and a record for ``summary.json``. An interruption (SIGINT
    while guessing, or an interrupted second solve) keeps the first solution and says so in the record.
    """
    spans, others = spans
    step = min(opts.qss_step / 2, 10.0)
    progress(f"{describe_sliding(spans, opts.slide_limit)}; solving again from a guess at {step:g} m stations")
    limit = max(RETRY_MIN_ITER, int(RETRY_ITER_FACTOR * sol.iterations))
    saved = dict(backend.options)
    backend.options["ipopt.max_iter"] = min(int(saved.get("ipopt.max_iter", limit)), limit)
    try:
        guess, qss = guess_from_qss(model, step, opts.guess_line)
        progress(f"quasi-steady lap {qss.lap_time_s:.3f} s; the second solve has at most {limit} iterations")
        again = backend.solve(guess)
    except KeyboardInterrupt:
        interrupts.acknowledge()  # the first solution is kept and written: no second raise from the guard
        again = None
    finally:
        backend.options = saved
    record: dict[str, Any] = {"qss_step": step, "first_J": float(sol.J)}
    if again is None or again.incomplete:
        progress("second solve interrupted: the first solution is kept")
        return sol, spans, others, {**record, "interrupted": True, "kept": "first"}
    kept = bool(again.converged and again.J < sol.J)
    record.update(second_J=float(again.J), second_converged=bool(again.converged), kept="second" if kept else "first")
    progress(f"second solve: J {again.J:.4f} against {sol.J:.4f}: the {record['kept']} is kept")
    if kept:
        return again, *slide_spans(model, again, opts), record
    return sol, spans, others, record


def solve_scenario(
    scenario: Any,
    surface_kind: str,
    out: Path,
    *,
    opts: SolverOptions,
    warm_start: Path | None = None,
    progress: Any = print,
    car: Any = None,
    writing: Any = None,
) -> LapResult:
    """Solve one surface variant of ``scenario`` into ``out``; returns the result (converged or not).

    ``writing`` is an optional context manager entered while the results are written (the CLI passes
    one that defers SIGINT/SIGTERM, so that an interruption never leaves half a result set).
    """
    t0 = time.perf_counter()
    model = scenario.model(surface_kind, car=car, regularisation=opts.regularisation)
    if warm_start is not None:  # a solution to start from is already a racing line: no continuation before it
        opts = attrs.evolve(opts, coarse_intervals=0)
    opts, chosen = resolve_auto(model, opts)
    if chosen.note:
        progress(chosen.note)
    qss_lap, qss, csv = None, None, None
    if warm_start is not None:
        csv = warm_start / "solution.csv" if warm_start.is_dir() else warm_start
        guess = guess_from_csv(csv, model)
        progress(f"warm start from {csv}")
    else:
        progress(f"initial guess: quasi-steady lap on the {opts.guess_line.replace('_', '-')} line "
                 f"(stations every {opts.qss_step:g} m)")  # fmt: skip
        started = time.perf_counter()
        guess, qss = guess_from_qss(model, opts.qss_step, opts.guess_line)
        qss_lap = qss.lap_time_s
        progress(f"quasi-steady lap {qss_lap:.3f} s (the guess took {time.perf_counter() - started:.1f} s)")
        if qss.failed_s:
            progress(describe_failed_stations(qss))
    backend = make_backend(model, opts, progress, chosen)
    if getattr(backend, "jit", False):
        progress(f"the interval derivatives are compiled C: built once per car model and degree (about a minute), "
                 f"then loaded from {cache_dir('ocp')}")  # fmt: skip
    try:
        build = backend.build()
    except SolveError as exc:
        if opts.jit is not None:
            raise
        progress(f"note: compiling failed ({exc}); solving with CasADi's virtual machine instead")
        backend = make_backend(model, attrs.evolve(opts, jit=False), progress, chosen)
        build = backend.build()
    intervals = backend.mesh.intervals if hasattr(backend, "mesh") else opts.intervals
    progress(f"NLP built in {build:.2f} s ({intervals} intervals, degree {opts.degree})")
    coarse = backend.continuation_meshes() if hasattr(backend, "continuation_meshes") else []
    if coarse:
        levels = " then ".join(str(m.intervals) for m in coarse)
        progress(f"cold start: {levels} intervals first, then {intervals} from that solution")
    sol = backend.solve(guess)
    spans, rear = slide_spans(model, sol, opts)
    retry = None
    if spans and warm_start is None and opts.slide_retry:
        sol, spans, rear, retry = _solve_again(model, backend, sol, (spans, rear), opts, progress)
    if rear:
        progress(f"note: {describe_sliding(rear, opts.slide_limit)} with no sawing steering (oversteer under "
                 "braking or power, a saturated front tyre: not the mark of a spurious optimum)")  # fmt: skip
    warnings = []
    if spans:
        warnings.append(
            f"{describe_sliding(spans, opts.slide_limit)}. This is likely a spurious local optimum (sawing "
            "steering): solve again from another guess (solver.qss_step) or warm-start from another solution"
        )
    for line in warnings:
        progress(f"warning: {line}")
    table = solution_table(model, sol, opts.output_step)
    lap_time = float(sol.final("t"))
    summary = {
        "lap_time_s": lap_time,
        "J": float(sol.J),
        "status": sol.status,
        "converged": bool(sol.converged),
        "incomplete": bool(getattr(sol, "incomplete", False)) or bool(retry and retry.get("interrupted")),
        "iterations": int(sol.iterations),
        "intervals": int(sol.mesh.intervals if hasattr(sol.mesh, "intervals") else intervals),
        "degree": opts.degree,
        "build_wall_s": float(sol.build_time),
        "solve_wall_s": float(sol.solve_time),
        "total_wall_s": time.perf_counter() - t0,
        "max_constraint_violation": float(sol.max_violation),
        "mesh_error": float(sol.mesh_error) if sol.mesh_error is not None else None,
        "passes": plain(getattr(sol, "history", [])),
        "surface": surface_kind,
        "direction": scenario.direction,
        "track": str(scenario.track_path),
        "car": model.car.name,
        "warm_start": str(csv) if csv is not None else None,
        "qss_lap_time_s": qss_lap,
        "qss_failed_stations_s": list(qss.failed_s) if qss is not None else [],
        "settings": {"qss_step_m": opts.qss_step, "guess_line": opts.guess_line, "chosen": chosen.note or None},
        "warnings": warnings,
        "sliding": [attrs.asdict(span) for span in spans],
        "other_sliding": [attrs.asdict(span) for span in rear],
        "slide_retry": retry,
        # the track file's published lap times (Darlington: the paper's Table 1), s
        "reference_lap_times_s": reference_laps(scenario.track()),
    }
    comments = [
        "racesim minimum-lap-time solution; SI units; angles in rad; fz negative in contact; x, y, z inertial (z down)",
    ]
    if not sol.converged:
        comments.append(f"NOT CONVERGED ({sol.status}): this is the last iterate")
    with writing if writing is not None else contextlib.nullcontext():
        write_table(out / "solution.csv", table, comments)
        atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return LapResult(model=model, solution=sol, table=table, summary=summary, qss_lap_s=qss_lap)
