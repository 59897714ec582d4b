"""Cost of the car-on-track model: one residual and one Jacobian evaluation, and the QSS lap.

Run: ``.venv/bin/python bench/bench_model.py [--reps 5000] [--step 10] [--no-qss]``.

Prints, for the distance-domain residual ``dae_fn(x, x', z, u, q, p)`` (22 rows) and its Jacobian
with respect to ``(x, x', z, u)`` (22 x 35) at a Turn 2 state of the curved Darlington surface:

* microseconds per call from Python (one call at a time: includes CasADi's call overhead), and per
  evaluation inside a ``map`` of 1000 (the figure an OCP sees, where one Function serves the mesh);
* the same for the CasADi virtual machine, ``.generate`` + ``gcc -O2`` loaded by ``ca.external``,
  and CasADi's JIT option (``-O2``);
* the QSS lap (:func:`racesim.qss.profile.solve_qss`) on Darlington, flat and curved, stations every
  ``--step`` m: lap time and wall time.
"""

from __future__ import annotations

import argparse
import gc
import os
import subprocess
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np

from racesim.model import CarOnTrack
from racesim.qss.profile import solve_qss
from racesim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]


def state(model: CarOnTrack) -> tuple[np.ndarray, ...]:
    """A realistic Turn 2 point: x, x', z, u, (q, q_s), p."""
    x = np.zeros(len(model.states))
    vals = dict(u=65.0, v=0.6, n=2.5, chi=0.03, omega_z=-0.35, delta=-0.025, kappa_rr=0.015, kappa_rl=0.012, t=9.0)
    for k, v in vals.items():
        x[model.states.index[k]] = v
    xp = np.full(len(x), 1e-3)
    z = -np.array([7000.0, 3000.0, 6500.0, 2500.0])
    return x, xp, z, np.zeros(len(model.controls)), model.local_data(np.array([700.0])), model.parameters


def functions(model: CarOnTrack) -> dict[str, ca.Function]:
    f = model.dae_fn
    syms = [ca.SX.sym(f.name_in(i), f.size_in(i)) for i in range(f.n_in())]
    r = f(*syms)
    w = ca.vertcat(*syms[:4])
    return {
        "residual": ca.Function("model_residual", syms, [r]),
        "jacobian": ca.Function("model_jacobian", syms, [ca.jacobian(r, w)]),
    }


def per_call_us(fn: ca.Function, args: tuple, reps: int) -> float:
    """One call at a time from Python, inputs already DM (so only CasADi's call overhead is added)."""
    dm = [ca.DM(np.asarray(a, float)) for a in args]
    fn(*dm)
    t0 = time.perf_counter()
    for _ in range(reps):
        fn(*dm)
    return (time.perf_counter() - t0) / reps * 1e6


def per_eval_mapped_us(fn: ca.Function, args: tuple, n: int = 1000, reps: int = 20) -> float:
    """Per evaluation inside ``fn.map(n)``: x, x', z, u, q per node, the parameters p shared (as in the OCP)."""
    mapped = fn.map(n, [False] * (fn.n_in() - 1) + [True], [False] * fn.n_out())
    margs = [ca.DM(np.tile(np.asarray(a, float).reshape(-1, 1), (1, n))) for a in args[:-1]]
    margs.append(ca.DM(np.asarray(args[-1], float)))
    mapped(*margs)
    t0 = time.perf_counter()
    for _ in range(reps):
        mapped(*margs)
    return (time.perf_counter() - t0) / (reps * n) * 1e6


def generated(fn: ca.Function, folder: Path) -> tuple[ca.Function, float]:
    """``fn`` through ``.generate`` and ``gcc -O2 -shared``; returns the external Function and the compile time."""
    t0 = time.perf_counter()
    c = fn.generate(f"{fn.name()}.c", {"with_header": False})
    src = Path(c)
    if not src.is_absolute():
        src = Path.cwd() / src
    lib = folder / f"{fn.name()}.so"
    subprocess.run(["gcc", "-O2", "-shared", "-fPIC", str(src), "-o", str(lib), "-lm"], check=True)
    return ca.external(fn.name(), str(lib)), time.perf_counter() - t0


def jitted(fn: ca.Function) -> tuple[ca.Function, float]:
    t0 = time.perf_counter()
    opts = {"jit": True, "jit_cleanup": False, "compiler": "shell", "jit_options": {"flags": ["-O2"], "cleanup": False}}
    syms = [ca.SX.sym(fn.name_in(i), fn.size_in(i)) for i in range(fn.n_in())]
    out = ca.Function(fn.name() + "_jit", syms, [fn(*syms)], opts)
    return out, time.perf_counter() - t0


def bench_functions(model: CarOnTrack, reps: int) -> None:
    args = state(model)
    fns = functions(model)
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)  # .generate and the JIT write their C files into the working directory
        try:
            print(f"{'function':10s} {'variant':12s} {'us/call':>9s} {'us/eval (map 1000)':>19s} {'compile s':>10s}")
            for name, fn in fns.items():
                ref = np.asarray(fn(*args))
                variants = [("casadi VM", fn, 0.0)]
                ext, tc = generated(fn, Path(tmp))
                variants.append(("gcc -O2", ext, tc))
                jit, tj = jitted(fn)
                variants.append(("JIT -O2", jit, tj))
                for label, f, tcomp in variants:
                    assert np.allclose(np.asarray(f(*args)), ref, rtol=1e-12, atol=1e-9), label
                    one = per_call_us(f, args, reps)
                    mapped = per_eval_mapped_us(f, args)
                    print(f"{name:10s} {label:12s} {one:9.2f} {mapped:19.3f} {tcomp:10.2f}")
                print(
                    f"{'':10s} shape {fn.size1_out(0)} x {fn.size2_out(0)}, nnz {fn.nnz_out(0)}, SX ops {fn.n_instructions()}"
                )
            gc.collect()  # JIT objects delete their ./ files on destruction: do it while ./ is still tmp
        finally:
            os.chdir(cwd)


def bench_qss(step: float) -> None:
    sc = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    track = sc.track()
    for variant in ("flat", "curved"):
        model = CarOnTrack(sc.car(), track.surface(variant, direction=sc.direction))
        res = solve_qss(model, step=step)
        print(
            f"QSS Darlington {variant:6s} step {step:g} m: {len(res.s)} stations, lap {res.lap_time_s:.3f} s, "
            f"wall {res.wall_s:.1f} s, converged {res.converged} ({res.failed_stations} failed solves)"
        )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5000, help="calls per timing (default 5000)")
    ap.add_argument("--step", type=float, default=10.0, help="QSS station spacing, m (default 10)")
    ap.add_argument("--no-qss", action="store_true", help="skip the QSS laps")
    args = ap.parse_args()
    sc = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    t0 = time.perf_counter()
    model = sc.model("curved")
    print(f"model build {time.perf_counter() - t0:.2f} s; {len(model.residual_names)} residual rows")
    bench_functions(model, args.reps)
    if not args.no_qss:
        bench_qss(args.step)


if __name__ == "__main__":
    main()
