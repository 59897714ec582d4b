"""Checks of the assembled car-on-track model that can fail: statics and a banked turn."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from racesim.car import load_car
from racesim.model import CarOnTrack
from racesim.surfaces.ribbon import FlatRibbon
from racesim.surfaces.road import RibbonParams


def ring(radius: float, bank: float, n: int = 64) -> FlatRibbon:
    """Anticlockwise level circle of constant bank (outside up), flat ribbon."""
    L = 2 * math.pi * radius
    s = np.arange(n) * (L / n)
    return FlatRibbon(
        RibbonParams(
            length=L,
            s=tuple(s),
            theta=tuple(-s / radius),
            mu=tuple(np.zeros(n)),
            phi=tuple(np.full(n, -bank)),
            half_width_left=tuple(np.full(n, 7.5)),
            half_width_right=tuple(np.full(n, 7.5)),
            turns=-1.0,
        )
    )


@pytest.fixture(scope="module")
def car(request):
    from pathlib import Path

    return load_car(Path(__file__).resolve().parents[2] / "cars" / "nascar_cup.yaml")


def _solve_loads(model: CarOnTrack, x: np.ndarray, s: float = 0.0) -> np.ndarray:
    """Loads that satisfy the four algebraic rows (50), (51), (52), (A14) at state x, xdot = 0."""
    q = model.local_data(np.array([s]))
    z = ca.SX.sym("z", 4)
    r = model.dae_fn(x, np.zeros(len(x)), z, np.zeros(5), q, model.parameters)
    rows = [model.residual_names.index(k) for k in ("vertical", "roll", "pitch", "fourth")]
    g = ca.vertcat(*[r[i] for i in rows])
    solver = ca.rootfinder("loads", "newton", ca.Function("g", [z], [g]))
    return np.array(solver(-np.full(4, 3800.0))).ravel()


def test_static_loads_equal_corner_weights_plus_driver(car):
    """At (almost) rest on a level road the loads carry the set-up corner weights plus the driver.

    Independent reference: the driver's weight m_d g at (driver_x, driver_y) spread over the four
    springs by vertical force, roll and pitch balance and co-planarity of the extra travel.
    """
    model = CarOnTrack(car, ring(5000.0, 0.0))
    x = np.zeros(len(model.states))
    x[model.states.index["u"]] = 0.05
    fz = _solve_loads(model, x)
    ch = car.chassis
    g = ch.g
    corner = np.array(ch.corner_masses) * g
    k = np.array(car.suspension.rates())
    a, b, wf, wr = ch.a, ch.b, ch.w_f, ch.w_r
    md = ch.driver_mass
    A = np.array(
        [
            [1, 1, 1, 1],
            [wf, -wf, wr, -wr],
            [a, a, -b, -b],
            [wr / k[0], -wr / k[1], -wf / k[2], wf / k[3]],
        ]
    )
    rhs = np.array([md * g, md * g * ch.driver_y, md * g * ch.driver_x, 0.0])
    expected = -(corner + np.linalg.solve(A, rhs))
    assert fz == pytest.approx(expected, rel=2e-3)
    assert fz.sum() == pytest.approx(-ch.mass * g, rel=1e-6)


def test_banked_turn_neutral_speed(car):
    """With no tyre side force needed, the steady speed on a bank beta is sqrt(g R tan beta).

    At that speed the in-plane centripetal acceleration u * omega_z equals gravity's in-plane
    component G_y / M, for the yaw rate that keeps the car on the circle (chi_dot = 0).
    """
    R, beta = 250.0, math.radians(24.0)
    model = CarOnTrack(car, ring(R, beta))
    speed = math.sqrt(car.chassis.g * R * math.tan(beta))
    X = ca.SX.sym("x", len(model.states))
    q = model.local_data(np.array([10.0]))
    out = model.outputs_fn(X, -np.full(4, 4000.0), np.zeros(5), q[: model.nq], q[model.nq :], model.parameters)
    names = model.output_names
    x = np.zeros(len(model.states))
    x[model.states.index["u"]] = speed
    # yaw rate for chi_dot = 0 on the centre line: residual row 'chi' with chi' = 0
    wz = ca.SX.sym("wz")
    xs = ca.vertcat(*[wz if i == model.states.index["omega_z"] else x[i] for i in range(len(x))])
    r = model.dae_fn(xs, np.zeros(len(x)), -np.full(4, 4000.0), np.zeros(5), q, model.parameters)
    f = ca.Function("f", [wz], [r[model.residual_names.index("chi")]])
    wz_val = float(ca.rootfinder("wz", "newton", f)(-0.1))
    assert wz_val == pytest.approx(-speed * math.cos(beta) / R, rel=1e-6)
    x[model.states.index["omega_z"]] = wz_val
    vals = dict(zip(names, np.array(ca.Function("o", [X], [out])(x)).ravel()))
    centripetal = speed * wz_val  # body-y acceleration demanded by the turn (negative: to the left)
    assert vals["G_y"] / car.chassis.mass == pytest.approx(centripetal, rel=1e-6)
    assert vals["G_z"] / car.chassis.mass == pytest.approx(car.chassis.g * math.cos(beta), rel=1e-9)
