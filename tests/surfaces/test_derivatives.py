"""Finite-difference checks of every derivative against the explicit embedding x_P = x_C + n n + m m."""

from __future__ import annotations

import numpy as np
import pytest

from racesim.surfaces.local_data import LOCAL_DATA_NAMES

POINTS = [(250.0, 3.0), (700.0, 6.5), (705.0, -6.0), (1300.0, 2.0), (1700.0, 7.0), (1850.0, -4.0), (2094.0, 5.0)]


def _inertial(surface, s, vec):
    return surface.frame(s)[0] @ np.asarray(vec, float).ravel()


def _geo(surface, s, n):
    q = surface.local_data(s)
    return surface.geometry(q, n)


@pytest.mark.parametrize("s,n", POINTS)
def test_first_and_second_derivatives(darlington, s, n):
    surf = darlington.surface("curved")
    g = _geo(surf, s, n)
    hs, hn = 1e-3, 1e-4

    def x(ss, nn):
        return surf.position(ss, nn)[0]

    fd_s = (x(s + hs, n) - x(s - hs, n)) / (2 * hs)
    fd_n = (x(s, n + hn) - x(s, n - hn)) / (2 * hn)
    np.testing.assert_allclose(_inertial(surf, s, g.d_s), fd_s, atol=1e-7)
    np.testing.assert_allclose(_inertial(surf, s, g.d_n), fd_n, atol=1e-7)

    def ds_vec(ss, nn):
        return _inertial(surf, ss, _geo(surf, ss, nn).d_s)

    def dn_vec(ss, nn):
        return _inertial(surf, ss, _geo(surf, ss, nn).d_n)

    fd_ss = (ds_vec(s + hs, n) - ds_vec(s - hs, n)) / (2 * hs)
    fd_sn = (ds_vec(s, n + hn) - ds_vec(s, n - hn)) / (2 * hn)
    fd_ns = (dn_vec(s + hs, n) - dn_vec(s - hs, n)) / (2 * hs)
    fd_nn = (dn_vec(s, n + hn) - dn_vec(s, n - hn)) / (2 * hn)
    np.testing.assert_allclose(_inertial(surf, s, g.d_ss), fd_ss, atol=2e-8)
    np.testing.assert_allclose(_inertial(surf, s, g.d_sn), fd_sn, atol=2e-8)
    np.testing.assert_allclose(_inertial(surf, s, g.d_sn), fd_ns, atol=2e-8)
    np.testing.assert_allclose(_inertial(surf, s, g.d_nn), fd_nn, atol=2e-8)
    # the full second derivative straight from positions, too
    fd2 = (x(s + 0.5, n) - 2 * x(s, n) + x(s - 0.5, n)) / 0.25
    np.testing.assert_allclose(_inertial(surf, s, g.d_ss), fd2, atol=1e-6)


@pytest.mark.parametrize("s,n", POINTS)
def test_normal_and_fundamental_forms(darlington, s, n):
    surf = darlington.surface("curved")
    g = _geo(surf, s, n)
    d_s, d_n, e_m = (np.asarray(v, float).ravel() for v in (g.d_s, g.d_n, g.e_m))
    assert abs(np.linalg.norm(e_m) - 1) < 1e-14
    assert abs(e_m @ d_s) < 1e-13 and abs(e_m @ d_n) < 1e-13
    assert e_m[2] > 0.99  # down, along m
    np.testing.assert_allclose([float(g.I11), float(g.I12), float(g.I22)], [d_s @ d_s, d_s @ d_n, d_n @ d_n])
    # II from the normal's derivatives (Weingarten): II_ij = -d_i e_m . d_j x_P
    h = 1e-3
    em = [np.asarray(_inertial(surf, ss, _geo(surf, ss, nn).e_m)) for ss, nn in [(s + h, n), (s - h, n)]]
    de_s = (em[0] - em[1]) / (2 * h)
    em = [np.asarray(_inertial(surf, s, _geo(surf, s, nn).e_m)) for nn in (n + h, n - h)]
    de_n = (em[0] - em[1]) / (2 * h)
    Ds, Dn = _inertial(surf, s, d_s), _inertial(surf, s, d_n)
    np.testing.assert_allclose(float(g.II11), -de_s @ Ds, atol=1e-8)
    np.testing.assert_allclose(float(g.II12), -de_s @ Dn, atol=1e-8)
    np.testing.assert_allclose(float(g.II12), -de_n @ Ds, atol=1e-8)
    np.testing.assert_allclose(float(g.II22), -de_n @ Dn, atol=1e-8)


def test_local_data_derivatives_and_symbolic(darlington):
    import casadi as ca

    surf = darlington.surface("curved")
    idx = {k: i for i, k in enumerate(LOCAL_DATA_NAMES)}
    s = np.array([150.0, 600.0, 690.0, 1290.0, 1790.0, 2090.0])
    h = 1e-3
    qp, qm, q0 = (surf.local_data_grid(s + d) for d in (h, -h, 0.0))
    fd = (qp - qm) / (2 * h)
    for name in ("Omega_x", "Omega_y", "Omega_z", "a2", "a3", "a4", "da2", "da3", "da4"):
        np.testing.assert_allclose(q0[idx["d" + name]], fd[idx[name]], rtol=1e-5, atol=1e-12)
    # symbolic MX evaluation equals the numeric one, also beyond one lap
    x = ca.MX.sym("s")
    f = ca.Function("q", [x], [surf.local_data(x)])
    np.testing.assert_allclose(np.asarray(f(s[2] + 2 * surf.length)).ravel(), q0[:, 2], rtol=1e-12, atol=1e-15)
    # Omega from the frame: dt/ds = Oz n - Oy m, dn/ds = -Oz t + Ox m (eq. 2/4)
    R = surf.frame([s[1] - h, s[1] + h])
    dR = (R[1] - R[0]) / (2 * h)
    Rm = surf.frame(s[1])[0]
    S = Rm.T @ dR
    np.testing.assert_allclose([S[2, 1], S[0, 2], S[1, 0]], q0[:3, 1], atol=1e-9)


def test_c2_across_start_line(darlington):
    surf = darlington.surface("curved")
    eps = 1e-7
    a = surf.local_data_grid(np.array([surf.length - eps, 0.0, eps]))
    np.testing.assert_allclose(a[:, 0], a[:, 1], atol=1e-9)
    np.testing.assert_allclose(a[:, 2], a[:, 1], atol=1e-9)
