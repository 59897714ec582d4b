"""Actuator layer: driver targets -> the model's controls (steer acceleration, slip rates, eq. 53).

A driver asks for a steer angle and either pedals (``throttle``, ``brake`` in [0, 1]) or
longitudinal slips directly. Trackers turn those targets into ``delta_acc`` and ``kappa_rate_*``:

* steering, second order: ``delta_acc = a_ff + w_n^2 (delta_ref - delta) + 2 zeta w_n (r_ff - delta_rate)``;
* slips, first order: ``kappa_rate = k_ff + (kappa_ref - kappa) / tau``, rates clipped to the layout bounds.

``r_ff`` (``steer_rate``, rad/s), ``a_ff`` (``steer_acc``, rad/s^2) and ``k_ff`` (``kappa_rate_ij``,
1/s, slips mode) are optional **feed-forward** targets (zero when a driver gives none): a driver that
knows how its references move (Replay: the recorded ``delta_rate``, ``delta_acc``, ``kappa_rate_*``)
tracks them without the trackers' lag. In slips mode the slip targets are clipped to the model's
state bounds (``racesim.model.layout``: front ``[-0.3, 0]``, rear ``[-0.3, 0.3]``), the same box as
the optimal-control problem's; ``slip_limit`` bounds the pedal map's targets.

Pedals become wheel force targets through the powertrain (Section 5, MODEL_NOTES §3):
``F_rear,drive = throttle P_max / u`` (so the power limit ``u (F_rrx + F_rlx) <= P_max`` holds when
the force is tracked); braking torque ``T_b = brake F_b,max R`` is split by the brake balance (55),
``T_front = (1 - B_bal) T_b``, ``T_rear = B_bal T_b``, equal torque left and right at the front.
Slip references come from one Newton step on the tyre forces with the load-dependent slip
stiffness ``C = dF_x/dkappa (kappa = 0, alpha = 0, F_z)``:

* front wheels (brake only): ``kappa_ref = kappa + (F_target - F_x) / C``, clipped to ``[-kappa_lim, 0]``;
* rear axle, two equations in ``kappa_rr, kappa_rl``: the force sum ``F_rrx + F_rlx = F_rear`` and
  the differential ``(T_rr - T_rl) + K_diff (omega_rr - omega_rl) = 0`` linearised
  (``dT/dkappa = R C``, ``domega/dkappa = v_x / R``), clipped to ``[-kappa_lim, kappa_lim]``.

So the differential and the brake balance hold up to the slip tracker's lag ``tau`` and the
linearisation (they are the targets of every step, not constraints); the simulator records both
residuals (``differential``, ``brake_balance`` from the model's path constraints) to show it.

Symbols: ``w_n`` (rad/s), ``zeta`` (-), ``tau`` (s), ``kappa_lim`` (-), ``F_b,max`` (N), ``R`` wheel radius (m).
"""

from __future__ import annotations

import math
from typing import Any

import attrs
import casadi as ca

from racesim.chassis import CORNERS
from racesim.core.params import quantity

PEDALS = ("steer", "throttle", "brake")
SLIPS = ("steer", *(f"kappa_{c}" for c in CORNERS))
#: optional feed-forward targets (zero when the driver returns none), per mode
FEEDFORWARD = {
    "pedals": ("steer_rate", "steer_acc"),
    "slips": ("steer_rate", "steer_acc", *(f"kappa_rate_{c}" for c in CORNERS)),
}


@attrs.frozen
class ActuatorParams:
    steer_frequency: float = quantity("Hz", "natural frequency of the steering tracker", default=6.0, lower=0.1)
    steer_damping: float = quantity("-", "damping ratio of the steering tracker", default=0.9, lower=0.1)
    steer_limit: float = quantity("rad", "largest steer angle target", default=0.3, lower=0.0, angle=True)
    slip_time: float = quantity("s", "time constant of the slip trackers", default=0.02, lower=1e-4)
    slip_limit: float = quantity("-", "largest |kappa| target (about the tyres' peak slip)", default=0.045, lower=0.0)
    brake_force: float = quantity("N", "total braking force at brake = 1", default=30000.0, lower=0.0)
    min_speed: float = quantity("m/s", "speed floor of the power-limited drive force", default=5.0, lower=0.1)


def _clip(x: Any, lo: Any, hi: Any) -> Any:
    return ca.fmin(ca.fmax(x, lo), hi)


