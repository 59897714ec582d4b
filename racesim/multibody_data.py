"""The data of the multibody car that the paper does not give (issue [L]), declared with units and ranges.

Each default is a plausible NASCAR Cup value, with its source or reasoning in the field's
description and in ``docs/model.md`` §7.2; ``cars/nascar_cup_multibody.yaml`` carries the same values
with comments. The sprung mass, its mass centre and inertia follow from the paper's Table A2 car less
these unsprung parts (:mod:`racesim.model.multibody_car`). A car file names it under `multibody:` (a mapping or a file path).
"""

from __future__ import annotations

import itertools
from typing import Any

import attrs

from racesim.core.fields import FieldError, custom, finite, is_number
from racesim.core.params import quantity


def _curve_valid(x: str) -> str:
    return f"a list of at least two [{x}, force N] pairs, both strictly increasing, with [0, 0] among them"


def force_curve(x: str) -> Any:
    """The parser of a force characteristic ``[[x, force], ...]`` (``x`` named with its units, e.g. ``speed
    m/s``): x and force strictly increasing (the Curve's spline needs it, and a damper or spring never pushes
    with the motion), through ``[0, 0]`` (nothing added at rest or at the set-up's zero travel)."""
    valid = _curve_valid(x)

    def parse(value: Any) -> tuple[tuple[float, float], ...]:
        if not isinstance(value, (list, tuple)) or len(value) < 2:
            raise FieldError("wrong type", valid)
        points = []
        for i, pair in enumerate(value):
            if (
                not isinstance(pair, (list, tuple))
                or len(pair) != 2
                or not all(is_number(v) and finite(v) for v in pair)
            ):
                raise FieldError("bad value", f"a [{x}, force N] pair of finite numbers").at(str(i))
            points.append((float(pair[0]), float(pair[1])))
        for (x0, y0), (x1, y1) in itertools.pairwise(points):
            if x1 <= x0 or y1 <= y0:
                raise FieldError("not monotonic", valid)
        if (0.0, 0.0) not in points:
            raise FieldError("bad value", valid)
        return tuple(points)

    return parse


def _curve_field(description: str, x: str) -> Any:
    """An optional force characteristic over ``x`` (named with its units), parsed by :func:`force_curve`."""
    return custom(description, force_curve(x), kind="table", valid=_curve_valid(x), default=None)


