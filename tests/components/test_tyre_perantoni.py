"""The Perantoni-Limebeer tyre with the Table A3 parameters of all four corners."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from racesim.car import load_car
from racesim.chassis import CORNERS
from racesim.tyres.perantoni import PerantoniTyre

CAR = load_car("cars/nascar_cup.yaml")
TYRES = [CAR.tyres[c] for c in CORNERS]


def _fx(t, kappa, alpha, fz):
    return float(t.forces(kappa, alpha, fz).fx)


def _fy(t, kappa, alpha, fz):
    return float(t.forces(kappa, alpha, fz).fy)


@pytest.mark.parametrize("tyre", TYRES, ids=CORNERS)
@pytest.mark.parametrize("which", [1, 2])
def test_pure_slip_peak_is_mu_load_at_table_slip(tyre, which):
    p = tyre.params
    fz = getattr(p, f"fz{which}")
    kappa_max, alpha_max = getattr(p, f"kappa{which}"), getattr(p, f"alpha{which}")
    mu_x, mu_y = getattr(p, f"mu_x{which}"), getattr(p, f"mu_y{which}")
    for sign in (1.0, -1.0):
        # peak value: the table's mu |F_z| (smooth floors and eps shift it by < 1e-6 relative)
        assert sign * _fx(tyre, sign * kappa_max, 0.0, fz) == pytest.approx(mu_x * abs(fz), rel=2e-6)
        assert sign * _fy(tyre, 0.0, sign * alpha_max, fz) == pytest.approx(mu_y * abs(fz), rel=2e-6)
        # peak location: the table's kappa_max / alpha_max
        kx = minimize_scalar(
            lambda k, s=sign: -s * _fx(tyre, k, 0.0, fz), bounds=sorted([0, sign * 0.3]), method="bounded"
        )
        ky = minimize_scalar(
            lambda a, s=sign: -s * _fy(tyre, 0.0, a, fz), bounds=sorted([0, sign * 0.3]), method="bounded"
        )
        assert kx.x == pytest.approx(sign * kappa_max, rel=1e-4)
        assert ky.x == pytest.approx(sign * alpha_max, rel=1e-4)


@pytest.mark.parametrize("tyre", TYRES, ids=CORNERS)
def test_load_sensitivity_follows_the_table(tyre):
    p = tyre.params
    for t in (0.25, 0.5, 0.8):
        fz = p.fz1 + t * (p.fz2 - p.fz1)
        mu_x = p.mu_x1 + t * (p.mu_x2 - p.mu_x1)
        mu_y = p.mu_y1 + t * (p.mu_y2 - p.mu_y1)
        kappa_max = p.kappa1 + t * (p.kappa2 - p.kappa1)
        alpha_max = p.alpha1 + t * (p.alpha2 - p.alpha1)
        assert _fx(tyre, kappa_max, 0.0, fz) == pytest.approx(mu_x * abs(fz), rel=2e-6)
        assert _fy(tyre, 0.0, alpha_max, fz) == pytest.approx(mu_y * abs(fz), rel=2e-6)
        ky = minimize_scalar(lambda a, f=fz: -_fy(tyre, 0.0, a, f), bounds=(0.0, 0.3), method="bounded")
        assert ky.x == pytest.approx(alpha_max, rel=1e-4)


@pytest.mark.parametrize("tyre", TYRES, ids=CORNERS)
def test_odd_symmetry_in_slip(tyre):
    rng = np.random.default_rng(1)
    for kappa, alpha in rng.uniform(-0.2, 0.2, size=(20, 2)):
        fz = tyre.params.fz1
        f = tyre.forces(kappa, alpha, fz)
        assert _fx(tyre, -kappa, alpha, fz) == pytest.approx(-float(f.fx), rel=1e-12, abs=1e-9)
        assert _fy(tyre, kappa, -alpha, fz) == pytest.approx(-float(f.fy), rel=1e-12, abs=1e-9)
        assert _fx(tyre, kappa, -alpha, fz) == pytest.approx(float(f.fx), rel=1e-12, abs=1e-9)
        assert _fy(tyre, -kappa, alpha, fz) == pytest.approx(float(f.fy), rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("tyre", TYRES, ids=CORNERS)
def test_combined_force_stays_inside_the_friction_ellipse(tyre):
    rng = np.random.default_rng(2)
    p = tyre.params
    worst = 0.0
    for kappa, alpha, t in zip(rng.uniform(-0.3, 0.3, 400), rng.uniform(-0.3, 0.3, 400), rng.uniform(-0.5, 2.0, 400)):
        fz = p.fz1 + t * (p.fz2 - p.fz1)
        c = tyre.coefficients(fz)
        f = tyre.forces(kappa, alpha, fz)
        e = (float(f.fx) / (float(c["mu_x"]) * abs(fz))) ** 2 + (float(f.fy) / (float(c["mu_y"]) * abs(fz))) ** 2
        worst = max(worst, e)
    assert worst <= 1.0 + 1e-9
    assert worst > 0.95  # the sweep does reach the ellipse


def test_positive_slip_angle_gives_force_to_the_right():
    tyre = CAR.tyres["fr"]
    # contact patch sliding left (v_y < 0) at v_x > 0: alpha = -atan(v_y/v_x) > 0, force pushes right (+y)
    vx, vy = 30.0, -1.0
    alpha = -math.atan(vy / vx)
    assert alpha > 0
    assert _fy(tyre, 0.0, alpha, -6000.0) > 0
    assert _fx(tyre, 0.05, 0.0, -6000.0) > 0  # wheel spinning faster than the road: traction forward


@pytest.mark.parametrize("tyre", TYRES, ids=CORNERS)
def test_jacobian_matches_finite_differences(tyre):
    k, a, fz = ca.SX.sym("k"), ca.SX.sym("a"), ca.SX.sym("fz")
    f = tyre.forces(k, a, fz)
    out = ca.vertcat(f.fx, f.fy)
    fn = ca.Function("f", [ca.vertcat(k, a, fz)], [out, ca.jacobian(out, ca.vertcat(k, a, fz))])
    points = [(0.02, 0.03, -6000.0), (-0.1, 0.01, -9000.0), (0.0, 0.0, -5000.0), (1e-4, -2e-4, -7000.0)]
    for x in points:
        x = np.array(x)
        jac = np.array(fn(x)[1])
        steps = np.array([1e-7, 1e-7, 1e-2])
        fd = np.zeros((2, 3))
        for j in range(3):
            dx = np.zeros(3)
            dx[j] = steps[j]
            fd[:, j] = (np.array(fn(x + dx)[0]).ravel() - np.array(fn(x - dx)[0]).ravel()) / (2 * steps[j])
        np.testing.assert_allclose(jac, fd, rtol=1e-5, atol=1e-6 * np.abs(jac).max())


@pytest.mark.parametrize("tyre", TYRES, ids=CORNERS)
def test_no_kink_at_zero_slip_and_the_analytic_slip_stiffness(tyre):
    k = ca.SX.sym("k")
    p = tyre.params
    fz = p.fz1
    dfx = ca.Function("d", [k], [ca.jacobian(tyre.forces(k, 0.0, fz).fx, k)])
    s_x = math.tan(math.pi / (2 * p.q_x))
    stiffness = p.mu_x1 * abs(fz) * p.q_x * s_x / p.kappa1  # small-slip limit of the formula
    left, mid, right = (float(dfx(v)) for v in (-1e-9, 0.0, 1e-9))
    assert left == pytest.approx(mid, rel=1e-9) and right == pytest.approx(mid, rel=1e-9)
    assert mid == pytest.approx(stiffness, rel=1e-5)


def test_friction_floor_is_smooth_beyond_the_table_loads():
    tyre = CAR.tyres["fr"]  # mu_y falls with load: the linear law reaches the floor near -48 kN
    p = tyre.params
    fz = ca.SX.sym("fz")
    mu_y = tyre.coefficients(fz)["mu_y"]
    mu = ca.Function("mu", [fz], [mu_y, ca.jacobian(mu_y, fz)])
    linear_slope = (p.mu_y2 - p.mu_y1) / (p.fz2 - p.fz1)
    at_floor = p.fz1 + (p.mu_floor - p.mu_y1) / linear_slope
    loads = np.linspace(at_floor + 500.0, at_floor - 500.0, 1001)  # 1 N steps across the floor
    values = np.array([float(mu(v)[0]) for v in loads])
    slopes = np.array([float(mu(v)[1]) for v in loads])
    assert values.min() >= p.mu_floor
    assert values[-1] < p.mu_floor + 5e-5  # on the floor beyond the transition (linear law: floor - 0.01)
    assert slopes[0] == pytest.approx(linear_slope, rel=5e-3)  # the table's law 500 N before it
    assert np.all(np.abs(np.diff(slopes)) < 0.05 * abs(linear_slope))  # no jump in the slope
    assert _fy(tyre, 0.0, 0.06, at_floor - 30e3) > 0


def test_perantoni_is_registered():
    from racesim.core import registry

    assert registry.resolve("tyres", "perantoni") is PerantoniTyre
