"""Solve the minimum-lap-time problem of a scenario and write its results.

Pipeline: scenario -> car + surface -> :class:`~racesim.model.CarOnTrack` -> its
:class:`~racesim.ocp.problem.LapProblem` -> initial guess (the quasi-steady lap of
:mod:`racesim.qss`, or an earlier ``solution.csv`` for a warm start, also after a parameter
change) -> the optimal-control backend (default ``casadi_lgr``: Legendre-Gauss-Radau
collocation, IPOPT with MUMPS and the exact Hessian) -> ``summary.json``, ``solution.csv`` and
the paper-style figures. A solve that does not converge still writes its last iterate and says
so (``converged: false``); the CLI then exits with code 3.
"""

from __future__ import annotations

import contextlib
import inspect
import json
import math
import time
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from racesim.core import interrupts, registry
from racesim.core.codegen import cache_dir, compiler_found
from racesim.core.errors import ConfigError, SolveError
from racesim.io.atomic import atomic_write_text
from racesim.io.csvio import format_csv, read_csv
from racesim.io.loading import check_keys
from racesim.io.yamlio import plain
from racesim.lap import track_defaults
from racesim.lap.sliding import describe as describe_sliding
from racesim.lap.sliding import saws, sliding_spans
from racesim.model import CarOnTrack
from racesim.ocp import InitialGuess, Radau
from racesim.ocp.mesh import continuation_levels

#: Tuned IPOPT settings for the lap problem. Near the optimum the scaled dual infeasibility of
#: this problem stalls around 1e-3 while the objective changes by < 1e-8 relative per
#: iteration, so a strict ``tol`` only adds hundreds of creeping iterations: the solve is
#: accepted once the objective has settled (``acceptable_*``) with the constraints satisfied.
LAP_IPOPT: dict = {
    "tol": 1e-6,
    "acceptable_tol": 1e-2,
    "acceptable_constr_viol_tol": 1e-6,
    "acceptable_obj_change_tol": 1e-5,
    "acceptable_iter": 8,
}


#: ``jit: auto`` compiles the interval derivatives from this many collocation points on: below it the one-off
#: compile (about a minute) costs more than it saves (a 450-point Darlington solve takes about a minute)
JIT_MIN_POINTS = 600
#: settings whose value may be ``auto`` (derived from the track: racesim.lap.track_defaults)
AUTO_KEYS = ("intervals", "coarse_intervals", "qss_step", "jit")
#: settings that count something: a fraction is refused, not truncated
WHOLE_KEYS = ("intervals", "degree", "max_degree", "refine_passes", "max_iter")
#: the line the quasi-steady guess runs on (``solver.guess_line``)
GUESS_LINES = ("minimum_curvature", "centre")
#: clearance (m) the minimum-curvature guess line keeps from each boundary beyond the car's half track
LINE_CLEARANCE = 0.5


def _doc(description: str, valid: str = "", kind: str = "") -> dict[str, Any]:
    """Field metadata of an options section: its reference-documentation text (``racesim.docgen``; ``kind``
    names the type of a field whose default, None, is ``auto``)."""
    return {"racesim.option": {"description": description, "valid": valid, "kind": kind}}


def _auto_option(converter: Any, description: str, valid: str, kind: str) -> Any:
    """An options field whose default, None, reads ``auto`` (derived when the solve starts: ``resolve_auto``)."""
    return attrs.field(default=None, converter=converter, metadata=_doc(description, valid, kind))


def _option(default: Any, description: str, kind: type | None = None, valid: str = "") -> Any:
    """An attrs field of an options section with its reference-documentation text (``docgen``)."""
    meta = _doc(description, valid)
    if kind in (int, float):
        return attrs.field(default=default, converter=kind, metadata=meta)
    return attrs.field(default=default, metadata=meta)


