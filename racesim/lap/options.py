"""The ``solver:`` section of a scenario: :class:`SolverOptions` (declared with units and ranges) and its loader.

Every option is documented in ``docs/yaml_reference.md`` (generated from these declarations); ``auto``
values are derived from the track (:mod:`racesim.lap.track_defaults`).
"""

from __future__ import annotations

import math
from typing import Any

import attrs

from racesim.core.fields import (
    FieldError,
    choice,
    custom,
    finite,
    flag,
    integer,
    is_number,
    number_at_least,
    scalar,
    table,
    text,
)
from racesim.core.params import from_mapping, quantity
from racesim.ocp.casadi_lgr import COLD_BARRIERS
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


#: ``jit: auto`` compiles the interval derivatives from this many collocation points on. The compile is once per
#: car model and degree (cached by content hash, for every mesh and both surfaces): on ``make demo``'s
#: 450-point Darlington it took 35 s, and the first curved solve took 66.3 s in all compiled against 66.5 s on
#: CasADi's virtual machine (291 iterations, 24.5 s against 60.5 s); every later solve gains the 2.5x. Below
#: about 400 points a first solve does not win the compile back. With the derivatives' common terms merged
#: (2026-12-25) the compile takes 16 s, and a 180-point solve 21.7 s on the virtual machine against 11.8 s compiled:
#: still no gain for a first solve there
JIT_MIN_POINTS = 400


#: the line the quasi-steady guess runs on (``solver.guess_line``)
GUESS_LINES = ("minimum_curvature", "centre")

#: bounds of a mesh's interval count
MIN_INTERVALS, MAX_INTERVALS = 4, 20000

#: the weights of the Section 5 cost a scenario may set (``solver.regularisation``)
REGULARISATION_WEIGHTS = ("delta_acc", "kappa_rate", "rear_slip_power")

_LEVELS = "0, or a whole number or increasing list of whole numbers from 4 to 20000"


def _levels(value: Any) -> tuple[int, ...]:
    """``solver.coarse_intervals`` from a file: 0, a count, or an increasing list of counts (4 to 20000)."""
    try:
        levels = continuation_levels(value)
    except (TypeError, ValueError):
        raise FieldError("bad value", "`auto`, " + _LEVELS) from None
    if not all(MIN_INTERVALS <= n <= MAX_INTERVALS for n in levels):
        raise FieldError("bad value", "`auto`, " + _LEVELS)
    return levels


def _slide_limit(value: Any) -> float:
    """``solver.slide_limit`` from a file: 0 (off) or a finite number >= 1."""
    if not is_number(value) or not finite(value) or not (value == 0 or value >= 1):
        raise FieldError("bad value", "0 (off) or a finite number >= 1")
    return float(value)


