"""Run a sweep on Dask distributed: nominal once, then every point warm-started from the nominal or from
a solved neighbour.

Client side: validate the parameter paths, make the points, open (or resume) the output folder,
start an embedded :class:`distributed.LocalCluster` (processes, ``workers`` x
``threads_per_worker``) or connect to ``scheduler``, solve the nominal on a worker (or reuse
``nominal.npz`` from an earlier run of the same model key), broadcast its NLP vectors, submit one
task per missing point and write each row the moment it arrives. With ``warm_start: nearest`` the
points form a start tree rooted at the nominal (:func:`start_tree`): a point's task depends on its
parent's and starts from the parent's solution, so a one-parameter sweep runs as two chains outward
from the nominal, one per worker. Darlington curved, 150 intervals, 20 rear-spring points from 42 to
78 kN/m: 22 IPOPT iterations a point on average from the neighbour against 48 from the nominal, the
same optima (J within 2e-6 relative, either way round). Ctrl-C cancels the tasks, kills
the embedded workers (a point in the middle of an IPOPT solve would otherwise finish first) and
keeps the finished points; the folder is marked ``interrupted``. ``state.json`` says ``running``
from the moment the folder is opened and gets its final state (complete | interrupted) last, so
a run stopped anywhere never looks complete.
"""

from __future__ import annotations

import json
import logging
import math
import os
import signal
import sys
import time
from pathlib import Path
from typing import Any, TextIO

import attrs
import numpy as np

from racesim.core.errors import ConfigError, SolveError
from racesim.io.atomic import atomic_write_text
from racesim.io.yamlio import plain
from racesim.sweep import report
from racesim.sweep import spec as _spec
from racesim.sweep.config import SweepConfig, checked_points
from racesim.sweep.store import Store
from racesim.sweep.worker import ROW_START, ModelSpec, NominalData, model_key, solve_nominal, solve_point

#: candidate parents a point looks at in :func:`start_tree` (its nearest neighbours)
TREE_NEIGHBOURS = 16


@attrs.define
class SweepOutcome:
    state: str  # complete | interrupted
    total: int
    done: int
    failed: int
    solved_now: int
    rows: list[dict[str, Any]]
    nominal: dict[str, Any]
    out: Path
    best: str = ""
    #: wall time from submitting the points to the last result (s), worker start-up and model build included
    points_wall_s: float = 0.0


