"""``racesim tyre-rig CAR --out DIR [--corner fr ...] [--all]``: plot a car's tyres (and other components).

Writes ``CORNER_curves.png`` (pure-slip force curves at the table loads) and
``CORNER_ellipse.png`` (combined slip inside the friction ellipse) per corner; with ``--all``
also the aero rig (``aero_coefficients.png``, ``aero_forces.png``) and the suspension rig
(``suspension_ride_heights.png``). ``--out`` follows :func:`racesim.io.outdir.prepare_output_dir`:
an existing non-empty folder needs ``--force`` (which only empties a folder racesim made).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from racesim.chassis import CORNERS
from racesim.io.outdir import FORCE_HELP

NAME = "tyre-rig"
HELP = "plot tyre force curves and friction ellipses of a car (--all: aero and suspension rigs too)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("car", help="car YAML file")
    parser.add_argument("--out", required=True, help="folder for the PNG files")
    parser.add_argument("--corner", action="append", choices=CORNERS, help="corner(s) to plot (default: all four)")
    parser.add_argument("--all", action="store_true", help="also run the aero and suspension rigs")
    parser.add_argument("--force", action="store_true", help=FORCE_HELP)


def run(args: argparse.Namespace) -> int:
    from racesim.car import load_car
    from racesim.io.outdir import prepare_output_dir
    from racesim.rigs import aero_rig, suspension_rig, tyre_rig

    car = load_car(args.car)
    out = prepare_output_dir(Path(args.out), force=args.force, inputs=(args.car,))
    paths = []
    for corner in args.corner or CORNERS:
        paths += tyre_rig.plot(car.tyres[corner], out, name=corner)
    if args.all:
        if car.aero is not None:
            paths += aero_rig.plot(car.aero, out)
        paths += suspension_rig.plot(car.suspension, car.chassis, out)
    for p in paths:
        print(f"wrote {p}")
    return 0
