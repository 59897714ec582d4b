"""Real-time factor of a Darlington lap at the default step (path-following driver, compiled step).

Run: ``.venv/bin/python bench/bench_sim.py [--speed 45] [--no-jit]``; prints the lap time, wall time
and real-time factor (target >= 100x). The first run compiles the step (cached afterwards).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from racesim.drivers.path_following import PathFollowing, PathFollowingParams
from racesim.scenario import load_scenario
from racesim.sim.options import SimulationOptions
from racesim.sim.simulator import Simulator

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--speed", type=float, default=45.0, help="reference speed, m/s")
    ap.add_argument("--no-jit", action="store_true")
    ap.add_argument("--newton", type=int, default=2, help="Newton iterations per stage (default 2)")
    args = ap.parse_args()
    sc = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    model = sc.model()
    opts = SimulationOptions(
        start_speed=args.speed, jit=not args.no_jit, laps=1, max_time=200.0, newton_iterations=args.newton
    )
    t0 = time.perf_counter()
    sim = Simulator(model, PathFollowing(PathFollowingParams(speed=args.speed)), opts)
    build = time.perf_counter() - t0
    res = sim.run()
    print(f"build+compile {build:.1f} s; step {opts.step * 1e3:.1f} ms; stop: {res.stop_reason}")
    print(f"lap {res.lap_times}, simulated {res.sim_time:.2f} s in {res.wall_s:.3f} s wall")
    print(f"real-time factor {res.real_time_factor:.0f}x (target >= 100x)")
    for e in res.events:
        print(f"  event {e.kind} {e.detail} at t={e.t:.2f} s, s={e.s:.1f} m")


if __name__ == "__main__":
    main()
