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

from racesim.core.fields import FieldError, choice, custom, integer, text
from racesim.core.params import from_mapping
from racesim.io import yamlio
from racesim.io.loading import check_schema, resolve_reference
from racesim.sweep.spec import METHODS, Dimension, normalise_path, parse_values

#: most local Dask worker processes a sweep may start: four per core (each holds a model and a solver, about
#: 0.3-1 GiB; 100000 of them made the machine swap and ignore Ctrl-C)
MAX_WORKERS = 4 * (os.cpu_count() or 1)

_PARAMETERS = (
    "mapping parameter path (`car.suspension.k_rl`, `car.tyres.fr.mu_x1`, `car.powertrain.brake_balance`, "
    "`car.aero.<field>`) -> values: `start:stop:count`, a list, a number (fixed), or a range `start:stop` / "
    "`{start, stop}` for random and lhs"
)


def _dimensions(value: Any) -> tuple[Dimension, ...]:
    """``parameters:`` as the sweep's dimensions (empty or null: none)."""
    if value is None:
        return ()
    if not isinstance(value, Mapping):
        raise FieldError("wrong type", "a mapping path -> values")
    return tuple(parse_values(normalise_path(str(p)), v, key=str(p)) for p, v in value.items())


def _solver_overrides(value: Any) -> dict[str, Any]:
    """``solver:`` over the scenario's section: validated as a ``solver:`` section, kept as written."""
    from racesim.lap.options import solver_options

    solver_options(value, None, "")  # validates the keys and values (a ConfigError names them)
    return dict(value or {})  # `solver:` left empty (null) means no overrides


@attrs.frozen(kw_only=True)
class SweepSection:
    """A scenario's ``sweep:`` section: the keys of a sweep file except ``schema_version`` and ``scenario``."""

    name: str | None = custom(
        "a label for the sweep (default: the file name)", str, kind="text", valid="text", default=None
    )
    parameters: tuple[Dimension, ...] = custom(_PARAMETERS, _dimensions, kind="mapping", valid="path: values",
                                              default=())  # fmt: skip
    method: str = choice(
        "`grid` (every combination), `random` or `lhs` (Latin hypercube) over the ranges", METHODS, default="grid"
    )
    count: int | None = integer("-", "number of points for random and lhs", default=None, lower=1, upper=100_000)
    seed: int = integer("-", "random seed for random and lhs", default=0, lower=0, upper=2**32 - 1)
    surface: str | None = choice("flat or curved (default: the scenario's)", ("flat", "curved"), default=None)
    solver: dict[str, Any] = custom(
        "solver options over the scenario's `solver:` section (mesh refinement is off in sweeps: every point "
        "uses the nominal's NLP)",
        _solver_overrides,
        kind="mapping",
        valid="keys of the `solver:` section",
        default=attrs.Factory(dict),
    )
    point_max_iter: int | None = integer(
        "-", "IPOPT iteration limit of each point (default: solver.max_iter)", default=None, lower=1, upper=1_000_000
    )
    warm_start: str = choice(
        "where each point starts: `nearest` (from its nearest solved neighbour nearer than the nominal, the "
        "nominal otherwise: chains outward from the nominal) or `nominal` (every point from the nominal)",
        ("nearest", "nominal"),
        default="nearest",
    )
    workers: int = integer("-", "worker processes of the embedded Dask LocalCluster", default=2, lower=1,
                         upper=MAX_WORKERS)  # fmt: skip
    threads_per_worker: int = integer("-", "threads per worker", default=1, lower=1, upper=64)
    scheduler: str | None = custom(
        "address of an existing Dask scheduler (default: embedded LocalCluster); workers need racesim and the "
        "scenario files at the same paths",
        str,
        kind="text",
        valid="an address",
        default=None,
    )
    best: int = integer("-", "number of best points printed and written to best.csv", default=10, lower=1,
                      upper=100_000)  # fmt: skip


@attrs.frozen(kw_only=True)
class SweepFile(SweepSection):
    """A sweep file: a scenario and the keys of its ``sweep:`` section (``parameters`` required)."""

    schema_version: int = integer("-", "file format version", lower=1, upper=1)
    scenario: str = text("scenario file, relative to this file", valid="a file path")
    parameters: tuple[Dimension, ...] = custom(_PARAMETERS, _dimensions, kind="mapping", valid="path: values")


#: the keys of a sweep file (declared by :class:`SweepFile`)
SWEEP_KEYS: tuple[str, ...] = tuple(f.name for f in attrs.fields(SweepFile))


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
    warm_start: str = "nearest"
    workers: int = 2
    threads_per_worker: int = 1
    scheduler: str | None = None
    best: int = 10
    file: str | None = None


def _config(section: SweepSection, scenario: Path, file: str | None, name: str) -> SweepConfig:
    keep = {f.name for f in attrs.fields(SweepConfig)} - {"scenario", "file", "dims", "name"}
    values = {k: v for k, v in attrs.asdict(section, recurse=False).items() if k in keep}
    return SweepConfig(scenario=scenario, file=file, dims=section.parameters, name=section.name or name, **values)


def sweep_section(data: Any, file: str | None = None, key: str = "sweep") -> SweepSection:
    """A scenario's ``sweep:`` section, validated (a ConfigError names the key path)."""
    return from_mapping(SweepSection, {} if data is None else data, file=file, key=key)


def load_sweep(path: str | Path) -> SweepConfig:
    """A sweep file, or a scenario file (its ``sweep:`` section, possibly empty)."""
    from racesim.scenario import file_kind

    file = str(path)
    data = yamlio.load(path)
    if file_kind(data) == "scenario":
        section = sweep_section(data.get("sweep"), file, "sweep")
        return _config(section, Path(file), file, str(data.get("name", Path(file).stem)) + " sweep")
    data = check_schema(data, file, "sweep")
    sweep = from_mapping(SweepFile, data, file=file)
    scenario = resolve_reference(sweep.scenario, file, "scenario")
    return _config(sweep, Path(scenario), file, Path(file).stem)


def checked_points(cfg: SweepConfig, car: Any) -> tuple[list[str], list[dict]]:
    """The sweep's parameter paths and points, checked against ``car`` before any solve: every path a numeric
    parameter of the model, every value within its parameter's range (ConfigError naming the sweep file)."""
    from racesim.sweep import spec

    paths = [d.path for d in cfg.dims]
    spec.check_paths(car, paths, file=cfg.file)
    pts = spec.points(cfg.dims, cfg.method, count=cfg.count, seed=cfg.seed)
    spec.check_values(car, pts, file=cfg.file)
    return paths, pts
