"""Power-limited rear drive with a stiff differential and a fixed brake balance (paper Section 5).

Constraints (scaled to order one by their nominal values):

- engine power ``P_max - u (F_rrx + F_rlx) >= 0`` (W);
- differential ``0 = (T_rr - T_rl) + K_diff (omega_rr - omega_rl)`` (N m);
- brake balance (55) ``0 = B_bal min(T_fr + T_fl, 0) - (1 - B_bal) min(T_rr + T_rl, 0)``
  with a smooth minimum (read literally, the front carries ``1 - B_bal`` of the braking
  torque, MODEL_NOTES §3);
- front wheels brake only: ``T_fr <= 0``, ``T_fl <= 0``.
"""

from __future__ import annotations

from typing import Any

import attrs

from racesim.params import quantity
from racesim.powertrains.base import PathConstraint, Powertrain
from racesim.smooth import smooth_min


@attrs.frozen
class PowerLimitedParams:
    p_max: float = quantity("W", "maximum engine power P_max", default=410.135e3, lower=0.0, lower_open=True)
    brake_balance: float = quantity("-", "brake balance B_bal (55)", default=0.45, lower=0.0, upper=1.0)
    k_diff: float = quantity("N m s", "differential stiffness K_diff", default=2.5e4, lower=0.0)
    smooth_torque: float = quantity("N m", "smoothing of min(., 0) in (55)", default=1.0, lower=0.0, lower_open=True)


class PowerLimited(Powertrain):
    """The paper's powertrain; registry key ``power_limited``."""

    key = "power_limited"
    Params = PowerLimitedParams

    def engine_power(self, speed: Any, fx_rr: Any, fx_rl: Any) -> Any:
        """Power delivered at the rear contact patches ``u (F_rrx + F_rlx)``, W."""
        return speed * (fx_rr + fx_rl)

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
                p.brake_balance * smooth_min(t_front, 0.0, eps) - (1 - p.brake_balance) * smooth_min(t_rear, 0.0, eps),
                0.0,
                0.0,
                1e3,
            ),
            PathConstraint("front_right_brake_only", w["torque_fr"], -float("inf"), 0.0, 1e3),
            PathConstraint("front_left_brake_only", w["torque_fl"], -float("inf"), 0.0, 1e3),
        ]
