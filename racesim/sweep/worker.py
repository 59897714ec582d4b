"""Worker side of a sweep: build the NLP once per process, solve points warm-started from the nominal.

Each Dask worker process keeps a module-level cache (:data:`CACHE`) keyed by
:func:`model_key`, a content hash of the scenario's car mapping, track file, direction, surface,
solver options and component model classes. An entry holds the built
:class:`~racesim.ocp.casadi_lgr.CasadiLGR` backend and the nominal solution; a point then only
swaps the parameter vector ``p`` (same NLP structure for any parameter values of the same
component models) and warm-starts from the nominal primal and dual values::

    sol = backend.solve(warm_start=nominal, parameters=p_point)

The nominal is solved once (:func:`solve_nominal`, from the quasi-steady lap) and its NLP
vectors ``w, lam_x, lam_g`` travel to the other workers as plain arrays (:class:`NominalData`).

With ``sweep.warm_start: nearest`` (the default) a point starts instead from a solved neighbour, its
parent in the sweep's start tree (:func:`racesim.sweep.runner.start_tree`): the parent's task returns
its NLP vectors with its row (:class:`PointStart`, under ``ROW_START``), which Dask hands to the child.
A parent that did not converge hands on nothing and the child starts from the nominal.

Symbols: ``p`` car parameter vector (SI), ``w`` scaled NLP primal, ``lam_x``/``lam_g`` bound and
constraint multipliers, ``t_lap`` lap time (s).
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
import threading
import time
import traceback
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from racesim.io.atomic import atomic_write
from racesim.sweep import spec as _spec

#: model key -> _Entry, per worker process (a sweep uses one key; keep a couple for reuse)
CACHE: dict[str, Any] = {}
CACHE_SIZE = 2
_LOCK = threading.Lock()


@attrs.frozen
class ModelSpec:
    """Everything a worker needs to build the sweep's NLP (picklable; paths on a shared file system)."""

    scenario: str
    surface: str
    solver: dict[str, Any]
    key: str


def model_key(scenario: Any, surface: str, solver: dict[str, Any]) -> str:
    """Content hash of what fixes the built NLP and the nominal solution."""
    car = scenario.car()
    classes = {
        "tyres": {c: type(t).__module__ + "." + type(t).__qualname__ for c, t in car.tyres.items()},
        "aero": type(car.aero).__module__ + "." + type(car.aero).__qualname__,
        "suspension": type(car.suspension).__module__ + "." + type(car.suspension).__qualname__,
        "powertrain": type(car.powertrain).__module__ + "." + type(car.powertrain).__qualname__,
    }
    content = {
        "car": car.to_mapping(),
        "track": hashlib.sha256(Path(scenario.track_path).read_bytes()).hexdigest(),
        "direction": scenario.direction,
        "surface": surface,
        "solver": solver,
        "classes": classes,
    }
    text = json.dumps(content, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


#: the key of a point's row under which its task returns its :class:`PointStart` (taken off before the row is stored)
ROW_START = "_start"


@attrs.frozen
class PointStart:
    """A converged solve's NLP vectors as a warm start: a point's, for its children in the start tree, or
    the nominal's (:meth:`NominalData.start`)."""

    point: str
    w: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    parameters: np.ndarray
    J: float
    status: str


@attrs.frozen
class NominalData:
    """The nominal solve as plain data: NLP vectors for warm starts plus its summary."""

    key: str
    w: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    parameters: np.ndarray
    summary: dict[str, Any]

    def save(self, path: Path) -> None:
        meta = np.array(json.dumps({"key": self.key, "summary": self.summary}))
        arrays = {"w": self.w, "lam_x": self.lam_x, "lam_g": self.lam_g, "parameters": self.parameters, "meta": meta}
        atomic_write(path, lambda tmp: np.savez(tmp, **arrays), suffix=".npz")

    def start(self) -> PointStart:
        """The nominal as a warm start (point ``nominal``)."""
        return PointStart("nominal", self.w, self.lam_x, self.lam_g, self.parameters, float(self.summary["J"]),
                          self.summary["status"])  # fmt: skip

    @classmethod
    def load(cls, path: Path) -> NominalData | None:
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                return cls(meta["key"], data["w"], data["lam_x"], data["lam_g"], data["parameters"], meta["summary"])
        except (OSError, KeyError, ValueError):
            return None


class _Entry:
    """A worker's built model: scenario, nominal car, backend, and the nominal warm start once known."""

    def __init__(self, spec: ModelSpec) -> None:
        from racesim.lap.options import SolverOptions
        from racesim.lap.solve import make_backend
        from racesim.scenario import load_scenario

        t0 = time.perf_counter()
        self.scenario = load_scenario(spec.scenario)
        self.car = self.scenario.car()
        self.model = self.scenario.model(spec.surface, car=self.car)
        self.surface = self.model.surface
        self.opts = SolverOptions(**spec.solver)
        self.backend = make_backend(self.model, self.opts, None)
        self.backend.build()
        self.build_s = time.perf_counter() - t0
        self.warm: Any = None
        self.base_max_iter = self.backend.options.get("ipopt.max_iter")

    def warm_from(self, data: NominalData) -> Any:
        if self.warm is None:
            self.warm = self.solution(data.start())
        return self.warm

    def solution(self, start: PointStart) -> Any:
        """An :class:`~racesim.ocp.solution.OCPSolution` on the built mesh from ``start``'s NLP vectors."""
        from racesim.ocp.solution import OCPSolution

        nlp = self.backend.transcribe(self.backend.mesh)
        X, U, Z = nlp.unpack(start.w)
        return OCPSolution(
            problem=self.backend.problem,
            mesh=self.backend.mesh,
            x=X,
            u=U,
            z=Z,
            J=start.J,
            status=start.status,
            converged=True,
            iterations=0,
            build_time=0.0,
            solve_time=0.0,
            max_violation=0.0,
            parameters=start.parameters,
            w=start.w,
            lam_x=start.lam_x,
            lam_g=start.lam_g,
            backend=self.backend.key,
        )


def _entry(spec: ModelSpec) -> tuple[_Entry, bool]:
    with _LOCK:
        entry = CACHE.get(spec.key)
        if entry is not None:
            return entry, False
        entry = _Entry(spec)
        while len(CACHE) >= CACHE_SIZE:
            CACHE.pop(next(iter(CACHE)))
        CACHE[spec.key] = entry
        return entry, True


def worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().name)
    except (ImportError, ValueError):
        return f"{socket.gethostname()}:{os.getpid()}"


