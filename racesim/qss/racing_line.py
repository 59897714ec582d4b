"""A minimum-curvature line across the track: the lateral offset ``n(s)`` a quasi-steady guess runs on.

The lap's fastest line is close to the line of least curvature within the track (the classic
racing-line heuristic; Braghin et al. 2008, Heilmeier et al. 2019). On the plan-view ribbon the
curvature of the line ``n(s)`` about the downward axis is, to first order in ``n``::

    kappa(s) = Omega_z(s) + n''(s) + Omega_z(s)^2 n(s)

(``Omega_z`` the centre line's curvature, rad/m, negative in left turns; ``n`` positive right, m;
MODEL_NOTES §1 and :mod:`racesim.surfaces.base`). On ``N`` equal stations ``h`` apart (periodic
second differences) the line minimises ``sum kappa_i^2`` with every station inside the track less
a ``margin`` (m, the car's half track plus a clearance) on both sides: a linear least-squares
problem with bounds, solved by projected Newton steps on the sparse normal equations
(:func:`bounded_least_squares`: about 0.1 s for a 7 km circuit at 5 m stations). Where the track is narrower than twice the margin the line
keeps to the middle.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu


def minimum_curvature_line(surface: Any, s: np.ndarray, margin: float) -> np.ndarray:
    """Lateral offsets ``n`` (m) at the equally spaced stations ``s`` (m) of a closed lap on ``surface``."""
    s = np.asarray(s, dtype=float)
    N = s.size
    h = surface.length / N
    names = list(surface.local_data_names)
    omega = np.asarray(surface.local_data_grid(s), dtype=float)[names.index("Omega_z")]
    left = np.array([float(surface.half_width_left(x)) for x in s])
    right = np.array([float(surface.half_width_right(x)) for x in s])
    lo, hi = -left + margin, right - margin
    narrow = lo >= hi
    lo[narrow] = hi[narrow] = 0.5 * (right[narrow] - left[narrow])
    idx = np.arange(N)
    second = sp.csr_matrix(
        (np.tile([1.0, -2.0, 1.0], N) / h**2, (np.repeat(idx, 3), np.stack([idx - 1, idx, idx + 1], 1).ravel() % N)),
        shape=(N, N),
    )
    A = (second + sp.diags(omega**2)).tocsr()
    return bounded_least_squares(A, -omega, lo, hi)


def bounded_least_squares(
    A: sp.spmatrix, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float = 1e-12
) -> np.ndarray:
    """``argmin |A x - b|^2`` over ``lo <= x <= hi`` by projected Newton steps (Bertsekas 1982).

    Each step solves the normal equations on the variables off their bounds (a sparse factorisation of
    a banded matrix) and projects back onto the box with a backtracking (Armijo) search along the
    projection arc; bounds whose gradient points outward are held. The box is met exactly, which an
    interior method only approaches.
    """
    H = (A.T @ A).tocsc()
    c = A.T @ b
    x = np.clip(np.zeros(A.shape[1]), lo, hi)

    def cost(v: np.ndarray) -> float:
        r = A @ v - b
        return float(r @ r)

    f = cost(x)
    for _ in range(MAX_STEPS):
        grad = H @ x - c
        held = ((x <= lo) & (grad > 0)) | ((x >= hi) & (grad < 0))
        free = np.flatnonzero(~held)
        step = np.zeros_like(x)
        if free.size:
            step[free] = -splu(H[free][:, free].tocsc()).solve(grad[free])
        alpha, improved = 1.0, False
        while alpha > 1e-12:
            trial = np.clip(x + alpha * step, lo, hi)
            f_trial = cost(trial)
            if f_trial <= f - 1e-4 * 2.0 * float(grad @ (x - trial)):
                improved = True
                break
            alpha *= 0.5
        if not improved:
            break
        change = np.abs(trial - x).max()
        x, f = trial, f_trial
        if change <= tol * max(1.0, np.abs(x).max()):
            break
    return x


#: most projected Newton steps of :func:`bounded_least_squares`
MAX_STEPS = 200
