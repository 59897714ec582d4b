"""Build and solve time of the casadi_lgr transcription versus mesh size, on a synthetic problem of the car's size.

The synthetic lap problem (not a car; same dimensions and structure as the lap model):
12 states (10 periodic "dynamic" states in 5 coupled nonlinear oscillators, a time-like state
``t' = 1/v`` with ``v`` one of the states, and an energy-like state, both non-periodic), 5 controls,
4 algebraic variables defined implicitly (``z_i = a_i x x + 0.1 sin z_i``, like normal loads) and
entering the implicit "mass matrix" of the dynamics (``(1 + 0.05 z^2) x' = f``), 2 rows of track
data (curvature-like, banking-like), 10 path constraints (friction-circle-like quadratic limits)
and cost ``t' + small control regularisation`` (minimum time).

    .venv/bin/python bench/bench_transcription.py                 # 250 500 1000 2000 intervals
    .venv/bin/python bench/bench_transcription.py --intervals 250 500 --no-expand --pivot-order 7 --jit

Each size runs in its own process so the peak memory (``resource.getrusage``) is per size.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time

import casadi as ca
import numpy as np

from racesim.core.variables import Variable, VariableSet
from racesim.ocp.casadi_lgr import CasadiLGR
from racesim.ocp.mesh import Radau
from racesim.ocp.problem import LapProblem

LENGTH = 2000.0


def synthetic_problem() -> LapProblem:
    """A nonlinear minimum-time-like lap problem of the car's size (see module docstring)."""
    states = VariableSet()
    states.add(Variable("v", "m/s", "speed", nominal=50.0, lower=10.0, upper=90.0))
    for i in range(9):
        states.add(Variable(f"y{i}", "-", f"oscillator state {i}", nominal=0.5, lower=-3.0, upper=3.0))
    states.add(Variable("t", "s", "time", nominal=40.0))
    states.add(Variable("e", "MJ", "energy", nominal=10.0))
    controls = VariableSet()
    for i in range(5):
        controls.add(Variable(f"u{i}", "-", f"control {i}", nominal=1.0, lower=-2.0, upper=2.0))
    algebraics = VariableSet()
    for i in range(4):
        algebraics.add(Variable(f"z{i}", "kN", f"load-like {i}", nominal=4.0, lower=0.0, upper=20.0))
    nx, nu, nz, nq, np_ = 12, 5, 4, 2, 3
    x, xd = ca.SX.sym("x", nx), ca.SX.sym("xd", nx)
    z, u, q, p = ca.SX.sym("z", nz), ca.SX.sym("u", nu), ca.SX.sym("q", nq), ca.SX.sym("p", np_)
    v, y = x[0], x[1:10]
    kappa, bank = q[0], q[1]
    P_max, drag, grip = p[0], p[1], p[2]
    m = [1 + 0.05 * z[i % 4] ** 2 / 16 for i in range(10)]
    thrust = u[0] * (1 + 0.1 * ca.tanh(z[2] - z[3]))
    f = [thrust - drag * v**2 / 2500 - 0.3 * y[0] * y[1] - 0.2 * kappa * 100 * v * y[2] / 50]
    for j in range(9):
        osc = j // 2
        yj, yk = y[j], y[j + 1 if (j % 2 == 0 and j < 8) else j - 1]
        drive = u[1 + osc % 4] if j % 2 == 1 else 0.0
        f.append(0.02 * (yk - 0.3 * yj - 0.1 * yj**3) + 0.01 * drive + 0.02 * kappa * 100 * (j % 3 == 0) + 0.01 * bank)
    rows = [m[i] * xd[i] - f[i] / (1 if i else 50 / 1) for i in range(10)]
    rows[0] = m[0] * xd[0] - f[0] / v  # v' = a / v (s-domain)
    rows.append(xd[10] - 1.0 / v)  # t' = 1/v
    rows.append(xd[11] - ca.fmax(u[0], 0) * v * 1e-4)  # energy (smooth enough for IPOPT here)
    for i in range(4):
        rows.append(z[i] - (4 + 2 * (-1) ** i * y[i] * y[i + 1] + 0.5 * y[i + 4] + 0.1 * ca.sin(z[i])))
    dae = ca.Function("dae", [x, xd, z, u, q, p], [ca.vertcat(*rows)])
    g = []
    for i in range(4):
        g.append((u[0] / 2) ** 2 + (u[1 + i] / 2) ** 2 + 0.1 * y[i] ** 2 - grip * z[i] / 4)
    g += [v * u[0] / P_max, y[4] ** 2 + y[5] ** 2, y[6] * y[7], u[1] - u[2], v * kappa * 30, z[0] - z[1] + z[2] - z[3]]
    path = ca.Function("path", [x, z, u, q, p], [ca.vertcat(*g)])
    lo = np.array([-np.inf] * 4 + [-np.inf, 0.0, -1.0, -1.0, -3.0, -4.0])
    hi = np.array([0.0] * 4 + [1.0, 4.0, 1.0, 1.0, 3.0, 4.0])
    cost = ca.Function("cost", [x, z, u, q, p], [1.0 / v + 1e-3 * ca.sumsqr(u) + 1e-3 * ca.sumsqr(y)])
    rnom = np.array([1 / 50] + [0.02] * 9 + [1 / 50, 1e-3] + [4.0] * 4)

    def local_data(s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        w = 2 * np.pi * s / LENGTH
        return np.vstack([0.004 * (1 - np.cos(2 * w)) + 0.001 * np.sin(5 * w), 0.1 * np.sin(2 * w)])

    return LapProblem(
        states=states, controls=controls, algebraics=algebraics, dae=dae, path=path,
        path_names=tuple(f"g{i}" for i in range(10)), path_lower=lo, path_upper=hi, path_nominal=np.ones(10),
        cost=cost, local_data=local_data, length=LENGTH, parameters=np.array([100.0, 1.0, 1.0]),
        residual_nominal=rnom, non_periodic={"t": 0.0, "e": 0.0},
    )  # fmt: skip


def run_one(intervals: int, degree: int, expand: bool, pivot: int, max_iter: int, jit: bool = False) -> dict:
    pb = synthetic_problem()
    opts = {"ipopt.mumps_pivot_order": pivot, "ipopt.max_iter": max_iter, "ipopt.print_level": 0}
    backend = CasadiLGR(pb, transcription=Radau(degree, intervals), expand=expand, options=opts, jit=jit)
    sol = backend.solve()
    nlp = backend._nlp
    ev = sum(v for k, v in sol.stats.items() if k.startswith("t_wall_nlp_"))
    return {
        "intervals": intervals, "nvar": nlp.nw, "ncon": int(nlp.nlp["g"].numel()), "transcribe": nlp.build_time,
        "build": sol.build_time, "solve": sol.solve_time, "iters": sol.iterations, "status": sol.status,
        "eval": ev, "J": sol.J, "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "t_lap": sol.final("t"), "time": time.time(),
    }  # fmt: skip


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--intervals", type=int, nargs="+", default=[250, 500, 1000, 2000])
    ap.add_argument("--degree", type=int, default=3)
    ap.add_argument("--no-expand", action="store_true", help="keep the interval function MX")
    ap.add_argument("--pivot-order", type=int, default=6, help="ipopt.mumps_pivot_order")
    ap.add_argument("--max-iter", type=int, default=500)
    ap.add_argument("--jit", action="store_true", help="compile the interval functions (gcc; cached by content hash)")
    ap.add_argument("--single", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.single:
        print(json.dumps(run_one(a.intervals[0], a.degree, not a.no_expand, a.pivot_order, a.max_iter, a.jit)))
        return 0
    head = "intervals  NLP vars  constraints  build s  solve s  iters  s/iter  eval s  peak MB  status"
    print(f"degree {a.degree}, expand={not a.no_expand}, mumps_pivot_order={a.pivot_order}, jit={a.jit}")
    print(head)
    for n in a.intervals:
        cmd = [sys.executable, __file__, "--single", "--intervals", str(n), "--degree", str(a.degree),
               "--pivot-order", str(a.pivot_order), "--max-iter", str(a.max_iter)] + (["--no-expand"] * a.no_expand) + (["--jit"] * a.jit)  # fmt: skip
        out = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if out.returncode:
            print(f"{n:9d}  failed: {out.stderr.strip().splitlines()[-1:]}")
            continue
        r = json.loads(out.stdout.strip().splitlines()[-1])
        per = r["solve"] / max(r["iters"], 1)
        print(f"{n:9d}  {r['nvar']:8d}  {r['ncon']:11d}  {r['build']:7.2f}  {r['solve']:7.2f}  {r['iters']:5d}  "
              f"{per:6.3f}  {r['eval']:6.2f}  {r['peak_mb']:7.0f}  {r['status']}")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
