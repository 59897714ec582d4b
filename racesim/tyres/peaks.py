"""Where a tyre's pure-slip forces peak: the slip angle ``alpha*`` and slip ratio ``kappa*`` of the
largest lateral and longitudinal force at a given load, for any Tyre component.

Found numerically (so they hold for the paper's tyre and any plug-in alike) on a grid of slips:
``ALPHA_GRID`` (0.002 rad steps up to 0.6 rad) and ``KAPPA_GRID`` (0.001 steps up to 0.5), at
``load_points`` loads spanning the requested ones and interpolated between them. Loads ``fz`` are
signed as everywhere in racesim (negative in contact, N).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

#: slip-angle grid (rad) on which the pure-slip lateral-force peak is looked for
ALPHA_GRID = np.arange(0.002, 0.6 + 1e-9, 0.002)
#: slip-ratio grid (-) on which the pure-slip longitudinal-force peak is looked for
KAPPA_GRID = np.arange(0.001, 0.5 + 1e-9, 0.001)


def _peaks(force: ca.Function, grid: np.ndarray, fz: np.ndarray, load_points: int) -> tuple[np.ndarray, np.ndarray]:
    fz = np.asarray(fz, dtype=float).reshape(-1)
    loads = np.linspace(fz.min(), fz.max(), load_points) if fz.size else fz
    n, m = grid.size, loads.size
    peaks = []
    for sign in (1.0, -1.0):
        values = np.asarray(force.map(n * m)(np.repeat(sign * grid, m), np.tile(loads, n)))
        peak = grid[np.argmax(np.abs(values).reshape(n, m), axis=0)]
        peaks.append(np.interp(fz, loads, peak))
    return peaks[0], peaks[1]


def peak_slip_angles(tyre: Any, fz: np.ndarray, load_points: int = 33) -> tuple[np.ndarray, np.ndarray]:
    """``alpha*`` (rad, > 0) for positive and for negative slip angles at each signed load ``fz`` (N)."""
    a, f = ca.SX.sym("alpha"), ca.SX.sym("fz")
    return _peaks(ca.Function("fy", [a, f], [tyre.forces(0.0, a, f).fy]), ALPHA_GRID, fz, load_points)


def peak_slip_ratios(tyre: Any, fz: np.ndarray, load_points: int = 33) -> tuple[np.ndarray, np.ndarray]:
    """``kappa*`` (-, > 0) for driving (positive) and braking (negative) slip at each signed load ``fz`` (N)."""
    k, f = ca.SX.sym("kappa"), ca.SX.sym("fz")
    return _peaks(ca.Function("fx", [k, f], [tyre.forces(k, 0.0, f).fx]), KAPPA_GRID, fz, load_points)
