"""A synthetic "wind tunnel" for the NASCAR Cup car (the paper withholds its aero coefficients).

**The data this module makes are synthetic.** They are physically plausible (MODEL_NOTES §9),
not measurements. Regenerate the shipped file deterministically with::

    python -m racesim.aero.synthetic --out cars/data/nascar_wind_tunnel.csv
    racesim fit-aero cars/data/nascar_wind_tunnel.csv --out cars/nascar_cup_aero.yaml

Inputs: front ride height ``f`` (splitter, P5) and rear ride height ``r`` (mean of P3, P4) in m,
roll ``phi`` (positive right side down) and side-slip ``beta = atan(v/u)`` in rad. With
``x = f / f_stall`` and ``dr = r - r_0`` (``f_stall = 20 mm``, ``r_0 = 130 mm``):

- front downforce ``CL_f = (0.10 + 0.20 * 2x/(1 + x^2) + 0.8 dr)(1 - 20 phi^2)(1 - 8 beta^2)``:
  rises as the splitter comes down, peaks at ``f_stall`` and falls below it (the splitter stalls);
- rear downforce ``CL_r = (0.70 + 1.2 dr - 10 dr^2)(1 - 8 beta^2)``;
- drag ``C_D = 0.315 + 0.05 (CL_f + CL_r) + 1.5 beta^2 + 2 phi^2 + 0.15 dr``;
- side force ``C_Y = -0.03 - 1.6 beta (1 + 20 beta^2) - 0.3 phi`` (opposes the side-slip;
  the asymmetric body gives a small leftward force at zero slip);
- moments in the sign convention of the paper's (44)-(46) about the mass centre, referred to
  ``M_arm``: pitch ``CM_y = (a CL_f - b CL_r) / M_arm`` (front downforce acts at the front axle,
  rear at the rear axle), roll ``CM_x = -y_cp (CL_f + CL_r) / M_arm`` with the downforce's lateral
  centre ``y_cp = 0.04 + 2 phi + 0.5 beta`` m (rolling right-down loads the right side), yaw
  ``CM_z = x_s C_Y / M_arm`` with the side force acting ``x_s = 0.35`` m ahead of the mass centre
  (aerodynamically destabilising, yaw moment growing with side-slip).

Then ``CD_x = -C_D`` (drag), ``CD_y = C_Y``, ``CD_z = -(CL_f + CL_r)`` (downforce), as
:mod:`racesim.aero.base` documents. At ``f = 35 mm, r = 130 mm`` and 70 m/s with
``rho = 1.156, A_f = 2.24``: ``C_D = 0.364`` (2.31 kN), downforce 6.2 kN, 28 % on the front.

Calibration: the levels are chosen so that the paper's car, with its Appendix 5 springs, rides as
the paper's Fig. 9 reports: on the straights about 27 mm front / 131 mm rear at 78 m/s (paper:
35 / 130 mm), in Turns 1-2 about 15 / 116 mm (paper: 25-30 / 115 mm), with a downforce at the
low end of MODEL_NOTES §9's 6-9 kN. A front-heavier map (45 %) pushes the splitter to the road
(below the tunnel's 15 mm) in the turns, where the fitted polynomial extrapolates.

Sample design: a full grid, splitter 15-60 mm (7 levels), rear 90-150 mm (5), roll +-2 deg (5),
side-slip +-4 deg (5), 875 runs. "Measurement" noise: uniform, +-0.002 on force and +-0.001 on
moment coefficients, from ``numpy.random.Generator(PCG64(seed)).random`` (a stable stream).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from racesim.aero.fit import INPUT_COLUMNS, OUTPUT_COLUMNS
from racesim.io.atomic import atomic_write_text
from racesim.io.csvio import format_csv

#: Table A2 geometry used by the moments (CoG to axles, moment arm), m.
A, B, M_ARM = 1.325, 1.465, 2.794
F_STALL, R_0 = 0.020, 0.130
SEED = 20240607

FRONT_MM: tuple[float, ...] = (15, 20, 25, 30, 40, 50, 60)
REAR_MM: tuple[float, ...] = (90, 105, 120, 135, 150)
ROLL_DEG: tuple[float, ...] = (-2, -1, 0, 1, 2)
SIDESLIP_DEG: tuple[float, ...] = (-4, -2, 0, 2, 4)

HEADER_COMMENTS: tuple[str, ...] = (
    "SYNTHETIC wind-tunnel data for the NASCAR Cup car: NOT measurements.",
    "The paper (Limebeer et al.) withholds its aero coefficients; these samples come from the",
    "documented analytic model in racesim/aero/synthetic.py (MODEL_NOTES section 9).",
    "Regenerate: python -m racesim.aero.synthetic --out cars/data/nascar_wind_tunnel.csv",
    "Units: ride heights m, angles rad; coefficients dimensionless (racesim/aero/base.py signs).",
)


def true_coefficients(f: np.ndarray, r: np.ndarray, phi: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """The noiseless synthetic map: columns CD_x, CD_y, CD_z, CM_x, CM_y, CM_z (module docstring)."""
    f, r, phi, beta = (np.asarray(v, dtype=float) for v in (f, r, phi, beta))
    x = f / F_STALL
    dr = r - R_0
    slip_loss = 1.0 - 8.0 * beta**2
    cl_f = (0.10 + 0.20 * 2.0 * x / (1.0 + x**2) + 0.8 * dr) * (1.0 - 20.0 * phi**2) * slip_loss
    cl_r = (0.70 + 1.2 * dr - 10.0 * dr**2) * slip_loss
    cl = cl_f + cl_r
    c_d = 0.315 + 0.05 * cl + 1.5 * beta**2 + 2.0 * phi**2 + 0.15 * dr
    c_y = -0.03 - 1.6 * beta * (1.0 + 20.0 * beta**2) - 0.3 * phi
    cm_y = (A * cl_f - B * cl_r) / M_ARM
    y_cp = 0.04 + 2.0 * phi + 0.5 * beta
    cm_x = -y_cp * cl / M_ARM
    cm_z = 0.35 * c_y / M_ARM
    return np.column_stack([-c_d, c_y, -cl, cm_x, cm_y, cm_z])


def design(
    front_mm: Sequence[float] = FRONT_MM,
    rear_mm: Sequence[float] = REAR_MM,
    roll_deg: Sequence[float] = ROLL_DEG,
    sideslip_deg: Sequence[float] = SIDESLIP_DEG,
) -> np.ndarray:
    """The full-grid run list (k x 4) in SI units (m, m, rad, rad)."""
    rows = [
        (fm / 1000.0, rm / 1000.0, math.radians(p), math.radians(b))
        for fm in front_mm
        for rm in rear_mm
        for p in roll_deg
        for b in sideslip_deg
    ]
    return np.array(rows, dtype=float)


def generate(seed: int = SEED, noise: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Inputs (k x 4) and "measured" coefficients (k x 6) of the synthetic tunnel."""
    x = design()
    y = true_coefficients(x[:, 0], x[:, 1], x[:, 2], x[:, 3])
    if noise:
        rng = np.random.Generator(np.random.PCG64(seed))
        amplitude = np.array([0.002, 0.002, 0.002, 0.001, 0.001, 0.001])
        y = y + amplitude * (2.0 * rng.random(y.shape) - 1.0)
    return x, y


def csv_text(seed: int = SEED) -> str:
    """The shipped CSV file's text (deterministic)."""
    x, y = generate(seed)
    return format_csv(INPUT_COLUMNS + OUTPUT_COLUMNS, np.column_stack([x, y]), HEADER_COMMENTS)


def write_csv(path: str | Path, seed: int = SEED) -> Path:
    return atomic_write_text(path, csv_text(seed))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="write the synthetic NASCAR wind-tunnel CSV")
    parser.add_argument("--out", default="cars/data/nascar_wind_tunnel.csv")
    parser.add_argument("--seed", type=int, default=SEED)
    args = parser.parse_args(argv)
    print(f"wrote {write_csv(args.out, args.seed)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
