"""The variables of the car-on-track model, declared once with units, scales and bounds.

States (54) plus time, controls (53) without the loads (which are algebraic variables here,
as the paper treats them), corner order fr, fl, rr, rl; the model's named outputs with their
units (:func:`outputs`) and the names of its residual rows (:func:`residual_names`). The car's
parameters are laid out by the car itself (:meth:`racesim.car.Car.parameters`).
"""

from __future__ import annotations

import math

from racesim.chassis import CORNERS
from racesim.core.variables import Variable, VariableSet


def body_states() -> list[Variable]:
    """Chassis and steering states of (54)."""
    return [
        Variable("u", "m/s", "forward speed (body x)", nominal=50.0, lower=5.0, upper=120.0),
        Variable("v", "m/s", "lateral speed (body y, right)", nominal=1.0, lower=-20.0, upper=20.0),
        Variable("n", "m", "lateral position of the reference point (right of the centre line)", nominal=5.0),
        Variable(
            "chi", "rad", "heading relative to d_s x_P (positive: turned right)", nominal=0.1, lower=-1.0, upper=1.0
        ),
        Variable("omega_z", "rad/s", "yaw rate (about body z, down)", nominal=0.5, lower=-3.0, upper=3.0),
        Variable("delta", "rad", "front steer angle (positive: right)", nominal=0.02, lower=-0.5, upper=0.5),
        Variable("delta_rate", "rad/s", "steer rate", nominal=0.1, lower=-5.0, upper=5.0),
    ]


def corner_states() -> list[Variable]:
    """Longitudinal slips (54); the front ones brake only."""
    out = []
    for c in CORNERS:
        upper = 0.0 if c.startswith("f") else 0.3
        out.append(Variable(f"kappa_{c}", "-", f"longitudinal slip ratio, {c}", nominal=0.02, lower=-0.3, upper=upper))
    return out


def time_state() -> Variable:
    return Variable("t", "s", "elapsed time (the exact lap-time state)", nominal=10.0, lower=-1.0, upper=1e4)


def controls() -> list[Variable]:
    """Controls (53) without the loads."""
    out = [Variable("delta_acc", "rad/s^2", "steer acceleration", nominal=1.0, lower=-100.0, upper=100.0)]
    for c in CORNERS:
        out.append(
            Variable(
                f"kappa_rate_{c}", "1/s", f"rate of the longitudinal slip, {c}", nominal=0.1, lower=-20.0, upper=20.0
            )
        )
    return out


def algebraics() -> list[Variable]:
    """Tyre normal loads, negative in contact (Table A3 sign)."""
    return [
        Variable(
            f"fz_{c}",
            "N",
            f"normal load, {c} (negative in contact)",
            nominal=5000.0,
            lower=-40000.0,
            upper=-10.0,
            kind="algebraic",
        )
        for c in CORNERS
    ]


def ocp_states() -> VariableSet:
    return VariableSet().extend(body_states()).extend(corner_states()).add(time_state())


def sim_states() -> VariableSet:
    """Time-domain state: distance s replaces the time state."""
    s = Variable("s", "m", "distance along the centre line", nominal=1000.0, lower=-math.inf, upper=math.inf)
    return VariableSet().add(s).extend(body_states()).extend(corner_states())


def control_set() -> VariableSet:
    return VariableSet().extend(controls())


def algebraic_set() -> VariableSet:
    return VariableSet().extend(algebraics())


def _per_corner(name: str, units: str, description: str) -> list[Variable]:
    return [Variable(f"{name}_{c}", units, f"{description}, {c}", kind="output") for c in CORNERS]