@attrs.frozen
class MultibodyCarData:
    """Unsprung masses, wheel inertias, tyre vertical properties, suspension kinematics and dampers."""

    unsprung_mass_front: float = quantity(
        "kg", "unsprung mass of one front corner: wheel and tyre about 31 kg, hub, upright and brake about "
        "24 kg", default=55.0, lower=1.0, upper=200.0,
    )  # fmt: skip
    unsprung_mass_rear: float = quantity(
        "kg", "unsprung mass of one rear corner (as the front, with the larger rear brake and hub carrier)",
        default=60.0, lower=1.0, upper=200.0,
    )  # fmt: skip
    wheel_mass: float = quantity(
        "kg", "mass of the spinning wheel and tyre (part of the unsprung mass): a 15x12 in steel wheel about "
        "11 kg, a Cup tyre about 20 kg", default=31.0, lower=0.5, upper=100.0,
    )  # fmt: skip
    wheel_spin_inertia: float = quantity(
        "kg m^2", "spin inertia of wheel and tyre: about m R^2 / 2 for 31 kg at R = 0.36 m, plus the brake "
        "rotor's 0.1", default=2.1, lower=0.01, upper=20.0,
    )  # fmt: skip
    carrier_inertia: float = quantity(
        "kg m^2", "rotational inertia of a wheel carrier (upright and hub, each axis)", default=0.6, lower=1e-3
    )
    tyre_vertical_stiffness: float = quantity(
        "N/m", "radial stiffness of a tyre (Cup tyres at 25-50 psi: about 2000 lb/in)", default=3.5e5,
        lower=1e3, lower_open=True,
    )  # fmt: skip
    tyre_vertical_damping: float = quantity(
        "N s/m", "radial damping of a tyre (about 5 % of critical on the unsprung mass)", default=600.0, lower=0.0
    )
    damper_front: float = quantity(
        "N s/m", "front damper rate at the wheel (about 30 % of critical on the front corner)", default=6000.0,
        lower=0.0,
    )  # fmt: skip
    damper_rear: float = quantity(
        "N s/m", "rear damper rate at the wheel (about 30 % of critical on the rear corner)", default=5000.0,
        lower=0.0,
    )  # fmt: skip
    damper_curve_front: tuple[tuple[float, float], ...] | None = _curve_field(
        "front damper characteristic at the wheel, `[[speed m/s, force N], ...]` (bump positive; a cubic spline "
        "through the points, linear beyond): replaces `damper_front` when given (default none: the linear rate)",
        "speed m/s",
    )
    damper_curve_rear: tuple[tuple[float, float], ...] | None = _curve_field(
        "rear damper characteristic at the wheel, as `damper_curve_front`; replaces `damper_rear`",
        "speed m/s",
    )
    spring_progression_front: tuple[tuple[float, float], ...] | None = _curve_field(
        "force added to each front corner spring's linear rate, `[[bump travel m, force N], ...]` from the set-up "
        "(a progressive or digressive spring; a cubic spline, linear beyond; default none: the paper's linear "
        "springs)",
        "bump travel m",
    )
    spring_progression_rear: tuple[tuple[float, float], ...] | None = _curve_field(
        "force added to each rear corner spring, as `spring_progression_front`", "bump travel m"
    )
    bump_stop_stiffness: float = quantity(
        "N/m", "rate of the bump and rebound stops on each suspension travel (a urethane bump stop about "
        "3000 lb/in; 0: no stops)", default=5.0e5, lower=0.0,
    )  # fmt: skip
    bump_stop_gap_front: float = quantity(
        "m", "front bump travel from the set-up before the stop (about 2 in: a Cup car's front reaches its stops "
        "only near the limit; the Darlington laps at 90-97 % of the optimal speeds use 26-31 mm)", default=0.05, lower=0.0, lower_open=True,
    )  # fmt: skip
    bump_stop_gap_rear: float = quantity(
        "m", "rear bump travel before the stop (about 3 in; the Darlington laps at 90-97 % use 56-64 mm)", default=0.075,
        lower=0.0, lower_open=True,
    )  # fmt: skip
    rebound_gap: float = quantity(
        "m", "droop travel from the set-up before the rebound stop (the damper's extension limit), front and rear",
        default=0.06, lower=0.0, lower_open=True,
    )  # fmt: skip
    anti_roll_bar_front: float = quantity(
        "N/m", "front anti-roll bar rate per metre of travel difference (0: none; the Appendix 5 set-up "
        "carries the car on its corner springs, so none by default)", default=0.0, lower=0.0,
    )  # fmt: skip
    anti_roll_bar_rear: float = quantity("N/m", "rear anti-roll bar rate (0: none)", default=0.0, lower=0.0)
    camber_gain_front: float = quantity(
        "rad/m", "front camber change per metre of bump (negative: the top of the wheel moves inboard)",
        default=-0.35,
    )  # fmt: skip
    camber_gain_rear: float = quantity("rad/m", "rear camber change per metre of bump", default=-0.1)
    bump_steer_front: float = quantity("rad/m", "front toe change per metre of bump (positive: toe-out)", default=0.0)
    bump_steer_rear: float = quantity("rad/m", "rear toe change per metre of bump", default=0.0)
    track_change_front: float = quantity(
        "m/m", "lateral motion of the front contact point per metre of bump (positive: outboard)", default=0.05
    )
    track_change_rear: float = quantity("m/m", "lateral motion of the rear contact point per metre of bump",
                                        default=0.02)  # fmt: skip
    relaxation_length_x: float = quantity(
        "m", "longitudinal relaxation length of the tyre (transient slip ratio; about 0.2-0.4 m for a race "
        "tyre)", default=0.3, lower=1e-3,
    )  # fmt: skip
    relaxation_length_y: float = quantity(
        "m", "lateral relaxation length of the tyre (transient slip angle; about one to two contact-patch "
        "lengths, 0.4-0.8 m)", default=0.5, lower=1e-3,
    )  # fmt: skip
    drivetrain_inertia: float = quantity(
        "kg m^2", "engine, gearbox and driveshaft inertia seen at the rear axle (0.25 kg m^2 at the crank times "
        "a 3.5:1 overall ratio squared, about 3), split between the rear wheels", default=3.0, lower=0.0,
    )  # fmt: skip
    brake_torque_max: float = quantity(
        "N m", "total brake torque at full pedal (enough to lock the wheels: about 1.2 g of deceleration at "
        "0.36 m rolling radius)", default=7000.0, lower=0.0, lower_open=True,
    )  # fmt: skip
    max_drive_torque: float = quantity(
        "N m", "largest total drive torque at the rear axle (first gear; the power limit governs above a few m/s)",
        default=6000.0, lower=0.0, lower_open=True,
    )  # fmt: skip
    rack_ratio: float = quantity(
        "-", "steering-wheel angle per road-wheel angle (a Cup car's 12:1 to 15:1 box)", default=13.0, lower=1.0
    )
    axle_torsional_stiffness: float = quantity(
        "N m/rad", "torsional stiffness between the rear wheels through the locked differential (two half-shafts "
        "of about 40 kN m/rad in series); the paper's K_diff is the rigid limit of its quasi-static model",
        default=2.0e4, lower=0.0, lower_open=True,
    )  # fmt: skip
    axle_torsional_damping: float = quantity(
        "N m s/rad", "damping of that twist (about 10 % of critical on the wheels' relative spin)", default=30.0,
        lower=0.0,
    )  # fmt: skip
