"""Set-up sweep throughput: point solves per minute on the embedded Dask cluster and on an outside scheduler.

Run: ``.venv/bin/python bench/bench_sweep.py [--points 20] [--intervals 150] [--cold 2] [--no-outside]``.

Darlington, curved surface, ``--intervals`` LGR intervals of degree 3 (default 150, ``make demo``'s mesh).
The nominal is solved once first (one worker); each configuration then re-uses that nominal
(``nominal.npz``) and solves ``--points`` rear-spring points (``car.suspension.k_rl`` evenly from 42 to
78 kN/m, the same points in every configuration, each in a fresh folder), warm-started on the
already-built NLP. Configurations: the embedded LocalCluster with 1 and with 2 workers, every
point from the nominal (``sweep.warm_start: nominal``); with 2 workers, each point from its nearest solved
neighbour (``nearest``, the default: two chains outward from the nominal); and (unless ``--no-outside``),
with ``nearest``, an outside cluster, ``dask scheduler`` and ``dask worker --nworkers 2``
started here as separate processes, reached by its address (``sweep.scheduler``). Printed per
configuration: solves per minute (points over the wall time from submission to the last result, worker
start-up and model build included), mean wall time, CPU time (of the solving thread: the
load-independent figure; first point per worker includes its model build) and IPOPT iterations per
point, and the 1-minute load average before and after. Then ``--cold`` of the points solved cold (the
quasi-steady guess and the scenario's continuation, as ``racesim solve`` with the spring changed), one
after the other in this process: the warm start's speed-up is their mean wall time over the warm
points' mean wall time (1 worker).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import attrs
import numpy as np

from racesim.io import yamlio
from racesim.sweep import parse_values
from racesim.sweep.config import SweepConfig
from racesim.sweep.runner import run_sweep

ROOT = Path(__file__).resolve().parents[1]
K = "car.suspension.k_rl"


def _load() -> str:
    return f"{os.getloadavg()[0]:.2f}"


def _outside_cluster(folder: Path, workers: int) -> tuple[str, list[subprocess.Popen]]:
    """``dask scheduler`` and ``dask worker --nworkers N`` as processes of their own; returns the address."""
    dask = str(Path(sys.executable).with_name("dask"))
    info = folder / "scheduler.json"
    log = (folder / "dask.log").open("w")
    procs = [subprocess.Popen([dask, "scheduler", "--scheduler-file", str(info), "--port", "0",
                               "--dashboard-address", ":0"], stdout=log, stderr=log)]  # fmt: skip
    for _ in range(600):
        if info.exists() and info.stat().st_size > 0:
            break
        time.sleep(0.1)
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    procs.append(subprocess.Popen([dask, "worker", "--scheduler-file", str(info), "--nworkers", str(workers),
                                   "--nthreads", "1", "--no-nanny" if workers == 1 else "--nanny"],
                                  stdout=log, stderr=log, env=env))  # fmt: skip
    import json

    from distributed import Client

    address = json.loads(info.read_text())["address"]
    with Client(address, timeout="30s") as client:
        client.wait_for_workers(workers, timeout=120)
    return address, procs


def _cold_points(scenario: Path, values: list[float], folder: Path) -> list[tuple[float, int]]:
    """Wall time (s) and iterations of cold solves of ``values`` of the rear spring rate."""
    from racesim.lap.options import SolverOptions
    from racesim.lap.solve import solve_scenario
    from racesim.scenario import load_scenario

    sc = load_scenario(scenario)
    opts = sc.section("solver") or SolverOptions()
    out = []
    for k, value in enumerate(values):
        car = sc.car().replace(K.removeprefix("car."), value)
        t0 = time.perf_counter()
        res = solve_scenario(sc, "curved", folder / f"cold{k}", opts=opts, car=car, progress=lambda line: None)
        out.append((time.perf_counter() - t0, int(res.summary["iterations"])))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=20, help="points per configuration (default 20)")
    ap.add_argument("--intervals", type=int, default=150)
    ap.add_argument("--qss-step", type=float, default=40.0)
    ap.add_argument("--cold", type=int, default=2, help="points solved cold for the warm start's speed-up")
    ap.add_argument("--no-outside", action="store_true", help="skip the outside dask scheduler + worker")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
    sc = tmp / "scenario.yaml"
    yamlio.dump(
        sc,
        {
            "schema_version": 1,
            "name": "bench sweep",
            "car": str(ROOT / "cars" / "nascar_cup.yaml"),
            "track": str(ROOT / "tracks" / "darlington.yaml"),
            "surface": "curved",
            "solver": {"intervals": args.intervals, "qss_step": args.qss_step, "coarse_intervals": [60, 120]},
        },
    )
    quiet = {"log": lambda s: None, "stream": open(os.devnull, "w")}
    base = SweepConfig(scenario=sc, dims=(parse_values(K, [50750.0]),), workers=1, name="bench")
    nominal = run_sweep(base, tmp / "nominal", **quiet)
    print(
        f"nominal ({args.intervals} intervals, degree 3): lap {nominal.nominal['lap_time_s']:.4f} s, "
        f"{nominal.nominal['iterations']} iterations, {nominal.nominal['wall_s']:.1f} s wall"
    )
    values = [float(v) for v in np.linspace(42e3, 78e3, args.points)]
    results = {}
    configs: list[tuple[str, int, str | None, str]] = [("local", 1, None, "nominal"), ("local", 2, None, "nominal"),
                                                        ("local", 2, None, "nearest")]  # fmt: skip
    procs: list[subprocess.Popen] = []
    if not args.no_outside:
        address, procs = _outside_cluster(tmp, 2)
        configs.append(("outside", 2, address, "nearest"))
    laps: dict[str, dict[float, float]] = {}
    try:
        for kind, workers, address, start in configs:
            out = tmp / f"{kind}{workers}{start}"
            out.mkdir()
            for name in ("sweep.json", "nominal.npz", ".racesim-output"):
                shutil.copy(tmp / "nominal" / name, out / name)
            (out / "parts").mkdir()
            cfg = attrs.evolve(base, dims=(parse_values(K, values),), workers=workers, scheduler=address,
                               warm_start=start)  # fmt: skip
            before = _load()
            res = run_sweep(cfg, out, **quiet)
            rate = res.solved_now / res.points_wall_s * 60.0
            walls = [r["wall_s"] for r in res.rows]
            iters = [r["iterations"] for r in res.rows]
            cpu = [r["cpu_s"] for r in res.rows]
            results[(kind, workers, start)] = (rate, float(np.mean(walls)))
            for r in res.rows:
                laps.setdefault(start, {})[r[K]] = r["lap_time_s"]
            where = f"outside scheduler {address}" if address else "embedded LocalCluster"
            print(
                f"{where}, {workers} worker(s), warm start from the {start}: {res.solved_now} points in "
                f"{res.points_wall_s:.1f} s = "
                f"{rate:.2f} solves/min; per point {np.mean(walls):.1f} s wall, {np.mean(cpu):.1f} s CPU, "
                f"{np.mean(iters):.0f} iterations; {res.failed} failed; load {before} -> {_load()}",
                flush=True,
            )
    finally:
        for proc in reversed(procs):
            proc.terminate()
            proc.wait(timeout=30)
    print(f"speed-up 2 vs 1 worker: {results[('local', 2, 'nominal')][0] / results[('local', 1, 'nominal')][0]:.2f}x "
          f"(os.cpu_count() = {os.cpu_count()}); from the nearest neighbour against the nominal (2 workers): "
          f"{results[('local', 2, 'nearest')][0] / results[('local', 2, 'nominal')][0]:.2f}x")  # fmt: skip
    both = [k for k in laps.get("nominal", {}) if k in laps.get("nearest", {})]
    if both:
        gaps = np.array([laps["nearest"][k] - laps["nominal"][k] for k in both])
        print(
            f"laps from the nearest neighbour minus from the nominal: {1e3 * gaps.min():+.3f} to "
            f"{1e3 * gaps.max():+.3f} ms over {len(both)} points ({int((gaps < -1e-6).sum())} faster, "
            f"{int((gaps > 1e-6).sum())} slower by more than 1 us)"
        )
    if args.cold:
        cold = _cold_points(sc, values[: args.cold], tmp)
        wall = float(np.mean([w for w, _ in cold]))
        warm = results[("local", 1, "nominal")][1]
        print(f"cold points: {', '.join(f'{w:.1f} s ({i} iterations)' for w, i in cold)}; mean {wall:.1f} s "
              f"against {warm:.1f} s warm (1 worker): the warm start is {wall / warm:.1f}x faster")  # fmt: skip
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
