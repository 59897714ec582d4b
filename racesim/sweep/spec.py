"""What a sweep varies: parameter paths, their values, the sampling method and the points.

A dimension is one parameter path (``car.suspension.k_rl``: the car mapping of
:meth:`racesim.car.Car.to_mapping` below ``car.``) with either a list of values or a range:

- ``"40e3:80e3:5"`` or ``{start: 40e3, stop: 80e3, count: 5}``: 5 evenly spaced values (grid);
- ``"40e3:80e3"`` or ``{start: 40e3, stop: 80e3}``: a range to sample (random, lhs);
- ``"40e3,60e3,80e3"`` or ``[40e3, 60e3, 80e3]``: explicit values (grid); a single number: fixed.

Methods: ``grid`` (every combination of the dimensions' values), ``random`` (``count`` points
uniform over the ranges, seeded), ``lhs`` (Latin hypercube: ``count`` points, each range cut into
``count`` equal strata with exactly one point per stratum and dimension, seeded). Fixed values
join every point. Points are identified by a hash of their parameter values (:func:`point_id`),
so a resumed sweep recognises the points it already has whatever order they come in.

Symbols: ``v`` value of a parameter (its SI unit), ``n`` number of grid values, ``N`` ``count``.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from racesim.core.errors import ConfigError
from racesim.core.params import close_matches

METHODS = ("grid", "random", "lhs")
PREFIX = "car."
#: most points (and values of one dimension) a sweep may have: a bigger request is refused before it is made
MAX_POINTS = 100_000
#: mapping keys of the car that are not numeric parameters
_NOT_PARAMETERS = {"schema_version", "model", "name"}


@attrs.frozen
class Dimension:
    """One swept parameter: explicit ``values`` or a ``low``..``high`` range (SI units)."""

    path: str
    values: tuple[float, ...] | None = None
    low: float | None = None
    high: float | None = None

    @property
    def is_range(self) -> bool:
        return self.values is None


def _number(text: Any, key: str, file: str | None) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError, OverflowError):
        raise ConfigError("not a number", file=file, key=key, expected="a number", found=text) from None
    if not math.isfinite(value):
        raise ConfigError("not a finite number", file=file, key=key, expected="a finite number", found=text)
    return value


def _count(text: Any, key: str, file: str | None) -> int:
    try:
        n = int(str(text))
    except ValueError:
        raise ConfigError("bad count", file=file, key=key, expected="a whole number >= 1", found=text) from None
    if not 1 <= n <= MAX_POINTS:
        raise ConfigError(
            "bad count", file=file, key=key, expected=f"a whole number from 1 to {MAX_POINTS}", found=text
        )
    return n


def parse_values(path: str, spec: Any, *, file: str | None = None, key: str | None = None) -> Dimension:
    """A :class:`Dimension` from a ``--set`` string or a YAML value (see the module docstring)."""
    key = key or path
    if isinstance(spec, bool):
        raise ConfigError("bad values", file=file, key=key, expected="numbers", found=spec)
    if isinstance(spec, (int, float)):
        return Dimension(path, values=(_number(spec, key, file),))
    if isinstance(spec, str):
        text = spec.strip()
        if ":" in text:
            parts = text.split(":")
            if len(parts) not in (2, 3):
                raise ConfigError(
                    "bad range", file=file, key=key, expected="start:stop or start:stop:count", found=spec
                )
            lo, hi = _number(parts[0], key, file), _number(parts[1], key, file)
            if len(parts) == 2:
                return Dimension(path, low=lo, high=hi)
            n = _count(parts[2], key, file)
            return Dimension(path, values=tuple(float(v) for v in np.linspace(lo, hi, n)))
        values = tuple(_number(v, key, file) for v in text.split(",") if v.strip())
        if not values:
            raise ConfigError("no values", file=file, key=key, expected="at least one value", found=spec)
        return Dimension(path, values=values)
    if isinstance(spec, Sequence):
        if not spec:
            raise ConfigError("no values", file=file, key=key, expected="at least one value")
        return Dimension(path, values=tuple(_number(v, key, file) for v in spec))
    if isinstance(spec, Mapping):
        allowed = {"start", "stop", "count"}
        for k in spec:
            if k not in allowed:
                raise ConfigError(
                    "unknown key" + close_matches(str(k), sorted(allowed)),
                    file=file,
                    key=f"{key}.{k}",
                    expected="start, stop and optionally count",
                )
        if "start" not in spec or "stop" not in spec:
            raise ConfigError("a range needs start and stop", file=file, key=key, expected="{start, stop, count}")
        lo, hi = _number(spec["start"], f"{key}.start", file), _number(spec["stop"], f"{key}.stop", file)
        if "count" not in spec:
            return Dimension(path, low=lo, high=hi)
        n = _count(spec["count"], f"{key}.count", file)
        return Dimension(path, values=tuple(float(v) for v in np.linspace(lo, hi, n)))
    raise ConfigError("bad values", file=file, key=key, expected="a list, a range or a number", found=spec)


def parse_set(text: str) -> Dimension:
    """``PATH=SPEC`` of ``racesim sweep --set``."""
    if "=" not in text:
        raise ConfigError("bad --set", key=text, expected="PATH=start:stop:count or PATH=a,b,c")
    path, spec = text.split("=", 1)
    return parse_values(normalise_path(path.strip()), spec, key=f"--set {path.strip()}")


def normalise_path(path: str) -> str:
    """``suspension.k_rl`` and ``car.suspension.k_rl`` both mean the car's ``suspension.k_rl``."""
    return path if path.startswith(PREFIX) else PREFIX + path


