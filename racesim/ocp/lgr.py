"""Legendre-Gauss-Radau (LGR) points, weights and matrices on the reference interval [-1, 1].

MODEL_NOTES §7 (GPOPS-II, Patterson & Rao 2014). For degree ``N`` the collocation points are
``tau_1 = -1`` and the ``N - 1`` roots of ``P_{N-1} + P_N``; the state is also represented at the
non-collocated point ``tau_{N+1} = +1``. Everything here is plain numpy (numbers, not symbols).

Symbols
-------
==========  =====================================================================
``N``       degree: number of collocation points of one interval
``tau``     reference coordinate in [-1, 1] (dimensionless)
``v_i``     barycentric weights ``1 / prod_{j != i} (tau_i - tau_j)``
``D``       differentiation matrix, ``N x (N+1)``: ``dX/dtau(tau_k) = sum_i D_ki X_i``
``w``       quadrature weights, ``w_k = (1 - tau_k) / (N^2 P_{N-1}(tau_k)^2)``, ``w_1 = 2/N^2``
``A``       integration matrix, ``N x N``: ``X(tau_{k+1}) - X(-1) = sum_j A_kj f(tau_j)``
==========  =====================================================================
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre as leg


@lru_cache(maxsize=64)
def _points(N: int) -> tuple[float, ...]:
    if N < 1:
        raise ValueError(f"LGR degree must be >= 1, got {N}")
    if N == 1:
        return (-1.0,)
    c = np.zeros(N + 1)
    c[N - 1] = 1.0
    c[N] = 1.0
    roots = np.sort(np.real(leg.legroots(c)))
    roots[0] = -1.0  # exact root of P_{N-1} + P_N
    # polish the interior roots with Newton steps on P_{N-1} + P_N
    dc = leg.legder(c)
    for _ in range(3):
        roots[1:] -= leg.legval(roots[1:], c) / leg.legval(roots[1:], dc)
    return tuple(float(r) for r in roots)


def points(N: int) -> np.ndarray:
    """The ``N`` LGR collocation points (``tau_1 = -1``), ascending."""
    return np.array(_points(N))


def nodes(N: int) -> np.ndarray:
    """Collocation points plus the non-collocated end point ``+1`` (``N + 1`` entries)."""
    return np.append(points(N), 1.0)


def barycentric_weights(tau: np.ndarray) -> np.ndarray:
    """``v_i = 1 / prod_{j != i} (tau_i - tau_j)``."""
    tau = np.asarray(tau, dtype=float)
    diff = tau[:, None] - tau[None, :]
    np.fill_diagonal(diff, 1.0)
    return 1.0 / np.prod(diff, axis=1)


def lagrange_matrix(tau: np.ndarray, at: np.ndarray) -> np.ndarray:
    """``M[k, i] = l_i(at_k)``: values at ``at`` of the Lagrange basis through ``tau`` (barycentric form)."""
    tau = np.asarray(tau, dtype=float)
    at = np.atleast_1d(np.asarray(at, dtype=float))
    v = barycentric_weights(tau)
    diff = at[:, None] - tau[None, :]
    exact = np.isclose(diff, 0.0, atol=1e-14, rtol=0.0)
    diff[exact] = 1.0
    terms = v[None, :] / diff
    M = terms / terms.sum(axis=1, keepdims=True)
    rows = exact.any(axis=1)
    M[rows] = exact[rows].astype(float)
    return M


def differentiation_matrix_full(tau: np.ndarray) -> np.ndarray:
    """Square matrix ``D_ki = (v_i/v_k)/(tau_k - tau_i)``, ``D_kk = -sum_{i != k} D_ki``."""
    tau = np.asarray(tau, dtype=float)
    v = barycentric_weights(tau)
    diff = tau[:, None] - tau[None, :]
    np.fill_diagonal(diff, 1.0)
    D = (v[None, :] / v[:, None]) / diff
    np.fill_diagonal(D, 0.0)
    np.fill_diagonal(D, -D.sum(axis=1))
    return D


@lru_cache(maxsize=64)
def _diff(N: int) -> np.ndarray:
    D = differentiation_matrix_full(nodes(N))[:N, :]
    D.setflags(write=False)
    return D


def differentiation_matrix(N: int) -> np.ndarray:
    """LGR differentiation matrix, ``N x (N+1)``: derivative at the collocation points of the
    polynomial through the ``N + 1`` nodes (MODEL_NOTES §7)."""
    return _diff(N)


def quadrature_weights(N: int) -> np.ndarray:
    """LGR weights on [-1, 1]; exact for polynomials of degree ``<= 2N - 2``."""
    tau = points(N)
    c = np.zeros(N)
    c[N - 1] = 1.0
    w = (1.0 - tau) / (N**2 * leg.legval(tau, c) ** 2)
    w[0] = 2.0 / N**2
    return w


def integration_matrix(N: int) -> np.ndarray:
    """LGR integration matrix ``A`` (``N x N``): row ``k`` integrates the degree-``N-1`` interpolant of
    ``f`` through the collocation points from ``-1`` to ``tau_{k+1}`` (the nodes 2..N and +1)."""
    tau = points(N)
    ends = nodes(N)[1:]
    A = np.zeros((N, N))
    for i in range(N):
        e = np.zeros(N)
        e[i] = 1.0
        c = leg.legfit(tau, e, N - 1) if N > 1 else np.array([1.0])
        A[:, i] = leg.legval(ends, leg.legint(c, lbnd=-1.0))
    return A
