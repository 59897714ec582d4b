"""Example 5: minimum lap time on Darlington, flat and curved surface, with the paper-style figures.

Run: ``python examples/05_min_lap_darlington.py [--small]``. The paper's Section 5 problem:
minimise the lap time of the car of ``cars/nascar_cup.yaml`` on ``tracks/darlington.yaml``
(anticlockwise), once on the ``flat`` variant (planar cross-sections) and once on the ``curved``
one (variable camber), with :func:`racesim.lap.solve.solve_scenario` (initial guess from the
quasi-steady lap, Legendre-Gauss-Radau collocation, IPOPT). The same as
``racesim solve scenarios/darlington.yaml --surface both``.

Prints each solve's status, lap time and iterations beside the paper's Table 1 (optimal: flat
30.48 s, curved 30.63 s, measured 30.60 s; racesim's track and aero map are synthetic, so the
times agree in size, not to the hundredth), and writes ``05_min_lap_darlington/<surface>/``
(``solution.csv``, ``summary.json``, figures; small mode: no per-surface figures) and the two-surface figures of the paper's
Figs. 6-11 and A3 (curved solid, flat dot-dashed) into ``05_min_lap_darlington/``.

Full mode: the solver defaults (250 intervals of degree 3; several minutes on one core). Small
mode: 12 intervals and at most 15 IPOPT iterations, the flat solve warm-started from the curved
one, for the test suite: such a run stops before converging, and the example says so (the last
iterate is still written and drawn).
"""

from __future__ import annotations

import _common
import attrs

from racesim.lap import figures
from racesim.lap.options import SolverOptions
from racesim.lap.solve import solve_scenario
from racesim.scenario import load_scenario
from racesim.track import load_track, reference_laps

#: the paper's Table 1, from the track file's ``reference:`` (s)
_LAPS = reference_laps(load_track(_common.TRACK))
PAPER = {"flat": _LAPS["optimal_flat"], "curved": _LAPS["optimal_curved"], "measured": _LAPS["measured"]}


def options(small: bool, scenario) -> SolverOptions:
    opts = scenario.section("solver") or SolverOptions()
    if small:
        opts = attrs.evolve(opts, intervals=12, max_iter=15, qss_step=50.0, output_step=5.0)
    return opts


def main() -> int:
    small = _common.small()
    out = _common.out_dir("05_min_lap_darlington")
    sc = load_scenario(_common.SCENARIO)
    opts = options(small, sc)
    print(f"{sc.name}: {opts.intervals} intervals of degree {opts.degree}, IPOPT max_iter {opts.max_iter}"
          + (" (small mode)" if small else ""))  # fmt: skip
    results = {}
    for kind in ("curved", "flat"):
        folder = out / kind
        folder.mkdir(parents=True, exist_ok=True)
        print(f"\n== {kind} surface ==")
        # small mode: the flat solve starts from the curved one's last iterate (skips the quasi-steady lap)
        warm = out / "curved" / "solution.csv" if small and kind == "flat" else None
        res = solve_scenario(sc, kind, folder, opts=opts, warm_start=warm, progress=lambda line: None)
        if not small:
            figures.write_all({kind: res.table}, folder, res.model.surface)
        results[kind] = res
        s = res.summary
        state = "converged" if s["converged"] else f"NOT CONVERGED ({s['status']}): last iterate written"
        start = f"quasi-steady lap {s['qss_lap_time_s']:.3f} s" if warm is None else "warm start from curved"
        print(f"  {start} -> optimal lap {s['lap_time_s']:.3f} s "
              f"(paper {PAPER[kind]:.2f} s); {s['iterations']} iterations, solve {s['solve_wall_s']:.1f} s; {state}")  # fmt: skip
        print(f"  max constraint violation {s['max_constraint_violation']:.2e}; wrote {folder}/solution.csv")
    paths = figures.write_all({k: r.table for k, r in results.items()}, out, results["curved"].model.surface)
    for p in paths:
        print(f"wrote {p}")
    c, f = results["curved"].summary, results["flat"].summary
    print(f"\ncurved - flat: {c['lap_time_s'] - f['lap_time_s']:+.3f} s (paper {PAPER['curved'] - PAPER['flat']:+.2f} s;"
          f" measured lap {PAPER['measured']:.2f} s)")  # fmt: skip
    if not (c["converged"] and f["converged"]):
        print("note: at least one solve did not converge" + (" (expected in small mode)" if small else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