@attrs.frozen
class SolverOptions:
    """The scenario's ``solver:`` section."""

    backend: str = _option("casadi_lgr", "optimal-control backend: a registry key of `racesim.ocp_backends`")
    intervals: int | None = _auto_option(
        attrs.converters.optional(int),
        "mesh intervals: a number gives a uniform mesh; `auto` (the default) grades the interval length with "
        "the corner radius, half the radius between 5 and 20 m (racesim.lap.track_defaults; printed)",
        "auto, or 4 to 20000",
        "auto or integer",
    )
    degree: int = _option(3, "LGR collocation degree per interval", int, "1 to 12")
    coarse_intervals: tuple[int, ...] | None = _auto_option(
        attrs.converters.optional(continuation_levels),
        "continuation of a cold start: solve these uniform meshes in turn, the first from the quasi-steady "
        "guess, each next one and then `intervals` from the one before (levels not below `intervals` are "
        "skipped; 0 turns it off; a level that does not converge in 400 iterations hands its best iterate "
        "on). `auto` (the default) is none: a coarse mesh does not resolve a road course's corners and its "
        "optimum is another lap (racesim.lap.track_defaults). On an oval the doubling pays: on Darlington at "
        "250-1000 intervals, curved and flat, 60 then 120 took 32-132 final-pass iterations where 60 alone "
        "took 86-175",
        "auto, 0, or a whole number or increasing list of whole numbers from 4 to 20000",
        "auto or list",
    )
    refine: bool = _option(False, "hp mesh refinement (Patterson-Hager-Rao) to `mesh_tolerance`")
    jit: bool | None = _auto_option(
        None,
        "compile the interval derivatives with the C compiler (cached by content hash in "
        "`$RACESIM_CACHE_DIR/ocp`): about a minute once per car model and degree, then iterations about 3x "
        f"faster. `auto` (the default): compile when the mesh has at least {JIT_MIN_POINTS} collocation points "
        "and a C compiler is found, and fall back to CasADi's virtual machine if compiling fails",
        "auto, true or false",
        "auto or true/false",
    )
    mesh_tolerance: float = _option(1e-3, "relative collocation error every interval must reach", float, "> 0")
    max_degree: int = _option(8, "highest degree refinement may raise an interval to (then it splits)", int, "> 0")
    refine_passes: int = _option(20, "most refinement passes (solves)", int, "> 0")
    max_iter: int = _option(1500, "IPOPT iteration limit per solve", int, "1 to 1000000")
    qss_step: float | None = _auto_option(
        attrs.converters.optional(float),
        "station step of the quasi-steady initial guess, m; `auto` (the default): half the 5th-percentile "
        "corner radius, 8 to 40 m",
        "auto, or > 0",
        "auto or number",
    )
    guess_line: str = _option(
        "minimum_curvature",
        "line the quasi-steady initial guess runs on: `minimum_curvature` (the least-curvature line inside the "
        "track less the car's half track and 0.5 m, racesim.qss.racing_line) or `centre`",
        valid="minimum_curvature, centre",
    )
    output_step: float = _option(1.0, "row step of `solution.csv`, m", float, "> 0")
    slide_limit: float = _option(
        2.0,
        "warn when a converged solution runs a front tyre beyond this multiple of the slip angle of its "
        "pure-slip lateral-force peak at any collocation point while the steering saws (racesim.lap.sliding): "
        "the mark of a spurious local optimum (other tyres beyond it are listed as `other_sliding`, a note: "
        "oversteer and a saturated front tyre in a steady corner can be optimal); 0 turns the check off",
        float,
        "0, or a number >= 1",
    )
    slide_retry: bool = _option(
        True,
        "when a cold start's solution slides (`slide_limit`), solve once more from a quasi-steady guess at "
        "half the station step (at most 10 m) and keep the converged solution with the lower J",
    )
    ipopt: dict = attrs.field(
        factory=dict,
        metadata=_doc("IPOPT options (without the `ipopt.` prefix) over the lap defaults `LAP_IPOPT`", "name: value"),
    )
    regularisation: dict = attrs.field(
        factory=dict,
        metadata=_doc(
            "weights R_i of the Section 5 cost: `delta_acc` (s^4/rad^2), `kappa_rate` (s^2), `rear_slip_power` "
            "(W^-2); defaults 1e-3, 1e-3, 1e-11",
            ">= 0",
        ),
    )

    def __attrs_post_init__(self) -> None:
        if self.intervals is not None and not 4 <= self.intervals <= 20000:
            raise ValueError("solver.intervals must be between 4 and 20000")
        if not 1 <= self.max_iter <= 1_000_000:
            raise ValueError("solver.max_iter must be between 1 and 1000000")
        if not 1 <= self.degree <= 12:
            raise ValueError("solver.degree must be between 1 and 12")
        if not all(4 <= n <= 20000 for n in self.coarse_intervals or ()):
            raise ValueError("solver.coarse_intervals must be 0 or numbers of intervals between 4 and 20000")
        if self.guess_line not in GUESS_LINES:
            raise ValueError(f"solver.guess_line must be one of {', '.join(GUESS_LINES)}")
        if not (self.slide_limit == 0 or 1 <= self.slide_limit < math.inf):
            raise ValueError("solver.slide_limit must be 0 or a finite number >= 1")


def _finite(value: float) -> bool:
    """``math.isfinite`` that also answers (False) for an int too large for a float (e.g. ``10**400``)."""
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def _continuation(value: Any) -> bool:
    """Whether ``value`` is a valid ``solver.coarse_intervals``: 0, a count, or an increasing list of counts."""
    try:
        levels = continuation_levels(value)
    except (TypeError, ValueError):
        return False
    return all(4 <= n <= 20000 for n in levels)


