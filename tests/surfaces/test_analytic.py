"""Analytic surfaces, the flat-ribbon limit, gravity signs, reversal, and the paper's truncation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from surfaces_analytic import circle

from racesim.surfaces.local_data import LOCAL_DATA_NAMES

IDX = {k: i for i, k in enumerate(LOCAL_DATA_NAMES)}


def f(x):
    return float(x)


def test_flat_circle_positions_and_curvature():
    R = 100.0
    surf = circle(R)
    s = np.linspace(0, surf.length, 37)
    p = surf.position(s, np.full_like(s, 2.0))  # 2 m to the right = outside of a left turn
    centre = np.array([0.0, -R, 0.0])  # anticlockwise from above, z down: centre at -y
    np.testing.assert_allclose(np.linalg.norm(p - centre, axis=1), R + 2.0, rtol=1e-9)
    np.testing.assert_allclose(p[:, 2], 0.0, atol=1e-12)
    q = surf.local_data_grid(s)
    np.testing.assert_allclose(q[IDX["Omega_z"]], -1 / R, rtol=1e-9)
    np.testing.assert_allclose(q[[IDX["Omega_x"], IDX["Omega_y"]]], 0.0, atol=1e-12)
    assert np.linalg.norm(surf.closure_error()) < 1e-9


@pytest.mark.parametrize("bank_deg", [10.0, 25.0])
def test_constant_bank_normal_angle(bank_deg):
    surf = circle(150.0, bank=math.radians(bank_deg))
    for s, n in [(10.0, 0.0), (300.0, 4.0), (800.0, -3.0)]:
        g = surf.geometry(surf.local_data(s), n)
        e_m = surf.frame(s)[0] @ np.asarray(g.e_m).ravel()
        assert math.degrees(math.acos(e_m[2])) == pytest.approx(bank_deg, abs=1e-9)
        assert float(surf.lateral_slope_deg(s, n)[0]) == pytest.approx(bank_deg, abs=1e-9)
    # the right (outside) edge is higher (z down: smaller z)
    assert surf.position(0.0, 4.0)[0, 2] < surf.position(0.0, -4.0)[0, 2]


def test_known_second_fundamental_form():
    """Level circle with m = a2 n^2 (a surface of revolution): closed forms of e_m, I, II."""
    R, a2 = 120.0, -2e-3
    surf = circle(R, a2=a2)
    for n in (-4.0, 0.0, 3.0, 5.0):
        g = surf.geometry(surf.local_data(40.0), n)
        mn = 2 * a2 * n
        k = math.sqrt(1 + mn * mn)
        a = 1 + n / R
        np.testing.assert_allclose(np.asarray(g.e_m).ravel(), [0, -mn / k, 1 / k], atol=1e-12)
        assert f(g.I11) == pytest.approx(a * a, rel=1e-12)
        assert f(g.I12) == pytest.approx(0.0, abs=1e-14)
        assert f(g.I22) == pytest.approx(k * k, rel=1e-12)
        assert f(g.II22) == pytest.approx(2 * a2 / k, rel=1e-12)
        assert f(g.II12) == pytest.approx(0.0, abs=1e-14)
        assert f(g.II11) == pytest.approx(mn * (-1 / R) * a / k * -1, rel=1e-9, abs=1e-15)


def test_xi_equals_chi_when_tangents_orthogonal(darlington):
    flat = darlington.surface("flat")
    curved = darlington.surface("curved")
    for s in (300.0, 700.0, 1700.0):
        q = flat.local_data(s)
        assert f(flat.kinematics(q, 5.0, 0.1, 60.0, 1.0).xi) == pytest.approx(0.1, abs=1e-15)
    # the curved surface in a bank transition (Omega_x != 0 and m != 0): tangents not orthogonal
    s = 820.0
    q = curved.local_data(s)
    g = curved.geometry(q, 7.0)
    assert abs(f(g.I12)) > 1e-7
    assert f(curved.kinematics(q, 7.0, 0.1, 60.0, 1.0).xi) - 0.1 == pytest.approx(
        math.asin(f(g.I12) / math.sqrt(f(g.I11) * f(g.I22))), rel=1e-9
    )


@pytest.mark.parametrize("n,chi,u,v,wz", [(3.0, 0.05, 60.0, -1.0, 0.3), (-4.0, -0.1, 45.0, 2.0, -0.2)])
def test_flat_ribbon_reduces_to_legacy(darlington, n, chi, u, v, wz):
    """MODEL_NOTES §4 on a planar ribbon (Omega_x = 0) — exactly, and in Darlington's mid-turns."""
    cases = [(circle(100.0), 50.0), (darlington.surface("flat"), 506.0), (darlington.surface("flat"), 1000.0)]
    for surf, s in cases:
        q = surf.local_data(s)
        Oz = f(q[IDX["Omega_z"]])
        assert abs(f(q[IDX["Omega_x"]])) < 1e-12
        k = surf.kinematics(q, n, chi, u, v)
        xi = chi
        s_dot = (u * math.cos(xi) - v * math.sin(xi)) / (1 - n * Oz)
        assert f(k.s_dot) == pytest.approx(s_dot, rel=1e-12)
        assert f(k.n_dot) == pytest.approx(u * math.sin(xi) + v * math.cos(xi), rel=1e-12)
        assert wz + f(k.chi_dot_minus_omega_z) == pytest.approx(wz - Oz * s_dot, rel=1e-12)
        assert wz + f(k.xi_dot_minus_omega_z) == pytest.approx(wz - Oz * s_dot, rel=1e-12)