class Actuator:
    """``fn(x[12], fz[4], fx[4], vx[4], targets) -> (controls[5], kappa_ref[4])`` (SX) for one mode.

    ``targets`` holds :attr:`target_names`: the required ones (:attr:`required`) then the optional
    feed-forward ones (:attr:`optional`, zero when a driver leaves them out).
    """

    def __init__(self, model: Any, params: ActuatorParams | None = None, mode: str = "pedals") -> None:
        if mode not in ("pedals", "slips"):
            raise ValueError(f"unknown actuator mode {mode!r}")
        self.model = model
        self.params = params or ActuatorParams()
        self.mode = mode
        self.required = PEDALS if mode == "pedals" else SLIPS
        self.optional = FEEDFORWARD[mode]
        self.target_names = (*self.required, *self.optional)
        self.fn = self._build()

    def _build(self) -> ca.Function:
        model, p = self.model, self.params
        names = model.sim_states.names
        X = ca.SX.sym("x", len(names))
        FZ, FX, VX = (ca.SX.sym(k, 4) for k in ("fz", "fx", "vx"))
        T = ca.SX.sym("targets", len(self.target_names))
        x = dict(zip(names, [X[i] for i in range(len(names))]))
        tg = dict(zip(self.target_names, [T[i] for i in range(T.numel())]))
        wn = 2 * math.pi * p.steer_frequency
        delta_ref = _clip(tg["steer"], -p.steer_limit, p.steer_limit)
        delta_acc = (
            tg["steer_acc"]
            + wn * wn * (delta_ref - x["delta"])
            + 2 * p.steer_damping * wn * (tg["steer_rate"] - x["delta_rate"])
        )
        kappa = [x[f"kappa_{c}"] for c in CORNERS]
        states, controls = model.sim_states, model.controls
        if self.mode == "slips":
            ref = []
            for c in CORNERS:
                var = states.variables[states.index[f"kappa_{c}"]]
                ref.append(_clip(tg[f"kappa_{c}"], var.lower, var.upper))
            ff = [tg[f"kappa_rate_{c}"] for c in CORNERS]
        else:
            ref = self._pedal_slips(kappa, FZ, FX, VX, tg, x["u"])
            ff = [0.0] * 4

        def bounded(name: str, value: Any) -> Any:
            var = controls.variables[controls.index[name]]
            return _clip(value, var.lower, var.upper)

        ctrl = {"delta_acc": bounded("delta_acc", delta_acc)}
        for i, c in enumerate(CORNERS):
            ctrl[f"kappa_rate_{c}"] = bounded(f"kappa_rate_{c}", ff[i] + (ref[i] - kappa[i]) / p.slip_time)
        U = ca.vertcat(*model.controls.pack(ctrl))
        return ca.Function(
            "actuator",
            [X, FZ, FX, VX, T],
            [U, ca.vertcat(*ref)],
            ["x", "fz", "fx", "vx", "targets"],
            ["u", "kappa_ref"],
        )

    def _pedal_slips(self, kappa: list[Any], FZ: Any, FX: Any, VX: Any, tg: dict[str, Any], speed: Any) -> list[Any]:
        p = self.params
        car = self.model.car
        pt = car.powertrain.params
        lim = p.slip_limit
        radius = [float(car.tyres[c].radius) for c in CORNERS]
        k0 = ca.SX.sym("k0")
        stiff = []
        for i, c in enumerate(CORNERS):
            fx0 = car.tyres[c].forces(k0, 0.0, FZ[i]).fx
            stiff.append(ca.fmax(ca.substitute(ca.jacobian(fx0, k0), k0, 0.0), 1e3))
        throttle = _clip(tg["throttle"], 0.0, 1.0)
        brake = _clip(tg["brake"], 0.0, 1.0)
        f_drive = throttle * pt.p_max / ca.fmax(speed, p.min_speed)
        r_f = 0.5 * (radius[0] + radius[1])
        r_r = 0.5 * (radius[2] + radius[3])
        t_brake = brake * p.brake_force * 0.5 * (r_f + r_r)
        t_front = (1 - pt.brake_balance) * t_brake
        t_rear = pt.brake_balance * t_brake
        ref = []
        for i in (0, 1):  # equal torque left and right: F_i = T_front / 2 / R_i
            f_target = -0.5 * t_front / radius[i]
            ref.append(_clip(kappa[i] + (f_target - FX[i]) / stiff[i], -lim, 0.0))
        f_rear = f_drive - t_rear / r_r
        k_diff = pt.k_diff
        # 2x2 Newton step on (force sum, differential)
        torque = [FX[i] * radius[i] for i in range(4)]
        omega = [(1 + kappa[i]) * VX[i] / radius[i] for i in range(4)]
        diff = (torque[2] - torque[3]) + k_diff * (omega[2] - omega[3])
        a11, a12 = stiff[2], stiff[3]
        a21 = radius[2] * stiff[2] + k_diff * VX[2] / radius[2]
        a22 = -(radius[3] * stiff[3] + k_diff * VX[3] / radius[3])
        b1 = f_rear - FX[2] - FX[3]
        b2 = -diff
        det = a11 * a22 - a12 * a21
        d_rr = (b1 * a22 - a12 * b2) / det
        d_rl = (a11 * b2 - a21 * b1) / det
        ref.append(_clip(kappa[2] + d_rr, -lim, lim))
        ref.append(_clip(kappa[3] + d_rl, -lim, lim))
        return ref
