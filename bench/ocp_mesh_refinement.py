"""hp mesh refinement of the Darlington lap and the mesh-doubling check (issue [F]).

Solves the scenario's lap from a coarse uniform mesh with Patterson-Hager-Rao hp refinement
(``racesim.ocp.refine``) until the relative collocation error of every interval is within the
tolerance, prints each pass (intervals, collocation points, J, iterations, mesh error), then splits
every interval of the final mesh in two (same degrees), re-solves from the refined solution and
prints the change of the lap time.

    .venv/bin/python bench/ocp_mesh_refinement.py                         # 60 intervals, tol 1e-3, curved
    .venv/bin/python bench/ocp_mesh_refinement.py --intervals 40 --tol 1e-3 --surface flat --out out/refined
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import attrs

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    from racesim.lap.options import SolverOptions
    from racesim.lap.solve import make_backend, solve_scenario
    from racesim.scenario import load_scenario

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--intervals", type=int, default=60, help="starting uniform mesh")
    ap.add_argument("--tol", type=float, default=1e-3, help="mesh tolerance (relative collocation error)")
    ap.add_argument("--surface", choices=["flat", "curved"], default="curved")
    ap.add_argument("--passes", type=int, default=20, help="most refinement passes")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "bench_refined", help="folder for the refined solution")
    args = ap.parse_args(argv)

    sc = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    opts = attrs.evolve(SolverOptions(), intervals=args.intervals, refine=True, mesh_tolerance=args.tol,
                        refine_passes=args.passes)  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    print(f"hp refinement, synthetic Darlington, {args.surface}: {args.intervals} intervals, tol {args.tol:g}")
    t0 = time.perf_counter()
    res = solve_scenario(sc, args.surface, args.out, opts=opts, progress=lambda line: None)
    wall = time.perf_counter() - t0
    sol = res.solution
    print(f"{'pass':>4} {'intervals':>9} {'points':>7} {'J':>10} {'iters':>6} {'mesh error':>11} status")
    for k, h in enumerate(sol.history, 1):
        print(f"{k:>4} {h['intervals']:>9} {h['points']:>7} {h['J']:>10.5f} {h['iterations']:>6} "
              f"{h['mesh_error']:>11.3g} {h['status']}")  # fmt: skip
    reached = sol.mesh_error is not None and sol.mesh_error <= args.tol
    lap = float(sol.final("t"))
    print(f"refined: lap {lap:.4f} s, mesh error {sol.mesh_error:.3g} ({'within' if reached else 'ABOVE'} "
          f"tolerance), {wall:.0f} s wall; solution in {args.out}")  # fmt: skip

    doubled = sol.mesh.doubled()
    backend = make_backend(res.model, attrs.evolve(opts, refine=False), progress=lambda line: None)
    t1 = time.perf_counter()
    sol2 = backend.solve_on_mesh(doubled, warm_start=sol)
    lap2 = float(sol2.final("t"))
    print(f"doubled mesh: {doubled.intervals} intervals, {doubled.n_collocation} points: lap {lap2:.4f} s, "
          f"change {100 * (lap2 - lap) / lap:+.4f} %, {sol2.iterations} iterations, {sol2.status}, "
          f"{time.perf_counter() - t1:.0f} s wall")  # fmt: skip
    return 0 if reached and sol2.converged else 1


if __name__ == "__main__":
    sys.exit(main())