def solve_nominal(spec: ModelSpec) -> NominalData:
    """Build the model and solve the nominal car from the quasi-steady lap (once per sweep)."""
    from racesim.lap.guess import guess_from_qss

    t0 = time.perf_counter()
    entry, _ = _entry(spec)
    guess, qss = guess_from_qss(entry.model, entry.opts.qss_step, entry.opts.guess_line)
    qss_lap = qss.lap_time_s
    sol = entry.backend.solve(guess)
    entry.warm = sol
    summary = {
        "lap_time_s": float(sol.final("t")),
        "J": float(sol.J),
        "status": sol.status,
        "converged": bool(sol.converged),
        "iterations": int(sol.iterations),
        "max_violation": float(sol.max_violation),
        "qss_lap_time_s": float(qss_lap),
        "build_s": entry.build_s,
        "wall_s": time.perf_counter() - t0,
        "worker": worker_name(),
        "intervals": entry.opts.intervals,
        "degree": entry.opts.degree,
    }
    lam_x = sol.lam_x if sol.lam_x is not None else np.zeros(0)
    lam_g = sol.lam_g if sol.lam_g is not None else np.zeros(0)
    return NominalData(
        spec.key, np.asarray(sol.w), np.asarray(lam_x), np.asarray(lam_g), np.asarray(entry.model.parameters), summary
    )


def solve_point(
    spec: ModelSpec,
    nominal: NominalData,
    values: dict[str, float],
    point: str,
    max_iter: int | None = None,
    parent: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """One sweep point: its car parameters into the built NLP, warm start from its ``parent``'s row (its
    :class:`PointStart` under :data:`ROW_START`) or, without one, from the nominal. The row names the start
    (``warm_start``: ``nominal`` or the parent's point id) and, when the point converged, carries its own
    :class:`PointStart` for its children.

    Never raises for a bad point: the row carries ``error`` (e.g. a parameter value outside its
    bounds) and ``converged: false``.
    """
    t0 = time.perf_counter()
    c0 = time.thread_time()
    row: dict[str, Any] = {
        "point": point,
        **values,
        "lap_time_s": float("nan"),
        "delta_lap_s": float("nan"),
        "status": "error",
        "converged": False,
        "iterations": 0,
        "wall_s": 0.0,
        "solve_s": float("nan"),
        "max_violation": float("nan"),
        "worker": worker_name(),
        "error": "",
        "built_here": False,
        "warm_start": "nominal",
        ROW_START: None,
    }
    try:
        entry, built = _entry(spec)
        row["built_here"] = built
        layout = _spec.apply(entry.car, values).parameters()
        if layout.names != entry.model.parameter_layout.names:
            raise ValueError(f"the point's parameters ({layout.size}) are not laid out as the built model's "
                             f"({entry.model.parameter_layout.size})")  # fmt: skip
        p = layout.values
        start = parent.get(ROW_START) if parent is not None else None
        if start is not None:
            warm = entry.solution(start)
            row["warm_start"] = start.point
        else:
            warm = entry.warm_from(nominal)
        limit = entry.base_max_iter if max_iter is None else int(max_iter)
        entry.backend.options["ipopt.max_iter"] = limit
        sol = entry.backend.solve(warm_start=warm, parameters=p)
        row.update(
            lap_time_s=float(sol.final("t")),
            status=sol.status,
            converged=bool(sol.converged),
            iterations=int(sol.iterations),
            max_violation=float(sol.max_violation),
            solve_s=float(sol.solve_time),
        )
        row["delta_lap_s"] = row["lap_time_s"] - float(nominal.summary["lap_time_s"])
        if sol.converged and sol.w is not None and sol.lam_x is not None and sol.lam_g is not None:
            row[ROW_START] = PointStart(point, np.asarray(sol.w), np.asarray(sol.lam_x), np.asarray(sol.lam_g),
                                        np.asarray(p), float(sol.J), sol.status)  # fmt: skip
    except Exception as exc:  # a bad point is a result, not a crash of the sweep
        row["error"] = f"{type(exc).__name__}: {exc}"
        row["traceback"] = traceback.format_exc(limit=4)
    row["wall_s"] = time.perf_counter() - t0
    row["cpu_s"] = time.thread_time() - c0  # this thread's CPU time: the figure that does not depend on the load
    return row
