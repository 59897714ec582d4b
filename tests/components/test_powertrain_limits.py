"""Power-limited rear drive: power, differential, brake balance (55), front brakes only; T = F_x R."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from racesim.car import load_car

CAR = load_car("cars/nascar_cup.yaml")
PT = CAR.powertrain
RADII = [CAR.tyres[c].radius for c in ("fr", "fl", "rr", "rl")]


def _wheels(fx, kappa=(0.0, 0.0, 0.0, 0.0), speed=60.0, vx=None):
    vx = vx or [speed] * 4
    return PT.wheel_quantities(speed, fx, kappa, vx, RADII)


def _values(wheels):
    return {c.name: (float(c.expr), c.lower, c.upper) for c in PT.constraints(wheels)}


def _ok(entry, tol=0.0):
    value, lo, hi = entry
    return lo - tol <= value <= hi + tol


def test_wheel_torque_and_spin():
    w = _wheels([-100.0, -200.0, 1500.0, 1400.0], kappa=(-0.01, 0.0, 0.05, 0.04), speed=50.0)
    assert w["torque_rr"] == pytest.approx(1500.0 * 0.361)
    assert w["torque_fl"] == pytest.approx(-200.0 * 0.358)
    assert w["omega_rr"] == pytest.approx(1.05 * 50.0 / 0.361)
    assert w["omega_fr"] == pytest.approx(0.99 * 50.0 / 0.364)


def test_power_limit_sign_cases():
    p_max, u = PT.params.p_max, 60.0
    at_limit = p_max / u / 2
    v = _values(_wheels([0.0, 0.0, at_limit, at_limit], speed=u))
    assert v["power"][0] == pytest.approx(0.0, abs=1e-6)
    assert _ok(_values(_wheels([0.0, 0.0, 0.9 * at_limit, 0.9 * at_limit], speed=u))["power"])
    assert not _ok(_values(_wheels([0.0, 0.0, 1.1 * at_limit, 1.1 * at_limit], speed=u))["power"])
    assert _ok(_values(_wheels([0.0, 0.0, -5000.0, -5000.0], speed=u))["power"])  # braking: no power limit


def test_differential_locks_the_rear_wheels():
    k_diff = PT.params.k_diff
    # equal torques and spins (the rear radii differ, so pick F_x and v_x to match): satisfied
    fx = [0.0, 0.0, 1000.0 / RADII[2], 1000.0 / RADII[3]]
    w = _wheels(fx, vx=[60.0, 60.0, 60.0 * RADII[2], 60.0 * RADII[3]])
    assert w["torque_rr"] == pytest.approx(w["torque_rl"]) and w["omega_rr"] == pytest.approx(w["omega_rl"])
    assert _values(w)["differential"][0] == pytest.approx(0.0, abs=1e-9)
    # torque difference balanced by a spin difference: T_rr - T_rl = -K (omega_rr - omega_rl)
    w = _wheels([0.0, 0.0, 1200.0, 1000.0], kappa=(0, 0, 0.01, 0.01))
    d_torque = w["torque_rr"] - w["torque_rl"]
    w["omega_rl"] = w["omega_rr"] + d_torque / k_diff
    assert _values(w)["differential"][0] == pytest.approx(0.0, abs=1e-9)
    w["omega_rl"] = w["omega_rr"]
    assert _values(w)["differential"][0] == pytest.approx(d_torque)


def test_brake_balance_55_front_when_braking_and_inactive_when_driving():
    b = PT.params.brake_balance
    total = -4000.0  # N m of braking torque
    front, rear = (1 - b) * total, b * total  # read literally, (55) puts 1 - B_bal = 55 % on the front
    fx = [front / 2 / RADII[0], front / 2 / RADII[1], rear / 2 / RADII[2], rear / 2 / RADII[3]]
    tol = PT.params.brake_balance_tolerance  # (55) is imposed as |residual| / tol <= 1
    v = _values(_wheels(fx))
    assert v["brake_balance"][0] == pytest.approx(0.5 * PT.params.smooth_torque * (2 * b - 1) / tol)  # eps/2 offsets
    assert _ok(v["brake_balance"])
    assert _ok(v["front_right_brake_only"]) and _ok(v["front_left_brake_only"])
    # too much front braking: residual negative; too much rear: positive
    assert _values(_wheels([2 * fx[0], 2 * fx[1], fx[2], fx[3]]))["brake_balance"][0] < -100.0 / tol
    assert _values(_wheels([fx[0], fx[1], 2 * fx[2], 2 * fx[3]]))["brake_balance"][0] > 100.0 / tol
    # driving on the rear, fronts free-rolling: both min(., 0) vanish exactly, any traction is allowed
    for drive in (1e-3, 0.3, 3000.0):
        assert _values(_wheels([0.0, 0.0, drive, drive]))["brake_balance"][0] == 0.0
    assert 1 - b == pytest.approx(0.55)


def test_front_wheels_cannot_drive():
    v = _values(_wheels([200.0, 0.0, 1000.0, 1000.0]))
    assert not _ok(v["front_right_brake_only"])
    assert _ok(v["front_left_brake_only"])


def test_constraints_are_symbolic_and_smooth():
    fx = ca.SX.sym("fx", 4)
    w = PT.wheel_quantities(ca.SX.sym("u"), [fx[i] for i in range(4)], [0.0] * 4, [50.0] * 4, RADII)
    bal = next(c.expr for c in PT.constraints(w) if c.name == "brake_balance")
    g = ca.Function("g", [fx], [ca.gradient(bal, fx)])
    left, right = g([0.0, 0.0, -1e-6, -1e-6]), g([0.0, 0.0, 1e-6, 1e-6])
    assert float(ca.norm_2(left - right)) < 1e-3  # no kink at zero torque


def test_soft_negative_part_is_c2_and_exact_outside_its_width():
    from racesim.powertrains.power_limited import soft_negative_part

    t = ca.SX.sym("t")
    eps = 2.0
    m = soft_negative_part(t, eps)
    fn = ca.Function("m", [t], [m, ca.gradient(m, t), ca.hessian(m, t)[0]])
    for x in (0.0, 1e-9, 5.0):
        assert [float(v) for v in fn(x)] == [0.0, 0.0, 0.0]
    for x in (-eps - 1e-9, -10.0):
        assert [float(v) for v in fn(x)] == pytest.approx([x + eps / 2, 1.0, 0.0])
    for edge in (0.0, -eps):  # value, slope and curvature continuous at both ends of the blend
        lo, hi = (np.array([float(v) for v in fn(edge + d)]) for d in (-1e-9, 1e-9))
        np.testing.assert_allclose(lo, hi, atol=1e-8)
