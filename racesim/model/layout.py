"""The variables of the car-on-track model, declared once with units, scales and bounds.

States (54) plus time, controls (53) without the loads (which are algebraic variables here,
as the paper treats them), corner order fr, fl, rr, rl.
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
