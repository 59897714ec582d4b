"""Tests of the example plug-in (run by racesim's own suite too)."""

import math

from racesim_brush_tyre.brush import BrushParams, BrushTyre


def test_full_sliding_gives_mu_times_load():
    tyre = BrushTyre(BrushParams(mu=1.2, stiffness=1.5e5))
    f = tyre.forces(0.0, math.radians(30), -5000.0)
    assert abs(float(f.fy) - 1.2 * 5000.0) < 1e-6


def test_small_slip_stiffness_is_C():
    tyre = BrushTyre(BrushParams(mu=1.0, stiffness=1.2e5))
    alpha = 1e-5
    fy = float(tyre.forces(0.0, alpha, -4000.0).fy)
    assert abs(fy / math.tan(alpha) - 1.2e5) / 1.2e5 < 1e-3
