"""Small analytic circuits for the surface tests."""

from __future__ import annotations

import math

import numpy as np

from racesim.surfaces.camber import VariableCamber
from racesim.surfaces.ribbon import FlatRibbon
from racesim.surfaces.road import CamberParams, RibbonParams


def circle(radius: float = 100.0, bank: float = 0.0, a2: float = 0.0, n: int = 64, cls=None):
    """Anticlockwise level circle (theta = -s/R), constant bank (phi = -bank) and constant a2."""
    L = 2 * math.pi * radius
    s = np.arange(n) * (L / n)
    common = dict(
        length=L,
        s=tuple(s),
        theta=tuple(-s / radius),
        mu=tuple(np.zeros(n)),
        phi=tuple(np.full(n, -bank)),
        half_width_left=tuple(np.full(n, 5.0)),
        half_width_right=tuple(np.full(n, 5.0)),
        turns=-1.0,
    )
    if a2 == 0.0 and cls is None:
        return FlatRibbon(RibbonParams(**common))
    z = tuple(np.zeros(n))
    return VariableCamber(CamberParams(**common, a2=tuple(np.full(n, a2)), a3=z, a4=z))