def outputs() -> list[Variable]:
    """The named outputs of :meth:`racesim.model.CarOnTrack.equations`, in the order of ``outputs_fn``'s column
    (body axes x forward, y right, z down; tyre forces in the wheel frame; loads negative in contact)."""
    out: list[Variable] = []
    for c in CORNERS:
        out += [
            Variable(f"alpha_{c}", "rad", f"slip angle, {c}", kind="output"),
            Variable(f"fx_{c}", "N", f"longitudinal tyre force (wheel frame), {c}", kind="output"),
            Variable(f"fy_{c}", "N", f"lateral tyre force (wheel frame), {c}", kind="output"),
            Variable(f"fz_{c}", "N", f"normal load (negative in contact), {c}", kind="output"),
            Variable(f"omega_wheel_{c}", "rad/s", f"wheel spin rate (1 + kappa) v_x / R, {c}", kind="output"),
            Variable(f"torque_{c}", "N m", f"wheel torque F_x R, {c}", kind="output"),
            Variable(f"contact_vx_{c}", "m/s", f"contact-point speed along the wheel, {c}", kind="output"),
        ]
    out += _per_corner("wheel_n", "m", "lateral offset of the wheel from the centre line (right positive)")

    def one(name: str, units: str, description: str) -> Variable:
        return Variable(name, units, description, kind="output")

    out += [
        one("s_dot", "m/s", "speed along the centre line ds/dt (23)"),
        one("n_dot", "m/s", "lateral speed dn/dt (23)"),
        one("omega_x", "rad/s", "roll rate from the road's shape (28)"),
        one("omega_y", "rad/s", "pitch rate from the road's shape (28)"),
        one("sideslip", "rad", "side-slip angle atan(v / u)"),
        one("front_ride_height", "m", "splitter height above the road (P5, Appendix 4)"),
        one("rear_ride_height", "m", "mean height of P3, P4 above the road (Appendix 4)"),
        one("roll", "rad", "chassis roll from the static state (right side down positive)"),
        one("pitch", "rad", "chassis pitch from the static state (nose up positive)"),
        one("heave", "m", "chassis heave from the static state (down positive)"),
        *(
            one(k, "-", f"aero coefficient {k.upper().replace('_', '')} (A1)-(A6)")
            for k in ("cd_x", "cd_y", "cd_z", "cm_x", "cm_y", "cm_z")
        ),
        one("drag", "N", "aero drag (positive rearward)"),
        one("downforce", "N", "aero downforce (positive down)"),
        one("side_force", "N", "aero side force (body y)"),
        one("aero_fx", "N", "aero force, body x (A7)"),
        one("aero_fy", "N", "aero force, body y (A8)"),
        one("aero_fz", "N", "aero force, body z (A9)"),
        one("aero_mx", "N m", "aero moment about body x (A10)"),
        one("aero_my", "N m", "aero moment about body y (A11)"),
        one("aero_mz", "N m", "aero moment about body z (A12)"),
        one("engine_power", "W", "engine power at the driven wheels"),
        one("G_x", "N", "gravity, body x"),
        one("G_y", "N", "gravity, body y"),
        one("G_z", "N", "gravity, body z"),
        one("F_x", "N", "total force, body x (41)"),
        one("F_y", "N", "total force, body y (42)"),
        one("F_z", "N", "total force, body z (43)"),
        one("M_x", "N m", "total moment about body x (44)"),
        one("M_y", "N m", "total moment about body y (45)"),
        one("M_z", "N m", "total moment about body z (46)"),
        one("speed", "m/s", "speed of the mass centre sqrt(u^2 + v^2)"),
        one("half_width_left", "m", "track half-width to the left at s"),
        one("half_width_right", "m", "track half-width to the right at s"),
        one("rear_slip_power", "W", "rear axle lateral slip power (the regularisation term of Section 5)"),
    ]
    return out


def output_set() -> VariableSet:
    return VariableSet().extend(outputs())


#: the implicit rows after one row per state (named as the state): (50), (51), (52) and (A14)
ALGEBRAIC_ROWS: tuple[tuple[str, str], ...] = (
    ("vertical", "vertical force balance (50), m/s^2"),
    ("roll", "roll moment balance (51), N m"),
    ("pitch", "pitch moment balance (52), N m"),
    ("fourth", "the suspension's fourth equation (A14)"),
)


def residual_names() -> tuple[str, ...]:
    """Names of the rows of the model's residual ``R(x, x', z, u, q, q_s, p)``: the states, then :data:`ALGEBRAIC_ROWS`."""
    return (*ocp_states().names, *(name for name, _ in ALGEBRAIC_ROWS))
