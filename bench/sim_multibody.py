"""Benchmark of the multibody layer (issue [L]): how the forward dynamics scale with the number of bodies.

For random trees of 10, 30 and 100 bodies (a free-flyer root, then revolute, prismatic and fixed
joints, a spring on every prismatic joint), prints the coordinates, the time to build and compile the
ABA as an SX Function, the time per ABA evaluation (CasADi's virtual machine), and the real-time
factor of a compiled RK4 step at 1 ms advanced 1000 steps per call (``mapaccum``), over 5 s simulated.

    .venv/bin/python bench/sim_multibody.py
    .venv/bin/python bench/sim_multibody.py --bodies 10 30 100 300
    .venv/bin/python bench/sim_multibody.py --jit      # the chunk compiled to C (cached by content hash)
    .venv/bin/python bench/sim_multibody.py --jit --lap  # and a lap of the curved Darlington (3D road)

The last row is the full multibody car (``racesim.model.multibody_car``: 11 bodies, 16 velocity and 8
transient-slip states) at full throttle on a flat straight from 85 m/s with a steering loop, over 10 s.

Run with nothing else on the machine.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from racesim.multibody.forces import JointSpring
from racesim.multibody.integrate import rk4_step
from racesim.multibody.joints import Prismatic
from tests.multibody.randomtree import random_state, random_tree


def measure(n_bodies: int, seconds: float = 5.0, h: float = 1e-3, per_call: int = 1000, jit: bool = False) -> dict:
    rng = np.random.default_rng(n_bodies)
    tree = random_tree(rng, n_bodies, gravity=(0.0, 0.0, 9.81))
    for link in tree.links:
        if isinstance(link.joint, Prismatic):
            tree.add_element(JointSpring(link.body.name, 1e3))
    t0 = time.perf_counter()
    nq, nv = tree.nq, tree.nv
    x = ca.SX.sym("x", nq + nv)
    q, v = x[:nq], x[nq:]
    f = ca.Function("f", [x], [ca.vertcat(tree.configuration_rate(q, v), tree.dynamics(q, v, ca.DM.zeros(nv)))])
    build = time.perf_counter() - t0
    q0, v0, _ = random_state(rng, tree)
    state = np.r_[q0, 0.1 * v0]
    t0 = time.perf_counter()
    calls = 200
    for _ in range(calls):
        f(state)
    per_eval = (time.perf_counter() - t0) / calls
    step = rk4_step(tree, lambda y: f(y), h)
    chunk = step.mapaccum(f"mb_chunk_{n_bodies}", per_call)
    compile_s = 0.0
    if jit:
        from racesim.sim.compile import compiled

        t0 = time.perf_counter()
        chunk = compiled(chunk)
        compile_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    simulated = 0.0
    while simulated < seconds:
        out = chunk(state)
        state = np.asarray(out[:, -1]).ravel()
        simulated += per_call * h
    wall = time.perf_counter() - t0
    return {
        "bodies": n_bodies,
        "nq": nq,
        "nv": nv,
        "build_s": build,
        "eval_us": per_eval * 1e6,
        "rtf": simulated / wall,
        "compile_s": compile_s,
        "finite": bool(np.all(np.isfinite(state))),
    }


def measure_car(seconds: float = 10.0, h: float = 1e-3, per_call: int = 1000, jit: bool = False) -> dict:
    from racesim.car import load_car
    from racesim.model.multibody_car import build
    from racesim.sim.multibody import straight_line_controls

    mb = build(load_car(Path(__file__).resolve().parents[1] / "cars" / "nascar_cup.yaml"))
    nq, nv = mb.tree.nq, mb.tree.nv

    t0 = time.perf_counter()
    step = rk4_step(mb.tree, lambda x: mb.rates(x, straight_line_controls(mb, x, 1.0, 0.0)), h, n_extra=mb.n_slips,
                    name="car_step")  # fmt: skip
    chunk = step.mapaccum("mb_car_chunk", per_call)
    build_s = time.perf_counter() - t0
    compile_s = 0.0
    if jit:
        from racesim.sim.compile import compiled

        t0 = time.perf_counter()
        chunk = compiled(chunk)
        compile_s = time.perf_counter() - t0
    state = mb.rolling_state(85.0)
    t0 = time.perf_counter()
    simulated = 0.0
    while simulated < seconds:
        state = np.asarray(chunk(state)[:, -1]).ravel()
        simulated += per_call * h
    wall = time.perf_counter() - t0
    return {"bodies": len(mb.tree.links), "nq": nq, "nv": nv, "build_s": build_s, "compile_s": compile_s,
            "eval_us": float("nan"), "rtf": simulated / wall, "finite": bool(np.all(np.isfinite(state)))}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bodies", type=int, nargs="+", default=[10, 30, 100])
    ap.add_argument("--jit", action="store_true", help="compile the RK4 chunk to C (cached; compile time apart)")
    ap.add_argument("--lap", action="store_true", help="also drive the multibody car one lap of the curved Darlington")
    args = ap.parse_args(argv)
    where = "compiled C" if args.jit else "CasADi virtual machine"
    print(f"multibody layer: random trees, ABA + force elements, RK4 at 1 ms, 1000 steps per call ({where})")
    print(f"{'bodies':>6} {'nq':>5} {'nv':>5} {'build s':>8} {'compile s':>9} {'ABA us':>8} {'real-time x':>12} finite")
    for n in args.bodies:
        r = measure(n, jit=args.jit)
        print(f"{r['bodies']:>6} {r['nq']:>5} {r['nv']:>5} {r['build_s']:>8.2f} {r['compile_s']:>9.1f} "
              f"{r['eval_us']:>8.1f} {r['rtf']:>12.1f} {r['finite']}")  # fmt: skip
    if args.lap:
        from racesim.scenario import load_scenario
        from racesim.sim.multibody import drive_lap, reference_from_csv

        root = Path(__file__).resolve().parents[1]
        sc = load_scenario(root / "scenarios" / "darlington.yaml")
        from racesim.model.multibody_car import build

        reference = reference_from_csv(root / "tests" / "sim" / "data" / "darlington_curved_refined.csv")
        car = build(sc.car())
        t0 = time.perf_counter()
        lap = drive_lap(car, sc.surface_model("curved"), reference, speed_scale=0.9, max_time=40.0, jit=args.jit)
        wall = time.perf_counter() - t0
        print(f"Darlington curved lap at 90 % of the optimal speeds, RK4 at {1e3 * lap.step_s:.3f} ms (automatic): "
              f"{lap.stop_reason}, {lap.lap_time:.3f} s simulated "
              f"in {lap.wall_s:.2f} s of stepping ({lap.lap_time / lap.wall_s:.1f}x real time), {wall:.1f} s with "
              f"build{' and compile' if args.jit else ''} ({lap.lap_time / wall:.1f}x)")  # fmt: skip
    r = measure_car(jit=args.jit)
    print(f"{'car':>6} {r['nq']:>5} {r['nv']:>5} {r['build_s']:>8.2f} {r['compile_s']:>9.1f} {'-':>8} "
          f"{r['rtf']:>12.1f} {r['finite']}   (the multibody car, {r['bodies']} bodies, + 8 slip states)")  # fmt: skip
    print(f"peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