# --------------------------------------------------------------------------- points
def points(dims: Sequence[Dimension], method: str = "grid", *, count: int | None = None, seed: int = 0) -> list[dict]:
    """The sweep's points (``{path: value}``), duplicates removed, in a reproducible order."""
    if method not in METHODS:
        raise ConfigError("unknown method", key="method", expected=" or ".join(METHODS), found=method)
    if not dims:
        raise ConfigError("nothing to sweep", key="parameters", expected="at least one parameter (--set PATH=...)")
    fixed = {d.path: d.values[0] for d in dims if not d.is_range and len(d.values) == 1}
    varying = [d for d in dims if d.path not in fixed]
    if method == "grid":
        for d in varying:
            if d.is_range:
                raise ConfigError(
                    "a grid needs values, not a bare range",
                    key=d.path,
                    expected="start:stop:count or a list",
                    found=f"{d.low}:{d.high}",
                )
        total = math.prod(len(d.values) for d in varying)
        if total > MAX_POINTS:
            raise ConfigError("too many grid points", key="parameters", expected=f"at most {MAX_POINTS}", found=total)
        combos = itertools.product(*(d.values for d in varying))
        out = [{**fixed, **dict(zip([d.path for d in varying], c))} for c in combos]
    else:
        if count is None or count < 1:
            raise ConfigError(f"method {method} needs a point count", key="count", expected="a whole number >= 1")
        if count > MAX_POINTS:
            raise ConfigError("too many points", key="count", expected=f"at most {MAX_POINTS}", found=count)
        for d in varying:
            if not d.is_range:
                raise ConfigError(
                    f"method {method} samples ranges",
                    key=d.path,
                    expected="start:stop",
                    found=",".join(f"{v:g}" for v in d.values),
                )
        rng = np.random.default_rng(seed)
        if method == "random":
            unit = rng.random((count, len(varying)))
        else:
            unit = latin_hypercube(count, len(varying), rng)
        lo = np.array([d.low for d in varying])
        hi = np.array([d.high for d in varying])
        values = lo + unit * (hi - lo)
        out = [{**fixed, **{d.path: float(values[i, j]) for j, d in enumerate(varying)}} for i in range(count)]
    seen: dict[str, dict] = {}
    for p in out:
        seen.setdefault(point_id(p), {k: float(v) for k, v in p.items()})
    return list(seen.values())


