"""Sensitivity of the synthetic-Darlington lap to the facts the public record leaves open.

Regenerates the synthetic track (``racesim.surfaces.darlington``) with another half-width or with
the four turns' banking lowered by a few degrees, prints its boundary elevation ranges against the
paper's (4.49 m outer, 1.31 m inner), optionally raises the synthetic aero map's drag coefficient
by a constant (the paper withholds its aero map; MODEL_NOTES §9 allows C_D 0.35-0.40, and the
shipped map gives 0.364 at the paper's on-track ride heights), and solves the lap on a coarse mesh
(40 intervals by default: differences below about 0.3 % are within the lap problem's spread of
local optima).

    .venv/bin/python bench/lap_sensitivity.py                          # 7.5 m half-width, official banking
    .venv/bin/python bench/lap_sensitivity.py --half-width 6 --bank-drop 2 --intervals 40
    .venv/bin/python bench/lap_sensitivity.py --bank-drop 1.01 --drag-delta 0.036 --intervals 150
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import attrs
import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _plain(value: object) -> object:
    if isinstance(value, np.ndarray):
        return [float(x) for x in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def main(argv: list[str] | None = None) -> int:
    from racesim.io import yamlio
    from racesim.lap.options import SolverOptions
    from racesim.lap.solve import solve_scenario
    from racesim.scenario import load_scenario
    from racesim.surfaces import darlington

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--half-width", type=float, default=darlington.OvalSpec().half_width, help="m")
    ap.add_argument("--bank-drop", type=float, default=0.0, help="degrees taken off the turns' banking")
    ap.add_argument("--drag-delta", type=float, default=0.0, help="added to the drag coefficient C_D everywhere")
    ap.add_argument("--surface", choices=("flat", "curved"), default="curved")
    ap.add_argument("--intervals", type=int, default=40)
    args = ap.parse_args(argv)

    base = darlington.OvalSpec()
    spec = attrs.evolve(base, half_width=args.half_width, bank12=base.bank12 - args.bank_drop,
                        bank34=base.bank34 - args.bank_drop)  # fmt: skip
    track, report = darlington.generate(spec)
    print(f"track: half-width {spec.half_width} m, banking {spec.bank12}/{spec.bank34} deg; elevation ranges "
          f"{report['outer_range_m']:.3f} m outer, {report['inner_range_m']:.3f} m inner (paper 4.49 / 1.31)")  # fmt: skip
    car = yamlio.load(ROOT / "cars" / "nascar_cup.yaml")
    # the constant monomial comes first (racesim.aero.polynomial); CD_x is minus the drag coefficient
    car["aero"]["cd_x"][0] -= args.drag_delta
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        yamlio.dump(folder / "track.yaml", _plain(track))
        yamlio.dump(folder / "car.yaml", car)
        yamlio.dump(folder / "scenario.yaml", {"schema_version": 1, "name": "sensitivity",
                    "car": str(folder / "car.yaml"), "track": str(folder / "track.yaml"),
                    "surface": args.surface})  # fmt: skip
        opts = SolverOptions(intervals=args.intervals, qss_step=50.0, output_step=5.0)
        (folder / "out").mkdir()
        res = solve_scenario(load_scenario(folder / "scenario.yaml"), args.surface, folder / "out", opts=opts,
                             progress=lambda line: None)  # fmt: skip
    s = res.summary
    print(f"drag coefficient +{args.drag_delta:g}; {args.surface} lap {s['lap_time_s']:.3f} s ({args.intervals} intervals, "
          f"{s['status']}); paper measured 30.60 s")  # fmt: skip
    if s["slide_retry"]:
        r = s["slide_retry"]
        second = "interrupted" if r.get("interrupted") else f"J {r['second_J']:.3f}"
        print(f"  the first solution slid (J {r['first_J']:.3f}): solved again from a {r['qss_step']:g} m guess "
              f"({second}), the {r['kept']} kept")  # fmt: skip
    for line in s["warnings"]:
        print(f"  warning: {line}")
    return 0 if s["converged"] else 1


if __name__ == "__main__":
    sys.exit(main())