def solver_options(data: Any, file: str | None, key: str) -> SolverOptions:
    """Loader of the ``solver:`` scenario section (registered in racesim.scenario.SECTIONS)."""
    if data is None:
        return SolverOptions()
    if not isinstance(data, dict):
        raise ConfigError("wrong type", file=file, key=key, expected="a mapping", found=data)
    check_keys(data, {f.name: False for f in attrs.fields(SolverOptions)}, file, prefix=f"{key}.")
    data = {k: None if k in AUTO_KEYS and v == "auto" else v for k, v in data.items()}
    for name in ("ipopt", "regularisation"):
        value = data.get(name, {})
        if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
            raise ConfigError(
                "wrong type", file=file, key=f"{key}.{name}", expected="a mapping of names to values", found=value
            )
    for name, value in data.get("regularisation", {}).items():
        if name not in ("delta_acc", "kappa_rate", "rear_slip_power"):
            raise ConfigError(
                "unknown weight",
                file=file,
                key=f"{key}.regularisation.{name}",
                expected="delta_acc, kappa_rate, rear_slip_power",
            )
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value) or value < 0:
            raise ConfigError(
                "bad value", file=file, key=f"{key}.regularisation.{name}", expected="a finite number >= 0", found=value
            )
    for name, value in data.get("ipopt", {}).items():
        if (isinstance(value, (int, float)) and not _finite(value)) or not isinstance(value, (str, int, float)):
            raise ConfigError(
                "bad value", file=file, key=f"{key}.ipopt.{name}", expected="a finite number or a string", found=value
            )
    for name in ("intervals", "degree", "max_degree", "refine_passes", "max_iter", "mesh_tolerance", "qss_step",
                 "output_step"):  # fmt: skip
        value = data.get(name)
        if value is not None and (
            isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value) or value <= 0
        ):
            expected = "auto or a finite number > 0" if name in AUTO_KEYS else "a finite number > 0"
            raise ConfigError("bad value", file=file, key=f"{key}.{name}", expected=expected, found=value)
        if value is not None and name in WHOLE_KEYS and value != int(value):  # 30.5 intervals is not 30
            expected = "auto or a whole number" if name in AUTO_KEYS else "a whole number"
            raise ConfigError("bad value", file=file, key=f"{key}.{name}", expected=expected, found=value)
    value = data.get("slide_limit")
    if value is not None and (
        isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value)
        or not (value == 0 or value >= 1)
    ):  # fmt: skip
        raise ConfigError("bad value", file=file, key=f"{key}.slide_limit", expected="0 (off) or a finite number >= 1",
                          found=value)  # fmt: skip
    value = data.get("coarse_intervals")
    if value is not None and not _continuation(value):
        raise ConfigError("bad value", file=file, key=f"{key}.coarse_intervals",
                          expected="auto, 0 (off), or a whole number or increasing list of whole numbers from 4 "
                          "to 20000", found=value)  # fmt: skip
    for flag in ("refine", "slide_retry", *(["jit"] if data.get("jit") is not None else [])):
        if flag in data and not isinstance(data[flag], bool):
            raise ConfigError("wrong type", file=file, key=f"{key}.{flag}", expected="true or false", found=data[flag])
    if "backend" in data and not isinstance(data["backend"], str):
        raise ConfigError(
            "wrong type", file=file, key=f"{key}.backend", expected="a registry key", found=data["backend"]
        )
    try:
        return SolverOptions(**data)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ConfigError(f"bad solver option ({exc})", file=file, key=key) from None


solver_options.options_class = SolverOptions  # type: ignore[attr-defined]


@attrs.frozen
class LapResult:
    model: CarOnTrack
    solution: Any
    table: dict[str, np.ndarray]
    summary: dict[str, Any]
    qss_lap_s: float | None


def guess_from_qss(model: CarOnTrack, step: float, line: str = "minimum_curvature") -> tuple[InitialGuess, Any]:
    """The quasi-steady lap at stations ``step`` m apart along ``line`` (``GUESS_LINES``) as an initial guess.

    Returns the guess and the :class:`~racesim.qss.profile.QSSResult` (lap time, failed stations).
    """
    from racesim.qss.profile import solve_qss, stations
    from racesim.qss.racing_line import minimum_curvature_line

    n_line = None
    if line == "minimum_curvature":
        ch = model.car.chassis
        n_line = minimum_curvature_line(model.surface, stations(model.surface.length, step),
                                        margin=max(ch.w_f, ch.w_r) + LINE_CLEARANCE)  # fmt: skip
    res = solve_qss(model, step=step, n_line=n_line)
    values = dict(res.states)
    values["t"] = res.t
    values.update(rates_along(res.t, res.lap_time_s, values))
    return InitialGuess(res.s, values), res


