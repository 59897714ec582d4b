"""Benchmark: the whole surface geometry at 100 000 (s, n) points with a mapped CasADi Function.

    .venv/bin/python bench/bench_geometry.py

Prints the time of (a) ``q(s)`` from the periodic splines plus the geometry (MX, BSpline nodes),
(b) the geometry and kinematics from precomputed numeric ``q`` (the OCP's case), target < 0.5 s.
"""

from __future__ import annotations

import time
from pathlib import Path

import casadi as ca
import numpy as np

from racesim.surfaces.local_data import NQ
from racesim.track import load_track

N = 100_000


def main() -> None:
    track = load_track(Path(__file__).resolve().parents[1] / "tracks" / "darlington.yaml")
    surf = track.surface("curved")
    rng = np.random.default_rng(0)
    s = rng.uniform(0, surf.length, N)
    n = rng.uniform(-7.5, 7.5, N)
    geo = surf.geometry_function()
    ms, mn = ca.MX.sym("s"), ca.MX.sym("n")
    full = ca.Function("full", [ms, mn], geo(surf.local_data(ms), mn))
    fmap = full.map(N)
    t0 = time.perf_counter()
    out = fmap(s[None, :], n[None, :])
    t_full = time.perf_counter() - t0
    q = surf.local_data_grid(s)
    t0 = time.perf_counter()
    gmap = geo.map(N)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    qd, nd = ca.DM(q), ca.DM(n[None, :])
    t_conv = time.perf_counter() - t0
    t0 = time.perf_counter()
    out2 = gmap(qd, nd)
    t_geo = time.perf_counter() - t0
    qs, ns, chi, u, v = (ca.SX.sym(k) for k in ("q", "n", "chi", "u", "v"))
    qs = ca.SX.sym("q", NQ)
    k = surf.kinematics(qs, ns, chi, u, v)
    g = surf.gravity(qs, ns, chi)
    kin = ca.Function(
        "kin",
        [qs, ns, chi, u, v],
        [k.s_dot, k.n_dot, k.chi_dot_minus_omega_z, k.omega_x, k.omega_y, g.G_x, g.G_y, g.G_z],
    )
    t0 = time.perf_counter()
    kin.map(N)(qd, nd, 0.05, 70.0, 1.0)
    t_kin = time.perf_counter() - t0
    assert np.allclose(np.asarray(out[5]), np.asarray(out2[5]))
    print(f"geometry incl. spline q(s), {N} points (MX map): {t_full:.3f} s")
    print(f"geometry from numeric q,     {N} points (SX map): {t_geo:.3f} s evaluation (target < 0.5 s)")
    print(f"   + map build {t_build:.3f} s, numpy -> DM conversion of q {t_conv:.3f} s (once per mesh in an OCP)")
    print(f"kinematics + gravity,        {N} points (SX map): {t_kin:.3f} s")
    print(f"geometry function: {geo.n_nodes()} SX nodes; kinematics+gravity: {kin.n_nodes()} SX nodes")


if __name__ == "__main__":
    main()
