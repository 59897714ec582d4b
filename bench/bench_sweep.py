"""Set-up sweep throughput: point solves per minute with 1 and 2 Dask workers.

Run: ``.venv/bin/python bench/bench_sweep.py [--points 6] [--intervals 40] [--qss-step 50]``.

Coarse mesh by default (Darlington, curved surface, 40 LGR intervals of degree 3). The nominal
is solved once first (one worker); each configuration then starts a fresh LocalCluster, re-uses
that nominal (``nominal.npz``) and solves ``--points`` rear-spring points
(``car.suspension.k_rl`` evenly from 42 to 78 kN/m, the same points in both configurations, each
in a fresh folder), each warm-started from the nominal on the already-built NLP. Printed per
configuration: solves per minute (points over the wall time from submission to the last result,
worker start-up and model build included), mean wall time, CPU time (of the solving thread: the
load-independent figure; first point per worker includes its model build) and IPOPT iterations
per point, and the
1-minute load average before and after (the machine is shared).
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=6, help="points per configuration (default 6)")
    ap.add_argument("--intervals", type=int, default=40)
    ap.add_argument("--qss-step", type=float, default=50.0)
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
            "solver": {"intervals": args.intervals, "qss_step": args.qss_step},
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
    for workers in (1, 2):
        out = tmp / f"w{workers}"
        out.mkdir()
        for name in ("sweep.json", "nominal.npz", ".racesim-output"):
            shutil.copy(tmp / "nominal" / name, out / name)
        (out / "parts").mkdir()
        cfg = attrs.evolve(base, dims=(parse_values(K, values),), workers=workers)
        before = _load()
        res = run_sweep(cfg, out, **quiet)
        rate = res.solved_now / res.points_wall_s * 60.0
        walls = [r["wall_s"] for r in res.rows]
        iters = [r["iterations"] for r in res.rows]
        cpu = [r["cpu_s"] for r in res.rows]
        results[workers] = rate
        cpu_rate = 60.0 / np.mean(cpu)
        print(
            f"{workers} worker(s): {res.solved_now} points in {res.points_wall_s:.1f} s = {rate:.2f} solves/min; "
            f"per point {np.mean(walls):.1f} s wall, {np.mean(cpu):.1f} s CPU, {np.mean(iters):.0f} iterations; "
            f"{res.failed} failed; {cpu_rate:.1f} solves per CPU-minute; "
            f"load {before} -> {_load()}"
        )
    print(f"speed-up 2 vs 1 worker: {results[2] / results[1]:.2f}x (os.cpu_count() = {os.cpu_count()})")
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
