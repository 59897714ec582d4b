"""The data of the multibody car that the paper does not give (issue [L]), declared with units and ranges.

Each default is a plausible NASCAR Cup value, with its source or reasoning in the field's
description and in ``docs/model.md`` §7.2; ``cars/nascar_cup_multibody.yaml`` carries the same values
with comments. The sprung mass, its mass centre and inertia follow from the paper's Table A2 car less
these unsprung parts (:mod:`racesim.model.multibody_car`). A car file names it under `multibody:` (a mapping or a file path).
"""

from __future__ import annotations

import attrs

from racesim.core.params import quantity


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