def test_inside_of_left_turn_shortens_path(darlington):
    surf = darlington.surface("flat")
    q = surf.local_data(506.0)
    assert f(q[IDX["Omega_z"]]) < 0  # left turns about the downward m axis
    inside = f(surf.kinematics(q, -5.0, 0.0, 60.0, 0.0).s_dot)
    outside = f(surf.kinematics(q, 5.0, 0.0, 60.0, 0.0).s_dot)
    assert inside > 60.0 > outside


def test_roll_pitch_rates_on_crest_and_banked_turn():
    surf = circle(100.0, bank=math.radians(20.0))
    q = surf.local_data(5.0)
    k = surf.kinematics(q, 0.0, 0.0, 50.0, 0.0)
    # frame angular velocity Omega s_dot about n (body y) is the pitch rate; no roll on a constant bank
    assert f(k.omega_y) == pytest.approx(f(q[IDX["Omega_y"]]) * 50.0, rel=1e-12)
    assert f(k.omega_x) == pytest.approx(0.0, abs=1e-14)


def test_gravity_signs(darlington):
    level = circle(1e4)
    gv = level.gravity(level.local_data(3.0), 0.0, 0.3, 9.81)
    assert (f(gv.G_x), f(gv.G_y), f(gv.G_z)) == pytest.approx((0.0, 0.0, 9.81), abs=1e-12)
    beta = math.radians(25.0)
    banked = circle(200.0, bank=beta)
    gv = banked.gravity(banked.local_data(3.0), 0.0, 0.0, 9.81)
    # road rises to the right: gravity pulls the car down-slope to its left (-y) and into the road
    assert f(gv.G_y) == pytest.approx(-9.81 * math.sin(beta), rel=1e-12)
    assert f(gv.G_z) == pytest.approx(9.81 * math.cos(beta), rel=1e-12)
    assert f(gv.G_x) == pytest.approx(0.0, abs=1e-12)
    # climbing (mu > 0) gravity pulls backwards
    surf = darlington.surface("curved")
    s = np.linspace(0, surf.length, 400, endpoint=False)
    mu = surf.local_data_grid(s)[IDX["mu"]]
    i = int(np.argmax(mu))
    gv = surf.gravity(surf.local_data(s[i]), 0.0, 0.0)
    assert f(gv.G_x) == pytest.approx(-9.81 * math.sin(mu[i]), rel=1e-3) and mu[i] > 0.01


def test_reverse_twice_and_same_road(darlington):
    surf = darlington.surface("curved")
    rev = darlington.surface("curved", direction="reverse")
    twice = rev.reversed()
    s = np.linspace(0, surf.length, 97, endpoint=False)
    np.testing.assert_allclose(twice.local_data_grid(s), surf.local_data_grid(s), rtol=1e-12, atol=1e-15)
    L = surf.length
    for ss, n in [(100.0, 3.0), (700.0, -6.0), (1650.0, 7.0)]:
        np.testing.assert_allclose(rev.position(L - ss, -n), surf.position(ss, n), atol=1e-6)
    q, qr = surf.local_data_grid(s), rev.local_data_grid((L - s) % L)
    for name, sign in [("Omega_x", 1), ("Omega_y", 1), ("Omega_z", -1), ("dOmega_x", -1), ("dOmega_z", 1)]:
        np.testing.assert_allclose(qr[IDX[name]], sign * q[IDX[name]], atol=1e-10)
    for name, sign in [("a2", 1), ("a3", -1), ("a4", 1), ("mu", -1), ("phi", -1)]:
        np.testing.assert_allclose(qr[IDX[name]], sign * q[IDX[name]], atol=1e-12)
    assert rev.params.turns == 1.0