def describe_failed_stations(qss: Any, most: int = 6) -> str:
    """One line naming the quasi-steady stations that found no plausible steady state."""
    listed = ", ".join(f"{x:.0f}" for x in qss.failed_s[:most])
    more = f" and {len(qss.failed_s) - most} more" if len(qss.failed_s) > most else ""
    return (f"quasi-steady lap: no plausible steady state at {len(qss.failed_s)} of {len(qss.s)} stations "
            f"(s = {listed}{more} m): their states are interpolated from the neighbouring stations")  # fmt: skip


def rates_along(t: np.ndarray, lap_time: float, values: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The rate variables that a steady-state profile leaves out, as time derivatives along it.

    The steer rate ``delta_rate`` (rad/s) and acceleration ``delta_acc`` (rad/s^2) and the slip-ratio
    rates ``kappa_rate_*`` (1/s) from periodic central differences in the profile's time ``t`` (s, one
    lap ``lap_time``; second order on the uneven times). Without them the collocated rows ``delta' = delta_rate``, ``kappa' = kappa_rate``
    start far from zero (by up to 400 scaled units on a road course) wherever the profile's steer or
    slips change.
    """
    t_ext = np.concatenate([[t[-1] - lap_time], t, [t[0] + lap_time]])

    def rate(x: np.ndarray) -> np.ndarray:
        return np.gradient(np.concatenate([[x[-1]], x, [x[0]]]), t_ext)[1:-1]

    out = {}
    if "delta" in values:
        out["delta_rate"] = rate(values["delta"])
        out["delta_acc"] = rate(out["delta_rate"])
    for name in [k for k in values if k.startswith("kappa_")]:
        out[f"kappa_rate_{name[len('kappa_') :]}"] = rate(values[name])
    return out


def guess_from_csv(path: Path, model: CarOnTrack) -> InitialGuess:
    """A warm start from an earlier ``solution.csv`` (any grid; missing columns default)."""
    table = read_csv(path, required=["s"])
    values = {}
    names = [*model.states.names, *model.controls.names, *model.algebraics.names]
    for name in names:
        if name in table.header:
            values[name] = table.column(name)
    s = table.column("s")
    if len(s) < 4:
        raise ConfigError("too few rows for a warm start", file=path, expected="at least 4")
    return InitialGuess(s, values)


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
    intervals = chosen.mesh.intervals if chosen.mesh is not None else opts.intervals
    return cls(
        model.lap_problem(),
        transcription=Radau(degree=opts.degree, intervals=intervals),
        refinement=refinement,
        options=options,
        progress=progress,
        **extra,
    )


def solution_table(model: CarOnTrack, sol: Any, step: float) -> dict[str, np.ndarray]:
    """States, controls, loads and every model output on a uniform s grid, plus the 3D position."""
    L = model.surface.length
    n_rows = max(int(np.ceil(L / step)), 8)
    s = np.linspace(0.0, L, n_rows, endpoint=False)
    sampled = sol.sample(s)
    table = {"s": s}
    for k, v in sampled.items():
        if k != "s":
            table[k] = np.asarray(v, dtype=float)
    pos = model.surface.position(s, table["n"])
    table["x"], table["y"], table["z"] = pos[:, 0], pos[:, 1], pos[:, 2]
    return table


def write_table(path: Path, table: dict[str, np.ndarray], comments: list[str]) -> None:
    header = list(table)
    data = np.column_stack([table[k] for k in header])
    atomic_write_text(path, format_csv(header, data, comments))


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
    car = car or scenario.car()
    surface = scenario.track().surface(surface_kind, direction=scenario.direction)
    model = CarOnTrack(car, surface, regularisation=opts.regularisation)
    if warm_start is not None:  # a solution to start from is already a racing line: no continuation before it
        opts = attrs.evolve(opts, coarse_intervals=0)
    opts, chosen = resolve_auto(model, opts)
    if chosen.note:
        progress(chosen.note)
    qss_lap, qss = None, None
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
        "car": car.name,
        "qss_lap_time_s": qss_lap,
        "qss_failed_stations_s": list(qss.failed_s) if qss is not None else [],
        "settings": {"qss_step_m": opts.qss_step, "guess_line": opts.guess_line, "chosen": chosen.note or None},
        "warnings": warnings,
        "sliding": [attrs.asdict(span) for span in spans],
        "other_sliding": [attrs.asdict(span) for span in rear],
        "slide_retry": retry,
        "paper_table_1_s": {"measured": 30.60, "industrial": 29.78, "optimal_flat": 30.48, "optimal_curved": 30.63},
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