def latin_hypercube(n: int, d: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` points in the unit cube ``[0, 1)^d``: one point per stratum ``[k/n, (k+1)/n)`` per dimension."""
    strata = np.column_stack([rng.permutation(n) for _ in range(d)]) if d else np.zeros((n, 0))
    return (strata + rng.random((n, d))) / n


def point_id(values: Mapping[str, float]) -> str:
    """A short content hash of a point's parameter values (independent of their order)."""
    text = json.dumps(sorted((k, repr(float(v))) for k, v in values.items()))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# --------------------------------------------------------------------------- paths
def leaf_paths(car: Any) -> dict[str, Any]:
    """Every scalar entry of the car mapping by dotted path (``car.tyres.fr.mu_x1``): its value."""
    out: dict[str, Any] = {}

    def walk(node: Any, prefix: str) -> None:
        if isinstance(node, Mapping):
            for k, v in node.items():
                if k not in _NOT_PARAMETERS:
                    walk(v, f"{prefix}.{k}")
        else:
            out[prefix] = node

    walk(car.to_mapping(), "car")
    return out


def parameter_vector(car: Any) -> np.ndarray:
    """The flat parameter vector of every model of ``car`` (:meth:`racesim.car.Car.parameters`), without
    building the equations (which takes seconds): a point only needs its new parameter values."""
    return car.parameters().values


def check_values(car: Any, pts: Sequence[Mapping[str, float]], *, file: str | None = None) -> None:
    """Every value the points set is within its parameter's declared range (each path's smallest and largest
    value applied alone): a ConfigError naming the sweep file, the path and the range, before any solve
    (a ``brake_balance: 2.0`` was found only after the nominal solve, one failed point each)."""
    span: dict[str, tuple[float, float]] = {}
    for point in pts:
        for path, value in point.items():
            lo, hi = span.get(path, (value, value))
            span[path] = (min(lo, value), max(hi, value))
    for path, (lo, hi) in span.items():
        for value in sorted({lo, hi}):
            try:
                apply(car, {path: value})
            except ConfigError as exc:
                raise ConfigError(
                    f"a sweep value is out of the parameter's range ({exc.reason})",
                    file=file,
                    key=path,
                    expected=exc.expected,
                    found=value,
                ) from None


def apply(car: Any, values: Mapping[str, float]) -> Any:
    """``car`` with every ``car.<path>`` of ``values`` replaced (raises ConfigError on a bad value)."""
    for path, value in values.items():
        car = car.replace(path[len(PREFIX) :], float(value))
    return car


def check_paths(car: Any, paths: Sequence[str], *, file: str | None = None) -> None:
    """Raise ConfigError naming the path (with close matches) unless each is a numeric model parameter."""
    leaves = leaf_paths(car)
    numeric = {p for p, v in leaves.items() if isinstance(v, (int, float)) and not isinstance(v, bool)}
    layout = car.parameters()
    for path in paths:
        if path not in leaves:
            near = close_matches(path, sorted(numeric))
            if not near:
                head = path.rsplit(".", 1)[0]
                near = " (parameters there: " + ", ".join(sorted(p for p in numeric if p.startswith(head + "."))) + ")"
                if near.endswith(": )"):
                    near = ""
            raise ConfigError(
                "unknown parameter path" + near,
                file=file,
                key=path,
                expected="a numeric entry of the car, e.g. car.suspension.k_rl",
            )
        if path not in numeric:
            raise ConfigError("not a scalar numeric parameter", file=file, key=path, found=leaves[path])
        if path[len(PREFIX) :] not in layout:
            raise ConfigError("does not change the model (not one of its parameters)", file=file, key=path)
