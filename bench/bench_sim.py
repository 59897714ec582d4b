"""Real-time factor of one Darlington lap of the paper model, per driver and integrator.

Run: ``.venv/bin/python bench/bench_sim.py [--steps 2 5 10 20] [--idas] [--no-jit] [--newton 1] [--repeat 7]``.

Drivers: ``path_following`` at a constant 45 m/s on the centre line, and ``replay`` of the refined
optimal curved lap (``tests/sim/data/darlington_curved_refined.csv``, LQR feedback on the same model).
Integrators: fixed-step RK4 at each ``--steps`` (ms; the default step is 5 ms), the step compiled
and advanced ``chunk_time`` (0.5 s) per call; with ``--idas``, CasADi's IDAS with the driver sampled
every 5 ms. Printed per run: the lap time, its difference from the 5 ms RK4 lap of the same driver (the
integration error a larger step costs), the wall time and the real-time factor. The first run compiles
the step (cached afterwards); the build is reported apart and not counted. A lap takes 0.05-0.2 s of wall
time at 5 ms, at the mercy of the machine's speed from one second to the next (the same lap ran at 300x and
470x a minute apart on 2026-12-25), so each lap is run ``--repeat`` times (default 7) and the median
real-time factor is printed with the slowest and fastest run.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from racesim.drivers.path_following import PathFollowing, PathFollowingParams
from racesim.scenario import load_scenario
from racesim.sim.options import SimulationOptions
from racesim.sim.simulator import Simulator

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "sim" / "data" / "darlington_curved_refined.csv"
#: the step (s) the other steps' laps are compared with: the default
BASE_STEP = 0.005


def _driver(scenario, name: str, speed: float):
    if name == "path_following":
        return PathFollowing(PathFollowingParams(speed=speed))
    return scenario.driver("replay", reference=REFERENCE)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, default=45.0, help="path-following reference speed, m/s")
    ap.add_argument("--steps", type=float, nargs="+", default=[5.0, 10.0, 20.0], help="RK4 steps, ms")
    ap.add_argument("--idas", action="store_true", help="also CasADi's IDAS (slow)")
    ap.add_argument("--no-jit", action="store_true")
    ap.add_argument("--newton", type=int, default=1, help="Newton iterations on the loads per RK4 stage (default 1)")
    ap.add_argument("--repeat", type=int, default=7, help="runs of each lap; the median real-time factor is printed")
    args = ap.parse_args()
    sc = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    model = sc.model()
    runs = [("rk4", BASE_STEP)] + [("rk4", s / 1e3) for s in sorted(set(args.steps) - {BASE_STEP * 1e3})]
    if args.idas:
        runs.append(("idas", BASE_STEP))
    for name in ("path_following", "replay"):
        base = None
        for method, step in runs:
            opts = SimulationOptions(start_speed=args.speed, jit=not args.no_jit, laps=1, max_time=200.0,
                                     newton_iterations=args.newton, step=step, method=method)  # fmt: skip
            t0 = time.perf_counter()
            sim = Simulator(model, _driver(sc, name, args.speed), opts)
            build = time.perf_counter() - t0
            repeats = [sim.run() for _ in range(max(1, args.repeat))]
            res = repeats[-1]
            factors = sorted(r.real_time_factor for r in repeats)
            median = float(np.median(factors))
            lap = res.lap_times[0] if res.lap_times else None
            if method == "rk4" and step == BASE_STEP:
                base = lap
            diff = f"{(lap - base) * 1e3:+.3f} ms against 5 ms" if lap is not None and base is not None else "-"
            shown = f"{lap:.6f} s" if lap is not None else f"none ({res.stop_reason})"
            print(f"{name:15s} {method} {step * 1e3:4.0f} ms: lap {shown} ({diff}); {res.sim_time:.2f} s simulated "
                  f"in {res.sim_time / median:.3f} s wall = {median:.0f}x real time (median of {len(repeats)}, "
                  f"{factors[0]:.0f}-{factors[-1]:.0f}x); build {build:.1f} s", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
