"""Sweep files and the ``sweep:`` section of a scenario: loading and validation.

A sweep file (``file_kind`` 'sweep': it has ``scenario`` and ``parameters``)::

    schema_version: 1
    name: Darlington rear springs
    scenario: darlington.yaml            # relative to this file
    method: grid                         # grid | random | lhs
    parameters:
      car.suspension.k_rl: 40e3:80e3:5
      car.powertrain.brake_balance: [0.43, 0.45, 0.47]
    solver: {intervals: 100}             # over the scenario's solver section

A scenario may carry the same keys (without ``schema_version`` and ``scenario``) in its ``sweep:``
section; ``racesim sweep SCENARIO.yaml`` then uses them.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from racesim.core.errors import ConfigError
from racesim.core.params import close_matches
from racesim.io import yamlio
from racesim.io.loading import check_schema, resolve_reference
from racesim.sweep.spec import METHODS, Dimension, normalise_path, parse_values

#: top-level keys of a sweep file: key -> {required, description}
SWEEP_KEYS: dict[str, Any] = {
    "schema_version": {"required": True, "description": "file format version, 1"},
    "name": {"required": False, "description": "a label for the sweep (default: the file name)"},
    "scenario": {"required": True, "description": "scenario file, relative to this file"},
    "parameters": {
        "required": True,
        "description": "mapping parameter path (`car.suspension.k_rl`, `car.tyres.fr.mu_x1`, "
        "`car.powertrain.brake_balance`, `car.aero.<field>`) -> values: `start:stop:count`, a list, "
        "a number (fixed), or a range `start:stop` / `{start, stop}` for random and lhs",
    },
    "method": {
        "required": False,
        "description": "`grid` (default: every combination), `random` or `lhs` (Latin hypercube) over the ranges",
    },
    "count": {"required": False, "description": "number of points for random and lhs"},
    "seed": {"required": False, "description": "random seed for random and lhs (default 0)"},
    "surface": {"required": False, "description": "flat or curved (default: the scenario's)"},
    "solver": {
        "required": False,
        "description": "solver options over the scenario's `solver:` section "
        "(mesh refinement is off in sweeps: every point uses the nominal's NLP)",
    },
    "point_max_iter": {
        "required": False,
        "description": "IPOPT iteration limit of each point (default: solver.max_iter)",
    },
    "workers": {"required": False, "description": "worker processes of the embedded Dask LocalCluster (default 2)"},
    "threads_per_worker": {"required": False, "description": "threads per worker (default 1)"},
    "scheduler": {
        "required": False,
        "description": "address of an existing Dask scheduler (default: embedded "
        "LocalCluster); workers need racesim and the scenario files at the same paths",
    },
    "best": {"required": False, "description": "number of best points printed and written to best.csv (default 10)"},
}

#: keys of a scenario's ``sweep:`` section
SECTION_KEYS = [k for k in SWEEP_KEYS if k not in ("schema_version", "scenario")]


@attrs.frozen
class SweepConfig:
    """A validated sweep: scenario, dimensions, sampling and how to run it."""

    scenario: Path
    dims: tuple[Dimension, ...] = ()
    name: str = "sweep"
    method: str = "grid"
    count: int | None = None
    seed: int = 0
    surface: str | None = None
    solver: dict[str, Any] = attrs.field(factory=dict)
    point_max_iter: int | None = None
    workers: int = 2
    threads_per_worker: int = 1
    scheduler: str | None = None
    best: int = 10
    file: str | None = None


#: most local Dask worker processes a sweep may start: four per core (each holds a model and a solver, about
#: 0.3-1 GiB; 100000 of them made the machine swap and ignore Ctrl-C)
MAX_WORKERS = 4 * (os.cpu_count() or 1)
#: largest value of each whole-number setting
HIGHEST = {"count": 100_000, "seed": 2**32 - 1, "point_max_iter": 1_000_000, "workers": MAX_WORKERS,
           "threads_per_worker": 64, "best": 100_000}  # fmt: skip


def _int(data: Mapping[str, Any], key: str, file: str | None, low: int) -> int | None:
    if key not in data or data[key] is None:
        return None
    value = data[key]
    high = HIGHEST.get(key)
    if isinstance(value, bool) or not isinstance(value, int) or value < low or (high is not None and value > high):
        span = f"from {low} to {high}" if high is not None else f">= {low}"
        raise ConfigError("bad value", file=file, key=key, expected=f"a whole number {span}", found=value)
    return value


def _options(data: Mapping[str, Any], file: str | None, allowed: list[str]) -> dict[str, Any]:
    for k in data:
        if k not in allowed:
            raise ConfigError(
                "unknown key" + close_matches(str(k), allowed),
                file=file,
                key=str(k),
                expected="one of: " + ", ".join(allowed),
            )
    out: dict[str, Any] = {}
    params = data.get("parameters", {}) or {}
    if not isinstance(params, Mapping):
        raise ConfigError("wrong type", file=file, key="parameters", expected="a mapping path -> values")
    out["dims"] = tuple(
        parse_values(normalise_path(str(p)), v, file=file, key=f"parameters.{p}") for p, v in params.items()
    )
    if "name" in data:
        out["name"] = str(data["name"])
    method = data.get("method", "grid")
    if method not in METHODS:
        raise ConfigError("unknown method", file=file, key="method", expected=" or ".join(METHODS), found=method)
    out["method"] = method
    for key, low in (
        ("count", 1),
        ("seed", 0),
        ("point_max_iter", 1),
        ("workers", 1),
        ("threads_per_worker", 1),
        ("best", 1),
    ):
        value = _int(data, key, file, low)
        if value is not None:
            out[key] = value
    if "surface" in data:
        if data["surface"] not in ("flat", "curved"):
            raise ConfigError("bad value", file=file, key="surface", expected="flat or curved", found=data["surface"])
        out["surface"] = data["surface"]
    if "solver" in data:
        from racesim.lap.options import solver_options

        try:
            solver_options(data["solver"], file, "solver")  # validates the keys and values
        except OverflowError:  # an integer beyond float range (math.isfinite in solver_options overflows)
            raise ConfigError(
                "bad value", file=file, key="solver", expected="finite numbers", found="a number out of range"
            ) from None
        out["solver"] = dict(data["solver"] or {})  # `solver:` left empty (null) means no overrides
    if "scheduler" in data:
        out["scheduler"] = str(data["scheduler"])
    return out


def sweep_section(data: Any, file: str | None, key: str) -> dict[str, Any]:
    """A scenario's ``sweep:`` section: the keys of a sweep file except ``schema_version`` and ``scenario``.

    Loader registered in racesim.scenario.SECTIONS when :mod:`racesim.sweep` is imported.
    """
    if not isinstance(data, Mapping):
        raise ConfigError("wrong type", file=file, key=key, expected="a mapping", found=data)
    try:
        _options(data, file, SECTION_KEYS)
    except ConfigError as exc:
        raise exc.at(file, key) from None
    return dict(data)


def load_sweep(path: str | Path) -> SweepConfig:
    """A sweep file, or a scenario file (its ``sweep:`` section, possibly empty)."""
    from racesim.scenario import file_kind

    file = str(path)
    data = yamlio.load(path)
    kind = file_kind(data)
    if kind == "scenario":
        section = data.get("sweep") or {}
        if not isinstance(section, Mapping):
            raise ConfigError("wrong type", file=file, key="sweep", expected="a mapping", found=section)
        try:
            opts = _options(section, file, SECTION_KEYS)
        except ConfigError as exc:
            raise exc.at(None, "sweep") from None
        opts.setdefault("name", str(data.get("name", Path(file).stem)) + " sweep")
        return SweepConfig(scenario=Path(file), file=file, **opts)
    data = check_schema(data, file, "sweep")
    for k, spec in SWEEP_KEYS.items():
        if spec["required"] and k not in data:
            raise ConfigError("missing key", file=file, key=k, expected=spec["description"])
    if not isinstance(data["scenario"], str):
        raise ConfigError("wrong type", file=file, key="scenario", expected="a file path", found=data["scenario"])
    scenario = resolve_reference(data["scenario"], file, "scenario")
    opts = _options({k: v for k, v in data.items() if k not in ("schema_version", "scenario")}, file, SECTION_KEYS)
    opts.setdefault("name", Path(file).stem)
    return SweepConfig(scenario=Path(scenario), file=file, **opts)


def checked_points(cfg: SweepConfig, car: Any) -> tuple[list[str], list[dict]]:
    """The sweep's parameter paths and points, checked against ``car`` before any solve: every path a numeric
    parameter of the model, every value within its parameter's range (ConfigError naming the sweep file)."""
    from racesim.sweep import spec

    paths = [d.path for d in cfg.dims]
    spec.check_paths(car, paths, file=cfg.file)
    pts = spec.points(cfg.dims, cfg.method, count=cfg.count, seed=cfg.seed)
    spec.check_values(car, pts, file=cfg.file)
    return paths, pts
