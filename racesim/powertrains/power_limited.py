"""Power-limited rear drive with a stiff differential and a fixed brake balance (paper Section 5).

Constraints (scaled to order one by their nominal values):

- engine power ``P_max - u (F_rrx + F_rlx) >= 0`` (W);
- differential ``0 = (T_rr - T_rl) + K_diff (omega_rr - omega_rl)`` (N m);
- brake balance (55) ``0 = B_bal min(T_fr + T_fl, 0) - (1 - B_bal) min(T_rr + T_rl, 0)``
  with a smooth minimum (read literally, the front carries ``1 - B_bal`` of the braking
  torque, MODEL_NOTES §3). The smooth minimum is :func:`soft_negative_part`, which is
  **exactly zero for T >= 0**, C2, and ``T + eps/2`` for ``T <= -eps``. The symmetric
  ``smooth_min(T, 0, eps)`` does not work here: it is ``-eps/2`` for free-rolling front wheels
  (``T_f = 0``, the most they can do under ``T_f <= 0``), and the equality then forces
  ``min(T_r, 0) ~ -0.4 eps``, i.e. a rear torque below about ``0.2 eps``: no traction at all;
- front wheels brake only: ``T_fr <= 0``, ``T_fl <= 0``.

Wheel quantities (MODEL_NOTES §3, wheel inertia neglected): torque ``T_ij = F_ijx R_ij`` and
spin ``omega_ij = (1 + kappa_ij) v_x,ij / R_ij``; :meth:`PowerLimited.wheel_quantities` builds the
mapping :meth:`PowerLimited.constraints` takes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import attrs
import casadi as ca

from racesim.chassis import CORNERS
from racesim.core.component import PathConstraint
from racesim.core.params import quantity
from racesim.powertrains.base import Powertrain


def soft_negative_part(t: Any, eps: Any) -> Any:
    """C2 smooth ``min(t, 0)``: 0 for ``t >= 0``, ``t + eps/2`` for ``t <= -eps``, a quartic between.

    With ``s = -t / eps`` on ``[0, 1]``: ``-eps (s^3 - s^4 / 2)``, whose derivative is the smoothstep
    ``-(3 s^2 - 2 s^3)`` (so the value, slope and curvature all match at both ends).
    """
    s = -t / eps
    blend = -eps * (s * s * s - 0.5 * s * s * s * s)
    return ca.if_else(t >= 0, 0.0, ca.if_else(t <= -eps, t + 0.5 * eps, blend))


#: torque (N m) that scales the brake-balance row in the NLP (over the default band: the band is a car
#: parameter, symbolic here), as the other torque rows are scaled (1e3 N m there): scaled by its +-5 N m band, the row weighed 200 times more than its neighbours and
#: IPOPT's steps in heavy braking overshot it (road-course cold starts then oscillated at a primal
#: infeasibility of 1e-2 to 3e1 for hundreds of iterations)
BALANCE_NOMINAL_TORQUE = 1e3


@attrs.frozen
class PowerLimitedParams:
    p_max: float = quantity("W", "maximum engine power P_max", default=410.135e3, lower=0.0, lower_open=True)
    brake_balance: float = quantity("-", "brake balance B_bal (55)", default=0.45, lower=0.0, upper=1.0)
    k_diff: float = quantity("N m s", "differential stiffness K_diff", default=2.5e4, lower=0.0)
    brake_balance_tolerance: float = quantity(
        "N m",
        "half-width of the band around (55): the equality is imposed as |residual| <= this, because the "
        "residual is identically zero (no gradient) whenever nobody brakes, which an equality constraint "
        "cannot have (it breaks the NLP's constraint qualification)",
        default=5.0,
        lower=0.0,
        lower_open=True,
    )
    smooth_torque: float = quantity(
        "N m", "smoothing width eps of min(., 0) in (55)", default=1.0, lower=0.0, lower_open=True
    )


class PowerLimited(Powertrain):
    """The paper's powertrain; registry key ``power_limited``."""

    key = "power_limited"
    Params = PowerLimitedParams

    def engine_power(self, speed: Any, fx_rr: Any, fx_rl: Any) -> Any:
        """Power delivered at the rear contact patches ``u (F_rrx + F_rlx)``, W."""
        return speed * (fx_rr + fx_rl)

    @staticmethod
    def wheel_torques(fx: Sequence[Any], radii: Sequence[Any]) -> list[Any]:
        """``T_ij = F_ijx R_ij`` (N m), corners fr, fl, rr, rl."""
        return [fx[i] * radii[i] for i in range(4)]

    @staticmethod
    def wheel_spins(kappa: Sequence[Any], vx: Sequence[Any], radii: Sequence[Any]) -> list[Any]:
        """``omega_ij = (1 + kappa_ij) v_x,ij / R_ij`` (rad/s) from slip ratio and wheel-frame speed."""
        return [(1 + kappa[i]) * vx[i] / radii[i] for i in range(4)]

    def wheel_quantities(
        self, speed: Any, fx: Sequence[Any], kappa: Sequence[Any], vx: Sequence[Any], radii: Sequence[Any]
    ) -> dict[str, Any]:
        """The ``wheels`` mapping of :meth:`constraints` (``speed``, ``fx_*``, ``torque_*``, ``omega_*``)."""
        torques = self.wheel_torques(fx, radii)
        spins = self.wheel_spins(kappa, vx, radii)
        out: dict[str, Any] = {"speed": speed}
        for i, c in enumerate(CORNERS):
            out[f"fx_{c}"] = fx[i]
            out[f"torque_{c}"] = torques[i]
            out[f"omega_{c}"] = spins[i]
        return out

    def constraints(self, wheels: Any) -> list[PathConstraint]:
        """``wheels``: mapping with ``speed`` and per-corner ``fx_*``, ``torque_*``, ``omega_*``."""
        p = self.params
        w = wheels
        t_front = w["torque_fr"] + w["torque_fl"]
        t_rear = w["torque_rr"] + w["torque_rl"]
        eps = p.smooth_torque
        return [
            PathConstraint(
                "power", p.p_max - self.engine_power(w["speed"], w["fx_rr"], w["fx_rl"]), 0.0, float("inf"), 1e5
            ),
            PathConstraint(
                "differential",
                (w["torque_rr"] - w["torque_rl"]) + p.k_diff * (w["omega_rr"] - w["omega_rl"]),
                0.0,
                0.0,
                1e3,
            ),
            PathConstraint(
                "brake_balance",
                (
                    p.brake_balance * soft_negative_part(t_front, eps)
                    - (1 - p.brake_balance) * soft_negative_part(t_rear, eps)
                )
                / p.brake_balance_tolerance,
                -1.0,
                1.0,
                BALANCE_NOMINAL_TORQUE / attrs.fields(PowerLimitedParams).brake_balance_tolerance.default,
            ),
            PathConstraint("front_right_brake_only", w["torque_fr"], -float("inf"), 0.0, 1e3),
            PathConstraint("front_left_brake_only", w["torque_fl"], -float("inf"), 0.0, 1e3),
        ]