class Progress:
    """``sweep 12/40 done, 1 failed, 3.2 solves/min, ETA 2m05s`` on stderr (one line, rewritten on a tty)."""

    def __init__(self, total: int, done: int, failed: int, stream: TextIO = sys.stderr) -> None:
        self.total, self.done, self.failed = total, done, failed
        self.start_done = done
        self.t0 = time.perf_counter()
        self.stream = stream
        self.tty = hasattr(stream, "isatty") and stream.isatty()

    def line(self) -> str:
        elapsed = time.perf_counter() - self.t0
        solved = self.done - self.start_done
        text = f"sweep {self.done}/{self.total} done, {self.failed} failed"
        if solved:
            rate = solved / elapsed * 60.0
            eta = (self.total - self.done) * elapsed / solved
            text += f", {rate:.1f} solves/min, ETA {int(eta // 60)}m{int(eta % 60):02d}s"
        return text

    def update(self, failed: bool) -> None:
        self.done += 1
        self.failed += int(failed)
        self.show()

    def show(self) -> None:
        if self.tty:
            self.stream.write("\r" + self.line().ljust(70))
        else:
            self.stream.write(self.line() + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def solver_settings(cfg: SweepConfig, scenario: Any, overrides: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """Solver options of the sweep as a plain dict (scenario section < sweep ``solver`` < CLI)."""
    from racesim.lap.options import SolverOptions, solver_options

    base = scenario.section("solver") or SolverOptions()
    merged = {**plain(attrs.asdict(base)), **cfg.solver, **{k: v for k, v in overrides.items() if v is not None}}
    opts = solver_options(merged, cfg.file, "solver")
    notes = []
    if opts.refine:
        notes.append("mesh refinement is off in sweeps (every point re-uses the nominal's NLP)")
        opts = attrs.evolve(opts, refine=False)
    return plain(attrs.asdict(opts)), notes  # lists, not tuples: the spec goes to JSON and YAML


def start_tree(points: list[dict[str, float]], nominal: dict[str, float]) -> tuple[list[int], list[int | None]]:
    """The start tree of a sweep: the order to submit ``points`` in (nearest the nominal first) and each
    point's parent, the index of the nearest point submitted before it, or None (the nominal) where the
    nominal is at least as near. Distances are relative to the nominal's values (to the parameter's
    span where the nominal value is zero), over :data:`TREE_NEIGHBOURS` nearest neighbours (a k-d tree)."""
    if not points:
        return [], []
    from scipy.spatial import cKDTree

    paths = list(nominal)
    values = np.array([[p[k] for k in paths] for p in points], dtype=float)
    centre = np.array([nominal[k] for k in paths], dtype=float)
    span = np.ptp(values, axis=0)
    scale = np.where(centre != 0.0, np.abs(centre), np.where(span > 0.0, span, 1.0))
    x = (values - centre) / scale
    radius = np.linalg.norm(x, axis=1)
    order = [int(i) for i in np.argsort(radius, kind="stable")]
    rank = np.empty(len(points), dtype=int)
    rank[order] = np.arange(len(points))
    k = min(TREE_NEIGHBOURS + 1, len(points))
    distances, neighbours = cKDTree(x).query(x, k=k)
    distances, neighbours = distances.reshape(len(points), k), neighbours.reshape(len(points), k)
    parents: list[int | None] = []
    for i in range(len(points)):
        parent = None
        for d, j in zip(distances[i], neighbours[i]):
            if j != i and rank[j] < rank[i] and d < radius[i]:
                parent = int(j)
                break
        parents.append(parent)
    return order, parents


def _is_failed(row: dict[str, Any]) -> bool:
    return bool(row.get("error")) or not row.get("converged")


def _quiet_dask() -> None:
    for name in (
        "distributed",
        "distributed.nanny",
        "distributed.worker",
        "distributed.scheduler",
        "distributed.core",
        "distributed.comm",
        "tornado",
        "asyncio",
    ):
        logging.getLogger(name).setLevel(logging.CRITICAL)


def start_client(cfg: SweepConfig) -> tuple[Any, Any]:
    """A Dask client on ``cfg.scheduler`` or on a new embedded LocalCluster (returned second, else None)."""
    from distributed import Client, LocalCluster

    if cfg.scheduler:
        try:
            return Client(cfg.scheduler, timeout="10s"), None
        except (OSError, TimeoutError) as exc:
            raise ConfigError(
                f"cannot reach the Dask scheduler ({exc})", key="--scheduler", found=cfg.scheduler
            ) from None
    cluster = LocalCluster(
        n_workers=cfg.workers,
        threads_per_worker=cfg.threads_per_worker,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )
    return Client(cluster), cluster


def _kill_workers(pids: list[int]) -> None:
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass


def run_sweep(
    cfg: SweepConfig,
    out: Path,
    *,
    force: bool = False,
    solver_overrides: dict[str, Any] | None = None,
    log: Any = print,
    stream: TextIO = sys.stderr,
) -> SweepOutcome:
    """Run (or resume) ``cfg`` into ``out``; returns the outcome (also on Ctrl-C: state 'interrupted').

    ``out`` is locked while the sweep runs and released, its files listed (:mod:`racesim.io.outdir`), when
    this returns or raises."""
    from racesim.io.outdir import finish_outputs

    try:
        return _run_sweep(cfg, out, force=force, solver_overrides=solver_overrides, log=log, stream=stream)
    finally:
        finish_outputs(out)


def _run_sweep(
    cfg: SweepConfig,
    out: Path,
    *,
    force: bool,
    solver_overrides: dict[str, Any] | None,
    log: Any,
    stream: TextIO,
) -> SweepOutcome:
    from racesim.scenario import load_scenario

    scenario = load_scenario(cfg.scenario)
    car = scenario.car()
    paths, points = checked_points(cfg, car)
    surface = cfg.surface or scenario.surface
    solver, notes = solver_settings(cfg, scenario, solver_overrides or {})
    for note in notes:
        log(f"note: {note}")
    key = model_key(scenario, surface, solver)
    run_key = key if cfg.point_max_iter is None else f"{key}-it{cfg.point_max_iter}"
    leaves = _spec.leaf_paths(car)
    nominal_values = {p: float(leaves[p]) for p in paths}
    ids = [_spec.point_id(p) for p in points]
    plan = {
        "name": cfg.name,
        "key": run_key,
        "model_key": key,
        "scenario": str(Path(cfg.scenario).resolve()),
        "surface": surface,
        "solver": solver,
        "method": cfg.method,
        "count": cfg.count,
        "seed": cfg.seed,
        "point_max_iter": cfg.point_max_iter,
        "parameters": paths,
        "nominal_values": nominal_values,
        "points": [{"point": i, "values": p} for i, p in zip(ids, points)],
    }
    store = Store(out)
    have = store.open(plan, force=force)
    done = {i: have[i] for i in ids if i in have}
    # until the last line of this function the folder says 'running': whatever stops the run part-way
    # (Ctrl-C, SIGTERM, a crash) leaves it marked incomplete, with the finished points in parts/
    store.write_state("running", total=len(points), done=len(done), missing=len(points) - len(done))
    todo = [(i, p) for i, p in zip(ids, points) if i not in done]
    log(
        f"{cfg.name}: {len(points)} points over {', '.join(paths)} ({cfg.method}); "
        f"{len(done)} already done, {len(todo)} to solve; {solver['intervals']} intervals, degree {solver['degree']}"
    )
    nominal_path = Path(out) / "nominal.npz"
    nominal = NominalData.load(nominal_path)
    if nominal is not None and nominal.key != key:
        nominal = None
    state = "complete"
    solved_now = 0
    points_wall = 0.0
    if todo:
        mspec = ModelSpec(scenario=str(Path(cfg.scenario).resolve()), surface=surface, solver=solver, key=key)
        progress = Progress(len(points), len(done), sum(_is_failed(r) for r in done.values()), stream)
        client = cluster = None
        pids: list[int] = []
        futures: list[Any] = []
        try:
            _quiet_dask()
            client, cluster = start_client(cfg)
            if cluster is not None:
                pids = list(client.run(os.getpid).values())
            n_workers = len(client.scheduler_info().get("workers", {}))
            log(f"dask: {n_workers} workers" + (f" at {cfg.scheduler}" if cfg.scheduler else " (local cluster)"))
            if nominal is None:
                log("nominal: quasi-steady guess, then the optimal-control solve ...")
                nominal = client.submit(solve_nominal, mspec, pure=False, key=f"nominal-{key}").result()
                nominal.save(nominal_path)
                atomic_write_text(Path(out) / "nominal.json", json.dumps(nominal.summary, indent=2) + "\n")
            s = nominal.summary
            log(f"nominal: lap {s['lap_time_s']:.4f} s, {s['iterations']} iterations, {s['status']}")
            if not s["converged"]:
                raise SolveError(
                    f"the nominal solve did not converge ({s['status']}): points cannot warm-start "
                    "from it (raise solver.max_iter or refine the set-up)"
                )
            nominal_future = client.scatter(nominal, broadcast=True)
            order, parents = start_tree([values for _, values in todo], nominal_values)
            if cfg.warm_start == "nominal":
                parents = [None] * len(todo)
            chained = sum(parent is not None for parent in parents)
            log(f"warm starts (sweep.warm_start: {cfg.warm_start}): {chained} points from a solved neighbour, "
                f"{len(todo) - chained} from the nominal")  # fmt: skip
            by_index: dict[int, Any] = {}
            children = [0] * len(todo)
            for i in order:  # parents first: a point is submitted after the point it starts from
                pid, values = todo[i]
                parent = parents[i]
                if parent is not None:
                    children[parent] += 1
                by_index[i] = client.submit(
                    solve_point,
                    mspec,
                    nominal_future,
                    values,
                    pid,
                    cfg.point_max_iter,
                    by_index[parent] if parent is not None else None,
                    key=f"point-{key}-{pid}",
                    pure=False,
                    retries=0,
                )
            futures = [by_index[i] for i in order]
            index_of = {todo[i][0]: i for i in range(len(todo))}
            progress.t0 = time.perf_counter()
            progress.show()
            from distributed import as_completed

            values_of = dict(todo)
            for fut in as_completed(futures):
                pid = fut.key.rsplit("-", 1)[-1]
                try:
                    row = fut.result()
                except Exception as exc:  # the worker died (e.g. a crash in native code)
                    row = {
                        "point": pid,
                        **values_of[pid],
                        "status": "error",
                        "converged": False,
                        "iterations": 0,
                        "error": f"{type(exc).__name__}: {exc}",
                        "worker": "",
                    }
                row.pop(ROW_START, None)
                row["built_here"] = bool(row.get("built_here"))
                store.write_part(run_key, row)
                _release(by_index, children, parents, index_of[pid])
                done[pid] = row
                solved_now += 1
                progress.update(_is_failed(row))
        except KeyboardInterrupt:
            state = "interrupted"
            _kill_workers(pids)
        finally:
            points_wall = time.perf_counter() - progress.t0
            progress.close()
            if futures and state == "interrupted" and client is not None:
                try:
                    client.cancel(futures, force=True)
                except Exception:  # best effort on the way out: the workers are gone already
                    pass
            _close(client, cluster, fast=state == "interrupted")
    rows = [done[i] for i in ids if i in done]
    store.write_table(rows, paths)
    nominal_summary = {**(nominal.summary if nominal is not None else {}), "values": nominal_values}
    n_failed = sum(_is_failed(r) for r in rows)
    if rows:
        report.sensitivity_plot(rows, paths, nominal_summary, Path(out), title=cfg.name)
    best = report.best_table(rows, paths, cfg.best, Path(out))
    store.write_state(state, total=len(points), done=len(rows), failed=n_failed, missing=len(points) - len(rows))
    return SweepOutcome(
        state, len(points), len(rows), n_failed, solved_now, rows, nominal_summary, Path(out), best, points_wall
    )


def _release(futures: dict[int, Any], children: list[int], parents: list[int | None], i: int) -> None:
    """Drop the client's hold on finished tasks no child still needs (their NLP vectors leave the cluster)."""
    finished = [i]
    parent = parents[i]
    if parent is not None:
        children[parent] -= 1
        if futures[parent].done():
            finished.append(parent)
    for j in finished:
        if children[j] == 0 and futures[j].done():
            futures[j].release()


def _close(client: Any, cluster: Any, *, fast: bool) -> None:
    timeout = 2 if fast else 20
    for obj in (client, cluster):
        if obj is None:
            continue
        try:
            obj.close(timeout=timeout)
        except Exception:  # shutting down killed workers may time out; nothing left to save
            pass


def format_result(outcome: SweepOutcome) -> str:
    """The closing summary: counts, nominal, best points (as in best.csv)."""
    lines = []
    t = outcome.nominal.get("lap_time_s")
    if t is not None and math.isfinite(t):
        lines.append(f"nominal lap {t:.4f} s")
    lines.append(
        f"{outcome.done}/{outcome.total} points done ({outcome.failed} failed or not converged), "
        f"{outcome.solved_now} solved in this run"
    )
    lines.append(outcome.best)
    return "\n".join(lines)
