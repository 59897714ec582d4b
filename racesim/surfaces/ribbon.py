"""Flat ribbon: the legacy 3D road ``m(s, n) = 0`` (Section 3.3, refs [18, 20, 21])."""

from __future__ import annotations

from racesim.surfaces.road import RibbonParams, RoadSurface


class FlatRibbon(RoadSurface):
    """A ruled surface swept by the Darboux ``n`` axis along the centre line: ``x_P = x_C + n n``.

    Its local data carry ``a_j = 0``, so the car model and the OCP see the same ``q`` layout as
    for :class:`~racesim.surfaces.camber.VariableCamber`.
    """

    key = "flat_ribbon"
    Params = RibbonParams
