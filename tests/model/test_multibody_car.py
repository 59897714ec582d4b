"""The multibody car at rest against the paper's model (Appendix 5 and the fourth equation (A13)/(A14))."""

from __future__ import annotations

from pathlib import Path

import attrs
import casadi as ca
import numpy as np
import pytest
from scipy.optimize import fsolve

from racesim.car import car_from_mapping, load_car
from racesim.chassis import CORNERS
from racesim.core.errors import ConfigError
from racesim.core.params import from_mapping
from racesim.io import yamlio
from racesim.model.multibody_car import build
from racesim.multibody.integrate import rk4_step
from racesim.multibody_data import MultibodyCarData

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def car():
    return load_car(ROOT / "cars" / "nascar_cup.yaml")


def _paper_static_loads(car) -> np.ndarray:
    """The paper model's loads at rest with the driver: vertical, roll and pitch balance and (A13)."""
    ch = car.chassis
    M, g = ch.mass, ch.g
    x_cg, y_cg = ch.mass_centre()
    pos = ch.corner_positions()
    xs = np.array([pos[c][0] for c in CORNERS])
    ys = np.array([pos[c][1] for c in CORNERS])

    def equations(F):
        fourth = float(car.suspension.fourth_equation([-f for f in F], ch))
        return [F.sum() - M * g, F @ ys - M * g * y_cg, F @ xs - M * g * x_cg, fourth * 1e6]

    F = fsolve(equations, np.array(ch.corner_masses) * g * M / ch.setup_mass, xtol=1e-12)
    assert np.abs(equations(F)).max() < 1e-6
    return F


def _loads(state) -> np.ndarray:
    return np.array([state["loads"][c] for c in CORNERS])


def test_the_driverless_set_up_stands_on_its_corner_weights_at_its_ride_heights(car) -> None:
    """Appendix 5: without the driver the car rests on M_ij g at the Table A2 ride heights (0.5 %)."""
    state = build(car, driver=False).static_equilibrium()
    assert state["residual"] < 1e-6
    weights = np.array(car.chassis.corner_masses) * car.chassis.g
    np.testing.assert_allclose(_loads(state), weights, rtol=5e-3)
    ch = car.chassis
    assert state["front_ride_height"] == pytest.approx(ch.p5[2], rel=5e-3)
    assert state["rear_ride_height"] == pytest.approx((ch.p3[2] + ch.p4[2]) / 2, rel=5e-3)


def test_with_the_driver_the_loads_approach_the_paper_models_as_the_tyres_stiffen(car) -> None:
    """The paper's rigid car on four springs (its fourth equation) against the multibody car, whose tyres
    add a radial compliance in series with each spring: within 1 % at the Cup tyre's stiffness, closer
    with stiffer tyres."""
    paper = _paper_static_loads(car)
    errors = []
    for stiffness in (3.5e5, 3.5e6):
        data = attrs.evolve(MultibodyCarData(), tyre_vertical_stiffness=stiffness)
        state = build(car, data, driver=True).static_equilibrium()
        errors.append(np.abs(_loads(state) / paper - 1).max())
    assert errors[0] < 1e-2
    assert errors[1] < 0.25 * errors[0]
    # the four loads carry the driver's weight on top of the set-up's
    driverless = np.array(car.chassis.corner_masses) * car.chassis.g
    assert (_loads(state) - driverless).sum() == pytest.approx(car.chassis.driver_mass * car.chassis.g, rel=1e-6)


def test_the_car_settles_from_a_drop_to_its_static_state(car) -> None:
    """Released 20 mm above its rest state, the damped car comes back to it (and loses energy doing so)."""
    mb = build(car, driver=False)
    tree = mb.tree
    rest = mb.static_equilibrium()
    q0 = np.asarray(mb.configuration(rest["z"] - 0.02, rest["roll"], rest["pitch"], list(rest["travel"].values())))
    q0 = q0.ravel()
    nq, nv = tree.nq, tree.nv
    step = rk4_step(tree, lambda x: ca.vertcat(tree.configuration_rate(x[:nq], x[nq:]),
                                               mb.accelerations(x[:nq], x[nq:], ca.DM.zeros(nv))), 5e-4)  # fmt: skip
    traj = np.asarray(step.mapaccum("run", 4000)(np.r_[q0, np.zeros(nv)])).T  # 2 s
    z = traj[:, 2]
    assert z.max() > rest["z"] + 0.005  # it fell and compressed the springs past the rest state
    assert abs(z[-1] - rest["z"]) < 2e-4 and np.abs(traj[-1, nq:]).max() < 0.05


def test_the_shipped_multibody_file_holds_the_defaults_and_a_car_can_name_it(car) -> None:
    path = ROOT / "cars" / "nascar_cup_multibody.yaml"
    data = from_mapping(MultibodyCarData, yamlio.load(path), file=str(path), ignore=("schema_version",))
    assert data == MultibodyCarData()
    named = car_from_mapping({**car.to_mapping(), "multibody": "nascar_cup_multibody.yaml"}, file=str(path))
    assert named.multibody == data and named.parameters() == car.parameters()
    with pytest.raises(ConfigError, match=r"multibody\.wheel_mass"):
        car_from_mapping({**car.to_mapping(), "multibody": {"wheel_mass": -1.0}}, file=str(path))
