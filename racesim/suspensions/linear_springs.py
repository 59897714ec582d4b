"""Four linear corner springs with preloads on a rigid chassis (paper Appendices 4–5).

Symbols: ``k_ij`` wheel rate (N/m), ``X_ij`` corner travel (m), ``p_ij`` preload (m),
``F_ij`` load magnitude (N); corner order fr, fl, rr, rl.

Static set-up (Appendix 5, typos fixed per MODEL_NOTES §5: in (A29) the last entry is
``b k_rl``; in (A26) ``+Mg`` is ``+cMg``): with ``F_ij = M_ij g`` and ``M`` the driver-less
mass, the CoG offsets are (A37)/(A38)::

    d = (w_f (F_fr - F_fl) + w_r (F_rr - F_rl)) / (M g)
    c = (a (F_fr + F_fl) - b (F_rr + F_rl)) / (M g)

then ``X = A11^{-1} L`` (A40) and ``p = A2^{-1} F - X`` (A41).

The default rates are those the Appendix 5 numbers imply (MODEL_NOTES §5).
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca

from racesim.params import quantity
from racesim.suspensions.base import StaticSetup, Suspension


@attrs.frozen
class LinearSpringsParams:
    """Wheel rates of the four corners."""

    k_fr: float = quantity("N/m", "front-right wheel rate k_fr", default=281.63e3, lower=0.0, lower_open=True)
    k_fl: float = quantity("N/m", "front-left wheel rate k_fl", default=131.94e3, lower=0.0, lower_open=True)
    k_rr: float = quantity("N/m", "rear-right wheel rate k_rr", default=199.97e3, lower=0.0, lower_open=True)
    k_rl: float = quantity("N/m", "rear-left wheel rate k_rl", default=50.75e3, lower=0.0, lower_open=True)


class LinearSprings(Suspension):
    """The paper's suspension; registry key ``linear_springs``."""

    key = "linear_springs"
    Params = LinearSpringsParams

    def rates(self) -> tuple[Any, Any, Any, Any]:
        p = self.params
        return (p.k_fr, p.k_fl, p.k_rr, p.k_rl)

    def _static(self, chassis: Any) -> tuple[Any, Any, Any, Any]:
        k = self.rates()
        g = chassis.g
        masses = (chassis.corner_mass_fr, chassis.corner_mass_fl, chassis.corner_mass_rr, chassis.corner_mass_rl)
        F = [m * g for m in masses]
        M = masses[0] + masses[1] + masses[2] + masses[3]
        a, b, w_f, w_r = chassis.a, chassis.b, chassis.w_f, chassis.w_r
        d = (w_f * (F[0] - F[1]) + w_r * (F[2] - F[3])) / (M * g)  # (A37)
        c = (a * (F[0] + F[1]) - b * (F[2] + F[3])) / (M * g)  # (A38)
        A11 = ca.vertcat(  # (A29), last entry b k_rl
            ca.horzcat(-w_r, w_r, w_f, -w_f),
            ca.horzcat(k[0], k[1], k[2], k[3]),
            ca.horzcat(k[0] * w_f, -k[1] * w_f, k[2] * w_r, -k[3] * w_r),
            ca.horzcat(-a * k[0], -a * k[1], b * k[2], b * k[3]),
        )
        L = ca.vertcat(0, M * g, d * M * g, -c * M * g)  # (A28)
        X = ca.solve(A11, L)  # (A40)
        p = ca.vertcat(*[F[i] / k[i] for i in range(4)]) - X  # (A41)
        return c, d, X, p

    def static_setup(self, chassis: Any) -> StaticSetup:
        c, d, X, p = self._static(chassis)
        Xf = [float(v) for v in ca.DM(X).full().ravel()]
        pf = [float(v) for v in ca.DM(p).full().ravel()]
        return StaticSetup(c=float(c), d=float(d), X=tuple(Xf), p=tuple(pf))

    def preloads(self, chassis: Any) -> list[Any]:
        """Preloads ``p`` (m), symbolic when the parameters are."""
        _, _, _, p = self._static(chassis)
        return [p[i] for i in range(4)]

    def travel(self, fz: Any, chassis: Any) -> list[Any]:
        """Corner travel ``X_ij = |F_ij|/k_ij - p_ij`` (m) for signed loads ``fz`` (fr, fl, rr, rl)."""
        k = self.rates()
        p = self.preloads(chassis)
        return [-fz[i] / k[i] - p[i] for i in range(4)]

    def fourth_equation(self, fz: Any, chassis: Any) -> Any:
        """(A13)/(A14) as ``w_r (X_fr - X_fl) - w_f (X_rr - X_rl)`` (m^2); zero when co-planar."""
        X = self.travel(fz, chassis)
        return chassis.w_r * (X[0] - X[1]) - chassis.w_f * (X[2] - X[3])

    def posture(self, fz: Any, chassis: Any) -> Any:
        raise NotImplementedError("chassis posture lands with issue [D]")
