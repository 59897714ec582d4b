"""LGR points, weights, differentiation and integration matrices against exact polynomial calculus."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import legendre as leg
from numpy.polynomial import polynomial as npoly

from racesim.ocp import lgr

DEGREES = [1, 2, 3, 4, 5, 7, 10, 12]


@pytest.mark.parametrize("N", DEGREES)
def test_points_are_roots_of_legendre_sum(N: int) -> None:
    tau = lgr.points(N)
    assert tau[0] == -1.0 and np.all(np.diff(tau) > 0) and tau[-1] < 1.0
    c = np.zeros(N + 1)
    c[N - 1] = c[N] = 1.0
    ref = np.sort(np.real(leg.legroots(c))) if N > 1 else np.array([-1.0])
    np.testing.assert_allclose(tau, ref, atol=1e-13)
    np.testing.assert_allclose(leg.legval(tau, c), 0.0, atol=1e-12)


@pytest.mark.parametrize("N", DEGREES)
def test_quadrature_exact_to_degree_2N_minus_2(N: int) -> None:
    tau, w = lgr.points(N), lgr.quadrature_weights(N)
    assert w.sum() == pytest.approx(2.0, abs=1e-13)
    assert w[0] == pytest.approx(2.0 / N**2, abs=1e-15)
    rng = np.random.default_rng(N)
    for deg in range(2 * N - 1):
        c = rng.normal(size=deg + 1)
        exact = npoly.polyval(1.0, npoly.polyint(c)) - npoly.polyval(-1.0, npoly.polyint(c))
        assert w @ npoly.polyval(tau, c) == pytest.approx(exact, abs=1e-12 * (1 + abs(exact)))
    # and not exact at degree 2N - 1 (Radau has one fixed node): P_{2N-1} integrates to 0
    c = np.zeros(2 * N)
    c[-1] = 1.0
    assert abs(w @ leg.legval(tau, c)) > 1e-3


@pytest.mark.parametrize("N", DEGREES)
def test_differentiation_exact_up_to_degree_N(N: int) -> None:
    D = lgr.differentiation_matrix(N)
    assert D.shape == (N, N + 1)
    nodes, tau = lgr.nodes(N), lgr.points(N)
    rng = np.random.default_rng(100 + N)
    for deg in range(N + 1):
        c = rng.normal(size=deg + 1)
        np.testing.assert_allclose(D @ npoly.polyval(nodes, c), npoly.polyval(tau, npoly.polyder(c)), atol=1e-10)
    # a degree N+1 polynomial is not differentiated exactly
    c = np.zeros(N + 2)
    c[-1] = 1.0
    assert np.abs(D @ npoly.polyval(nodes, c) - npoly.polyval(tau, npoly.polyder(c))).max() > 1e-6


@pytest.mark.parametrize("N", DEGREES)
def test_integration_matrix_inverts_differentiation(N: int) -> None:
    A = lgr.integration_matrix(N)
    np.testing.assert_allclose(A[-1], lgr.quadrature_weights(N), atol=1e-12)
    D = lgr.differentiation_matrix(N)
    # integrating the derivative of a degree-N polynomial gives back its node values minus X(-1)
    rng = np.random.default_rng(200 + N)
    X = npoly.polyval(lgr.nodes(N), rng.normal(size=N + 1))
    np.testing.assert_allclose(A @ (D @ X), X[1:] - X[0], atol=1e-10)


def test_lagrange_matrix_reproduces_polynomials() -> None:
    nodes = lgr.nodes(5)
    at = np.array([-1.0, -0.3, 0.123, 1.0, nodes[2]])
    c = np.arange(1.0, 7.0)
    np.testing.assert_allclose(
        lgr.lagrange_matrix(nodes, at) @ npoly.polyval(nodes, c), npoly.polyval(at, c), atol=1e-12
    )
