"""The ``solver:`` section of a scenario: :class:`SolverOptions` (declared with units and ranges) and its loader.

Every option is documented in ``docs/yaml_reference.md`` (generated from these declarations); ``auto``
values are derived from the track (:mod:`racesim.lap.track_defaults`).
"""

from __future__ import annotations

import math
from typing import Any

import attrs

from racesim.core.errors import ConfigError
from racesim.io.loading import check_keys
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
