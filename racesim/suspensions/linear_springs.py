"""Four linear corner springs with preloads on a rigid chassis (paper Appendices 4–5).

Symbols: ``k_ij`` wheel rate (N/m), ``X_ij`` corner travel (m), ``p_ij`` preload (m),
``F_ij`` load magnitude (N); corner order fr, fl, rr, rl.

Static set-up (Appendix 5, typos fixed per MODEL_NOTES §5: in (A29) the last entry is
``b k_rl``; in (A26) ``+Mg`` is ``+cMg``): with ``F_ij = M_ij g`` and ``M`` the driver-less
mass, the CoG offsets are (A37)/(A38)::

    d = (w_f (F_fr - F_fl) + w_r (F_rr - F_rl)) / (M g)
    c = (a (F_fr + F_fl) - b (F_rr + F_rl)) / (M g)

then ``X = A11^{-1} L`` (A40) and ``p = A2^{-1} F - X`` (A41).

The default rates are those the Appendix 5 numbers imply (MODEL_NOTES §5). With them the
static solve gives ``c = -0.000254, d = -0.010505`` m, ``X`` within 1.9e-4 and ``p`` within
2.7e-4 of the paper's printed values, element by element: the paper's own rates are not
printed, and even the rates its ``F = k (X + p)`` implies exactly leave 2.9e-4 on ``p``.

Chassis posture (Appendix 4; :meth:`LinearSprings.posture`). Decision: the Table A2 heights
``z`` of the points P1-P7 are their heights above the road in the **static garage state** of
the set-up (corner travel ``X_static`` from (A40)). On the road the corner travels change by
``dX = X - X_static`` (positive: the chassis corner moves down). The rigid chassis plane
``w(x, y) = heave - pitch x + roll y`` is the least-squares plane through the four corner
points ``(x_ij, y_ij, dX_ij)`` (fr ``(a, w_f)``, fl ``(a, -w_f)``, rr ``(-b, w_r)``, rl
``(-b, -w_r)``). Because the corners lie on two axle lines symmetric in ``y`` it has the closed
form::

    pitch = ((dX_rr + dX_rl)/2 - (dX_fr + dX_fl)/2) / (a + b)                    # (A15)
    roll  = (w_f (dX_fr - dX_fl) + w_r (dX_rr - dX_rl)) / (2 (w_f^2 + w_r^2))     # (A14)
    heave = (b (dX_fr + dX_fl)/2 + a (dX_rr + dX_rl)/2) / (a + b)                 # (A16)

When the fourth equation (A13) holds the plane passes through all four corners exactly and
``roll`` equals both sides of (A14); ``heave`` is the plane's value under the mass centre,
which is (A16) when ``a = b``. Point heights (small angles): ``h_i = z_i - heave + pitch x_i
- roll y_i``; front ride height ``h_5`` (P5, the splitter), rear ride height ``(h_3 + h_4)/2``.
Roll (right side down positive), pitch (nose up positive) and heave (down positive) are
relative to the static garage state, so they vanish there. All of it is CasADi-symbolic in the
loads.

Bump stops (optional, off by default): beyond ``X_b = X_static + gap`` a corner stiffens from
``k`` to ``k + k_b``. Written as travel from load, with ``X_lin = |F|/k - p`` and
``r = k_b / (k + k_b)``: ``X = X_lin - r smax(X_lin - X_b, 0)`` where ``smax`` is
:func:`racesim.core.smooth.smooth_max` with width ``bump_smooth`` (the exact inverse of the
piecewise-linear spring when the width is zero). ``k_b = 0`` gives the linear spring exactly.
The static set-up assumes the stops are clear (``gap > 0``); the smoothing then moves the
static travel by at most ``r bump_smooth^2 / (4 gap)``.
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca

from racesim.core.params import quantity
from racesim.core.smooth import smooth_max
from racesim.suspensions.base import Posture, StaticSetup, Suspension


@attrs.frozen
class LinearSpringsParams:
    """Wheel rates of the four corners."""

    k_fr: float = quantity("N/m", "front-right wheel rate k_fr", default=281.63e3, lower=0.0, lower_open=True)
    k_fl: float = quantity("N/m", "front-left wheel rate k_fl", default=131.94e3, lower=0.0, lower_open=True)
    k_rr: float = quantity("N/m", "rear-right wheel rate k_rr", default=199.97e3, lower=0.0, lower_open=True)
    k_rl: float = quantity("N/m", "rear-left wheel rate k_rl", default=50.75e3, lower=0.0, lower_open=True)
    bump_rate_front: float = quantity(
        "N/m", "extra wheel rate k_b of the front bump stops (0: no bump stops)", default=0.0, lower=0.0
    )
    bump_rate_rear: float = quantity(
        "N/m", "extra wheel rate k_b of the rear bump stops (0: no bump stops)", default=0.0, lower=0.0
    )
    bump_gap_front: float = quantity(
        "m", "front corner travel beyond the static travel before the bump stop engages", default=0.03, lower=0.0,
        lower_open=True,
    )  # fmt: skip
    bump_gap_rear: float = quantity(
        "m", "rear corner travel beyond the static travel before the bump stop engages", default=0.03, lower=0.0,
        lower_open=True,
    )  # fmt: skip
    bump_smooth: float = quantity(
        "m", "smoothing width of the bump-stop engagement", default=1e-3, lower=0.0, lower_open=True
    )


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
        F = [m * g for m in chassis.corner_masses]
        M = chassis.setup_mass
        a, b, w_f, w_r = chassis.a, chassis.b, chassis.w_f, chassis.w_r
        c, d = chassis.setup_offsets()  # (A38), (A37)
        A11 = ca.vertcat(  # (A29), last entry b k_rl
            ca.horzcat(-w_r, w_r, w_f, -w_f),
            ca.horzcat(k[0], k[1], k[2], k[3]),
            ca.horzcat(k[0] * w_f, -k[1] * w_f, k[2] * w_r, -k[3] * w_r),
            ca.horzcat(-a * k[0], -a * k[1], b * k[2], b * k[3]),
        )
        L = ca.vertcat(0, M * g, d * M * g, -c * M * g)  # (A28)
        # Rows 2-4 are O(k), row 1 O(1): scale them alike so the solve keeps (A13) to round-off.
        k_ref = (k[0] + k[1] + k[2] + k[3]) / 4
        S = ca.diag(ca.vertcat(1, 1 / k_ref, 1 / k_ref, 1 / k_ref))
        X = ca.solve(ca.mtimes(S, A11), ca.mtimes(S, L))  # (A40)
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

    def static_travel(self, chassis: Any) -> list[Any]:
        """Static garage travel ``X_static`` (A40), m (fr, fl, rr, rl)."""
        _, _, X, _ = self._static(chassis)
        return [X[i] for i in range(4)]

    def travel(self, fz: Any, chassis: Any) -> list[Any]:
        """Corner travel ``X_ij = |F_ij|/k_ij - p_ij`` (m) for signed loads ``fz`` (fr, fl, rr, rl),
        less the bump-stop share beyond ``X_b`` when bump stops are fitted (module docstring)."""
        p = self.params
        k = self.rates()
        _, _, X_static, pre = self._static(chassis)
        k_b = (p.bump_rate_front, p.bump_rate_front, p.bump_rate_rear, p.bump_rate_rear)
        gap = (p.bump_gap_front, p.bump_gap_front, p.bump_gap_rear, p.bump_gap_rear)
        out = []
        for i in range(4):
            x_lin = -fz[i] / k[i] - pre[i]  # (A17)-(A20) solved for X
            share = k_b[i] / (k[i] + k_b[i])
            out.append(x_lin - share * smooth_max(x_lin - (X_static[i] + gap[i]), 0.0, p.bump_smooth))
        return out

    def fourth_equation(self, fz: Any, chassis: Any) -> Any:
        """(A13)/(A14) as ``w_r (X_fr - X_fl) - w_f (X_rr - X_rl)`` (m^2); zero when co-planar."""
        X = self.travel(fz, chassis)
        return chassis.w_r * (X[0] - X[1]) - chassis.w_f * (X[2] - X[3])

    def chassis_plane(self, fz: Any, chassis: Any) -> tuple[Any, Any, Any]:
        """Least-squares chassis plane through the corner travels from static: ``(heave, pitch, roll)``."""
        X = self.travel(fz, chassis)
        Xs = self.static_travel(chassis)
        dX = [X[i] - Xs[i] for i in range(4)]
        a, b, w_f, w_r = chassis.a, chassis.b, chassis.w_f, chassis.w_r
        front = 0.5 * (dX[0] + dX[1])
        rear = 0.5 * (dX[2] + dX[3])
        pitch = (rear - front) / (a + b)  # (A15)
        roll = (w_f * (dX[0] - dX[1]) + w_r * (dX[2] - dX[3])) / (2 * (w_f * w_f + w_r * w_r))  # (A14)
        heave = (b * front + a * rear) / (a + b)  # (A16), exact for a != b
        return heave, pitch, roll

    def point_heights(self, fz: Any, chassis: Any) -> list[Any]:
        """Heights above the road of the chassis points P1-P7 (m): ``z_i - heave + pitch x_i - roll y_i``."""
        heave, pitch, roll = self.chassis_plane(fz, chassis)
        points = (chassis.p1, chassis.p2, chassis.p3, chassis.p4, chassis.p5, chassis.p6, chassis.p7)
        return [pt[2] - heave + pitch * pt[0] - roll * pt[1] for pt in points]

    def posture(self, fz: Any, chassis: Any) -> Posture:
        """Front ride height (P5), rear ride height (mean of P3, P4), roll, pitch, heave from the loads."""
        heave, pitch, roll = self.chassis_plane(fz, chassis)
        h = self.point_heights(fz, chassis)
        return Posture(
            front_ride_height=h[4], rear_ride_height=0.5 * (h[2] + h[3]), roll=roll, pitch=pitch, heave=heave
        )

    def static_loads(self, chassis: Any) -> list[float]:
        """Signed garage loads ``-M_ij g`` (N) of the set-up corner masses (fr, fl, rr, rl)."""
        return [-m * chassis.g for m in chassis.corner_masses]