def test_mirror_is_table_a1(darlington):
    surf = darlington.surface("curved")
    mir = surf.mirrored()
    s = np.linspace(0, surf.length, 97, endpoint=False)
    q, qm = surf.local_data_grid(s), mir.local_data_grid(s)
    table = {"Omega_x": -1, "Omega_y": 1, "Omega_z": -1, "dOmega_x": -1, "dOmega_y": 1, "dOmega_z": -1}
    table.update({"a2": 1, "a3": -1, "da2": 1, "da3": -1, "phi": -1, "mu": 1})
    for name, sign in table.items():
        np.testing.assert_allclose(qm[IDX[name]], sign * q[IDX[name]], atol=1e-12)
    p, pm = surf.position(s, 3.0), mir.position(s, -3.0)
    np.testing.assert_allclose(pm, p * [1, -1, 1], atol=1e-9)
    np.testing.assert_allclose(mir.mirrored().local_data_grid(s), q, atol=1e-15)


@pytest.mark.slow
def test_paper_truncation_against_exact(darlington):
    """How far eqs. (29)-(39) are from the exact geometry on Darlington (printed, and bounded)."""
    exact = darlington.surface("curved")
    paper = darlington.surface("curved", approximation="paper")
    rng = np.random.default_rng(1)
    N = 400
    s = rng.uniform(0, exact.length, N)
    n = rng.uniform(-7.5, 7.5, N)
    chi = rng.uniform(-0.1, 0.1, N)
    u, v = 70.0, rng.uniform(-2, 2, N)
    out = {}
    for name, surf in (("exact", exact), ("paper", paper)):
        Q = surf.local_data_grid(s)
        rows = []
        for i in range(N):
            k = surf.kinematics(Q[:, i], n[i], chi[i], u, v[i])
            g = surf.gravity(Q[:, i], n[i], chi[i])
            rows.append([f(k.s_dot), f(k.n_dot), f(k.chi_dot_minus_omega_z), f(k.omega_x), f(k.omega_y), f(g.G_y)])
        out[name] = np.array(rows)
    diff = np.abs(out["paper"] - out["exact"]).max(axis=0)
    scale = np.abs(out["exact"]).max(axis=0)
    labels = ["s_dot", "n_dot", "chi_dot-wz", "omega_x", "omega_y", "G_y"]
    print("\npaper (29)-(39) vs exact on Darlington, max |diff| / max |exact|:")
    for lab, d, sc in zip(labels, diff, scale):
        print(f"  {lab:11s} {d:.3e} / {sc:.3e} = {d / sc:.2e}")
    rel = diff / scale
    assert np.all(rel > 0)  # the truncation is not the exact geometry ...
    # close for s_dot, n_dot; the roll rate differs most (eq. 33 drops d_nn m, so n_dot rolls nothing)
    assert rel[0] < 1e-3 and rel[1] < 1e-2 and rel[2] < 5e-2
    assert rel[3] < 0.5 and rel[4] < 0.3 and rel[5] < 5e-2  # G_y: eq. (37) drops (d_n m)^2 in I22


def test_paper_equals_exact_on_a_level_flat_circle():
    exact = circle(90.0)
    paper = exact.with_approximation("paper")
    q = exact.local_data(12.0)
    for args in [(3.0, 0.1, 60.0, 1.5), (-4.0, -0.2, 40.0, -2.0)]:
        ke, kp = exact.kinematics(q, *args), paper.kinematics(q, *args)
        for name in ("s_dot", "n_dot", "chi_dot_minus_omega_z", "omega_x", "omega_y", "xi"):
            assert f(getattr(kp, name)) == pytest.approx(f(getattr(ke, name)), rel=1e-12, abs=1e-14)
