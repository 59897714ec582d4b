"""Example 8: a small set-up sweep on an embedded Dask cluster.

Run: ``python examples/08_setup_sweep.py [--small]``. A set-up sweep (:mod:`racesim.sweep`) solves
the nominal car once, then one minimum-lap-time problem per point of the sweep, each re-using the
NLP built for the nominal car with the point's parameter vector and warm-started from the
nominal solution, on a Dask ``LocalCluster`` started (and stopped) by the sweep. Here: the
rear-left wheel rate ``car.suspension.k_rl`` (nominal 50.75 kN/m), the soft corner of the
paper's asymmetric set-up. The same as ``racesim sweep FILE.yaml`` with the sweep file this
example writes.

Prints the nominal lap, every point's lap time and status, the best points, and writes
``08_setup_sweep/``: ``sweep.yaml`` (the sweep file), ``scenario.yaml`` (small mode: a coarse
solver section), and the sweep's outputs in ``sweep/`` (``results.parquet`` or CSV,
``best.csv``, ``sensitivity.png``: lap time against each parameter).

Full mode: 5 points from 40 to 80 kN/m, 100 intervals, 2 workers. Small mode: 2 points, 12
intervals, 1 worker (the nominal solve converges in about 90 IPOPT iterations; if it did not, the
sweep would refuse to warm-start points from it and this example would say so).
"""

from __future__ import annotations

import _common

from racesim.core.errors import SolveError
from racesim.io import yamlio


def main() -> int:
    small = _common.small()
    out = _common.out_dir("08_setup_sweep")
    scenario = {
        "schema_version": 1,
        "name": "Darlington, paper car (sweep example)",
        "car": str(_common.CAR),
        "track": str(_common.TRACK),
        "surface": "curved",
        "solver": {"intervals": 12 if small else 100, "qss_step": 50.0 if small else 20.0, "max_iter": 400},
    }
    sc_path = yamlio.dump(out / "scenario.yaml", scenario, header="# examples/08_setup_sweep.py\n")
    sweep = {
        "schema_version": 1,
        "name": "rear-left wheel rate",
        "scenario": "scenario.yaml",
        "method": "grid",
        "parameters": {"car.suspension.k_rl": "45e3:55e3:2" if small else "40e3:80e3:5"},
        "workers": 1 if small else 2,
        "best": 3,
    }
    sweep_path = yamlio.dump(out / "sweep.yaml", sweep, header="# examples/08_setup_sweep.py\n")
    print(f"wrote {sc_path}\nwrote {sweep_path}")

    from racesim.sweep import load_sweep
    from racesim.sweep.runner import format_result, run_sweep

    cfg = load_sweep(sweep_path)
    print(f"sweep '{cfg.name}': {', '.join(d.path for d in cfg.dims)}, {cfg.method}, {cfg.workers} worker(s)")
    try:
        outcome = run_sweep(cfg, out / "sweep", force=True, log=lambda line: print(f"  {line}", flush=True))
    except SolveError as exc:
        print(f"the sweep stopped: {exc}")
        return 0
    for row in outcome.rows:
        lap = row.get("lap_time_s")
        lap_text = f"{lap:.4f} s" if isinstance(lap, float) else str(lap)
        print(f"  k_rl = {row['car.suspension.k_rl']:.0f} N/m: lap {lap_text}, {row.get('status')}, "
              f"{row.get('iterations')} iterations")  # fmt: skip
    print(format_result(outcome))
    for name in sorted(p.name for p in (out / "sweep").iterdir() if p.is_file() and not p.name.startswith(".")):
        print(f"wrote {out / 'sweep' / name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
