"""Path-following driver: preview steering on a reference line ``n_ref(s)`` plus speed tracking.

Steering (preview distance ``L_p = max(T_p u, L_min)``, aim point ``s_p = s + L_p``):

* course error to the aim point ``e = atan((n_ref(s_p) - n) / L_p) - (chi + beta)``, ``beta = atan(v/u)``;
* wanted yaw rate ``r* = Omega_z(s_p) s_dot + 2 u sin(e) / L_p`` (follow the road's curvature,
  eqs. 15/23, plus pure pursuit toward the line);
* ``delta = (a + b) / u * (r* + K_r (r* - omega_z))`` (kinematic steer plus a yaw-rate correction
  for under/oversteer).

Speed: ``a* = K_v (v_ref(s) - u) + u dv_ref/ds``; the longitudinal tyre force needed is
``F* = M (a* - v omega_z) - G_x - F_ax + (F_fry + F_fly) sin(delta)`` (eq. 47 solved for the tyres),
turned into pedals by inverting the actuator's map: ``throttle = F* u / P_max``,
``brake = -F* / F_b,max``.

Written with CasADi functions only (``symbolic = True``): compiled into the simulator's step.
YAML: ``driver: {model: path_following, speed: 45, speed_profile: v.csv, line: n.csv, ...}``;
``speed_profile`` a CSV with columns ``s, v`` (m, m/s), ``line`` a CSV with ``s, n`` (m).
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.core import params as _params
from racesim.core.errors import ConfigError
from racesim.core.params import quantity
from racesim.drivers.base import Driver
from racesim.drivers.lookup import PeriodicTable
from racesim.io.csvio import read_csv
from racesim.io.loading import resolve_reference


@attrs.frozen
class PathFollowingParams:
    speed: float = quantity("m/s", "constant reference speed (when no speed_profile is given)", default=40.0, lower=1.0)
    preview_time: float = quantity("s", "preview time T_p", default=0.5, lower=0.0)
    preview_min: float = quantity("m", "shortest preview distance L_min", default=12.0, lower=0.5)
    yaw_gain: float = quantity("-", "yaw-rate correction gain K_r", default=1.0, lower=0.0)
    speed_gain: float = quantity("1/s", "speed error gain K_v", default=1.5, lower=0.0)


class PathFollowing(Driver):
    """Preview steering on ``n_ref(s)`` and speed tracking of ``v_ref(s)``; registry key ``path_following``."""

    key = "path_following"
    Params = PathFollowingParams
    longitudinal = "pedals"
    symbolic = True

    def __init__(
        self,
        params: Any = None,
        *,
        speed_profile: tuple[Any, Any] | None = None,
        line: tuple[Any, Any] | None = None,
    ) -> None:
        super().__init__(params)
        self.speed_profile = speed_profile
        self.line = line

    @classmethod
    def from_mapping(cls, data: Any, *, file: str | None = None, key: str = "", ignore: tuple[str, ...] = ("model",)):
        data = dict(data)
        extra = {}
        for name, cols in (("speed_profile", ("s", "v")), ("line", ("s", "n"))):
            if name in data:
                ref = data.pop(name)
                k = f"{key}.{name}" if key else name
                if not isinstance(ref, str):
                    raise ConfigError("wrong type", file=file, key=k, expected="a CSV file path", found=ref)
                table = read_csv(resolve_reference(ref, file, k), required=cols)
                extra[name] = (table.column(cols[0]), table.column(cols[1]))
        return cls(_params.from_mapping(cls.Params, data, file=file, key=key, ignore=ignore), **extra)

    def reset(self, model: Any, surface: Any) -> None:
        L = float(surface.length)
        self.model, self.surface = model, surface
        if self.speed_profile is None:
            self._v = PeriodicTable([0.0, L / 2], [self.params.speed] * 2, L, "v_ref")
        else:
            self._v = PeriodicTable(*self.speed_profile, L, "v_ref")
        self._dv = self._v.derivative("dv_ref")
        line = self.line if self.line is not None else ([0.0, L / 2], [0.0, 0.0])
        self._n = PeriodicTable(*line, L, "n_ref")
        self._oz = model.local_names.index("Omega_z")
        ch = model.car.chassis
        self._wheelbase = ch.a + ch.b
        self._mass = ch.mass
        self._p_max = model.car.powertrain.params.p_max
        self._brake_force = float(getattr(getattr(self, "actuator", None), "brake_force", 30000.0))

    def reference_speed(self, s: Any) -> Any:
        return self._v(s)

    def targets(self, t: Any, state: dict[str, Any], outputs: dict[str, Any]) -> dict[str, Any]:
        p = self.params
        s, u, v, n, chi = (state[k] for k in ("s", "u", "v", "n", "chi"))
        wz, delta = state["omega_z"], state["delta"]
        lp = ca.fmax(p.preview_time * u, p.preview_min)
        sp = s + lp
        q_p = (
            self.surface.local_data(sp)
            if not isinstance(sp, (float, int))
            else np.asarray(self.surface.local_data(float(sp))).ravel()
        )
        beta = ca.atan(v / u)
        e = ca.atan((self._n(sp) - n) / lp) - (chi + beta)
        r_star = q_p[self._oz] * outputs["s_dot"] + 2 * u * ca.sin(e) / lp
        steer = self._wheelbase / u * (r_star + p.yaw_gain * (r_star - wz))
        a_star = p.speed_gain * (self._v(s) - u) + u * self._dv(s)
        f_star = (
            self._mass * (a_star - v * wz)
            - outputs["G_x"]
            - outputs["aero_fx"]
            + (outputs["fy_fr"] + outputs["fy_fl"]) * ca.sin(delta)
        )
        throttle = ca.fmax(f_star, 0) * u / self._p_max
        brake = ca.fmax(-f_star, 0) / self._brake_force
        return {"steer": steer, "throttle": throttle, "brake": brake}