@attrs.frozen
class SolverOptions:
    """The scenario's ``solver:`` section."""

    backend: str = text(
        "optimal-control backend: a registry key of `racesim.ocp_backends`",
        default="casadi_lgr",
        valid="a registry key",
    )
    intervals: int | None = integer(
        "-",
        "mesh intervals: a number gives a uniform mesh; `auto` (the default) grades the interval length with "
        "the corner radius, half the radius between 5 and 20 m (racesim.lap.track_defaults; printed)",
        lower=MIN_INTERVALS,
        upper=MAX_INTERVALS,
        auto=True,
    )
    degree: int = integer("-", "LGR collocation degree per interval", default=3, lower=1, upper=12)
    coarse_intervals: tuple[int, ...] | None = custom(
        "continuation of a cold start: solve these uniform meshes in turn, the first from the quasi-steady "
        "guess, each next one and then `intervals` from the one before (levels not below `intervals` are "
        "skipped; 0 turns it off; a level that does not converge in 400 iterations hands its best iterate "
        "on). `auto` (the default) is none: a coarse mesh does not resolve a road course's corners and its "
        "optimum is another lap (racesim.lap.track_defaults). On an oval the doubling pays: on Darlington at "
        "250-1000 intervals, curved and flat, 60 then 120 took 32-132 final-pass iterations where 60 alone "
        "took 86-175",
        _levels,
        kind="`auto` or list",
        valid="`auto`, " + _LEVELS,
        auto=True,
        converter=attrs.converters.optional(continuation_levels),
    )
    cold_barrier: str = choice(
        "IPOPT barrier of a cold start: `adaptive` (Nocedal-Waechter-Waltz, capped at 0.1), `monotone` (IPOPT's "
        "default), or `auto` (the default): monotone on the first level of a continuation (`coarse_intervals`), "
        "adaptive on the full mesh. On road courses the monotone barrier sat at 0.1 for 140-170 iterations "
        "where the adaptive one took 40-60; on Darlington's 60-interval level the adaptive one found an "
        "optimum from which the 500-interval solve took 187 iterations (90.6 s in all), the monotone one "
        "23 (18.9 s); on the flat surface the monotone level is slower (66.6 s against 36.2 s, docs/results.md)",
        COLD_BARRIERS,
        default="auto",
    )
    refine: bool = flag("hp mesh refinement (Patterson-Hager-Rao) to `mesh_tolerance`", default=False)
    jit: bool | None = flag(
        "compile the interval derivatives with the C compiler (cached by content hash in "
        "`$RACESIM_CACHE_DIR/ocp`): about a minute once per car model and degree, then iterations about 3x "
        f"faster. `auto` (the default): compile when the mesh has at least {JIT_MIN_POINTS} collocation points "
        "and a C compiler is found, and fall back to CasADi's virtual machine if compiling fails",
        auto=True,
    )
    mesh_tolerance: float = quantity(
        "-", "relative collocation error every interval must reach", default=1e-3, lower=0.0, lower_open=True
    )
    max_degree: int = integer(
        "-", "highest degree refinement may raise an interval to (then it splits)", default=8, lower=1
    )
    refine_passes: int = integer("-", "most refinement passes (solves)", default=20, lower=1)
    max_iter: int = integer("-", "IPOPT iteration limit per solve", default=1500, lower=1, upper=1_000_000)
    qss_step: float | None = quantity(
        "m",
        "station step of the quasi-steady initial guess; `auto` (the default): half the 5th-percentile "
        "corner radius, 8 to 40 m",
        lower=0.0,
        lower_open=True,
        auto=True,
    )
    guess_line: str = choice(
        "line the quasi-steady initial guess runs on: `minimum_curvature` (the least-curvature line inside the "
        "track less the car's half track and 0.5 m, racesim.qss.racing_line) or `centre`",
        GUESS_LINES,
        default="minimum_curvature",
    )
    output_step: float = quantity("m", "row step of `solution.csv`", default=1.0, lower=0.0, lower_open=True)
    slide_limit: float = custom(
        "warn when a converged solution runs a front tyre beyond this multiple of the slip angle of its "
        "pure-slip lateral-force peak at any collocation point while the steering saws (racesim.lap.sliding): "
        "the mark of a spurious local optimum (other tyres beyond it are listed as `other_sliding`, a note: "
        "oversteer and a saturated front tyre in a steady corner can be optimal); 0 turns the check off",
        _slide_limit,
        kind="number",
        valid="0, or a number >= 1",
        default=2.0,
        converter=float,
    )
    slide_retry: bool = flag(
        "when a cold start's solution slides (`slide_limit`), solve once more from a quasi-steady guess at "
        "half the station step (at most 10 m) and keep the converged solution with the lower J",
        default=True,
    )
    ipopt: dict = table(
        "IPOPT options (without the `ipopt.` prefix) over the lap defaults `LAP_IPOPT`",
        value=scalar,
        valid="name: a number or a string",
    )
    regularisation: dict = table(
        "weights R_i of the Section 5 cost: `delta_acc` (s^4/rad^2), `kappa_rate` (s^2), `rear_slip_power` "
        "(W^-2); defaults 1e-3, 1e-3, 1e-11",
        keys=REGULARISATION_WEIGHTS,
        value=number_at_least(0.0),
        valid="name: a number >= 0",
    )

    def __attrs_post_init__(self) -> None:
        if self.intervals is not None and not MIN_INTERVALS <= self.intervals <= MAX_INTERVALS:
            raise ValueError("solver.intervals must be between 4 and 20000")
        if not 1 <= self.max_iter <= 1_000_000:
            raise ValueError("solver.max_iter must be between 1 and 1000000")
        if not 1 <= self.degree <= 12:
            raise ValueError("solver.degree must be between 1 and 12")
        if not all(MIN_INTERVALS <= n <= MAX_INTERVALS for n in self.coarse_intervals or ()):
            raise ValueError("solver.coarse_intervals must be 0 or numbers of intervals between 4 and 20000")
        if self.guess_line not in GUESS_LINES:
            raise ValueError(f"solver.guess_line must be one of {', '.join(GUESS_LINES)}")
        if not (self.slide_limit == 0 or 1 <= self.slide_limit < math.inf):
            raise ValueError("solver.slide_limit must be 0 or a finite number >= 1")


def solver_options(data: Any, file: str | None = None, key: str = "solver") -> SolverOptions:
    """The ``solver:`` section from a file (empty or null: every default); a ConfigError names the key path."""
    if data is None:
        return SolverOptions()
    return from_mapping(SolverOptions, data, file=file, key=key)
