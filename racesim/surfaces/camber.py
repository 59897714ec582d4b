"""Variable lateral camber: ``m(s, n) = a2(s) n^2 + a3(s) n^3 + a4(s) n^4`` (eq. 40, ref [19])."""

from __future__ import annotations

from racesim.surfaces.road import CamberParams, RoadSurface


class VariableCamber(RoadSurface):
    """Road whose cross-section departs from the Darboux tangent plane by ``m(s, n)`` along ``m``.

    ``a_0 = a_1 = 0`` keeps the surface on, and tangent to, the tangent plane along the centre
    line (Section 3.3). ``m`` points down (see :mod:`racesim.surfaces.base`), so ``m < 0`` lifts the
    road: a cross-section that curves up toward the outside has ``d_nn m < 0`` there.
    """

    key = "variable_camber"
    Params = CamberParams
