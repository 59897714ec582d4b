"""hp mesh refinement (Patterson, Hager & Rao 2015, as in GPOPS-II; MODEL_NOTES §7).

Error estimate on interval ``k`` of degree ``N`` (length ``h``), with ``M = N + 1``:

1. interpolate the solution's state polynomial (degree ``N``) at the ``M`` LGR points of degree ``M``
   and at ``+1`` (``X(tau^M_j)``), and the controls/algebraics (degree ``N - 1``) at the ``M`` points;
2. **implicit DAE**: the dynamics are ``F(x, x', z, u, q, p) = 0``, so at every new point the
   state derivative and the algebraic variables are *solved for*: Newton on ``F = 0`` in the
   unknowns ``(x', z)`` with ``x``, ``u`` (interpolated) and ``q(s)`` (evaluated) fixed, started from
   the derivative of the state polynomial and the interpolated ``z``. This needs ``dF/d(x', z)``
   nonsingular, i.e. an index-1 DAE (true of the lap model: its loads are algebraic equations and
   the roll/pitch-rate terms make only the mass matrix non-diagonal). Points where Newton fails to
   converge fall back to the polynomial's derivative (the estimate is then conservative: it
   reports the collocation defect);
3. integrate with the degree-``M`` LGR integration matrix ``A``:
   ``X_hat(tau_{j+1}) = X(-1) + (h/2) sum_l A_jl x'(tau_l)``;
4. ``e_i = max_j |X_hat_ij - X_ij| / (1 + max_j |X_ij|)`` per state, in *scaled* units (each state
   divided by its nominal, so the ``1 +`` acts on order-one numbers); ``e_k = max_i e_i``.

Update: if ``e_k > tol``, ``P = ceil(log(e_k/tol) / log(N))``; the degree becomes ``N + P`` if that is
``<= N_max``, otherwise the interval is split into ``max(ceil((N + P)/N_min), 2)`` equal parts of
degree ``N_min``. Intervals with ``e_k <= tol`` are kept.
"""

from __future__ import annotations

import math

import attrs
import casadi as ca
import numpy as np

from racesim.ocp import lgr
from racesim.ocp.mesh import Mesh
from racesim.ocp.problem import LapProblem


@attrs.frozen
class MeshRefinement:
    """Refine the mesh until the relative collocation error is below ``tol``."""

    tol: float = 1e-4
    min_degree: int = 3
    max_degree: int = 10
    max_passes: int = 8
    newton_iterations: int = 20


def _newton_function(problem: LapProblem) -> ca.Function:
    nx, nz = problem.nx, problem.nz
    x = ca.SX.sym("x", nx)
    y = ca.SX.sym("y", nx + nz)
    u = ca.SX.sym("u", problem.nu)
    q = ca.SX.sym("q", problem.dae.size1_in(4))
    p = ca.SX.sym("p", problem.dae.size1_in(5))
    F = problem.dae(x, y[:nx], y[nx:], u, q, p)
    return ca.Function("dae_newton", [x, y, u, q, p], [F, ca.jacobian(F, y)])


def interval_errors(problem: LapProblem, mesh: Mesh, X: np.ndarray, U: np.ndarray, Z: np.ndarray,
                    parameters: np.ndarray, *, newton_iterations: int = 20) -> np.ndarray:  # fmt: skip
    """Relative error ``e_k`` of every interval (see module docstring); X, U, Z unscaled."""
    nx, nz = problem.nx, problem.nz
    xn = problem.states.nominal()[:, None]
    rn = np.asarray(problem.residual_nominal, dtype=float).reshape(-1, 1)
    fun = _newton_function(problem)
    off = mesh.offsets
    errors = np.zeros(mesh.intervals)
    for N in np.unique(mesh.degrees):
        N = int(N)
        ks = np.flatnonzero(mesh.degrees == N)
        M = N + 1
        nodesN, ptsN = lgr.nodes(N), lgr.points(N)
        nodesM, ptsM = lgr.nodes(M), lgr.points(M)
        Lx = lgr.lagrange_matrix(nodesN, nodesM)  # (M+1, N+1)
        Lu = lgr.lagrange_matrix(ptsN, ptsM)  # (M, N)
        Dx = lgr.lagrange_matrix(nodesN, ptsM) @ lgr.differentiation_matrix_full(nodesN)  # (M, N+1)
        A = lgr.integration_matrix(M)  # (M, M)
        idx_x = off[ks][:, None] + np.arange(N + 1)[None, :]  # (Kg, N+1)
        idx_u = off[ks][:, None] + np.arange(N)[None, :]
        h = mesh.h[ks]
        Xk = X[:, idx_x]  # (nx, Kg, N+1)
        Xi = np.einsum("vki,ji->vkj", Xk, Lx)  # (nx, Kg, M+1)
        dXi = np.einsum("vki,ji->vkj", Xk, Dx) * (2.0 / h)[None, :, None]  # (nx, Kg, M)
        Ui = np.einsum("vki,ji->vkj", U[:, idx_u], Lu) if problem.nu else np.zeros((0, len(ks), M))
        Zi = np.einsum("vki,ji->vkj", Z[:, idx_u], Lu) if nz else np.zeros((0, len(ks), M))
        s_pts = (mesh.breaks[ks][:, None] + 0.5 * h[:, None] * (ptsM[None, :] + 1.0)).ravel()
        n_pts = s_pts.size
        q = np.asarray(problem.local_data(s_pts), dtype=float).reshape(-1, n_pts)
        xs = Xi[:, :, :M].reshape(nx, n_pts)
        us = Ui.reshape(problem.nu, n_pts)
        y = np.vstack([dXi.reshape(nx, n_pts), Zi.reshape(nz, n_pts)])
        y0 = y.copy()
        fmap = fun.map(n_pts)
        ok = np.zeros(n_pts, dtype=bool)
        for _ in range(newton_iterations):
            F, J = fmap(xs, y, us, q, parameters)
            F = np.asarray(F)
            res = np.abs(F / rn).max(axis=0)
            ok = res < 1e-10
            if ok.all():
                break
            Jb = np.asarray(J).reshape(nx + nz, n_pts, nx + nz).transpose(1, 0, 2)
            try:
                step = np.linalg.solve(Jb, -F.T[:, :, None])[:, :, 0].T
            except np.linalg.LinAlgError:
                break
            y = y + np.where(np.isfinite(step), step, 0.0)
        y = np.where(ok[None, :], y, y0)
        dX = y[:nx].reshape(nx, len(ks), M)
        Xhat = Xi[:, :, :1] + 0.5 * h[None, :, None] * np.einsum("vkl,jl->vkj", dX, A)  # (nx, Kg, M)
        diff = np.abs(Xhat - Xi[:, :, 1:]) / xn[:, :, None]
        scale = 1.0 + np.abs(Xi / xn[:, :, None]).max(axis=2)  # (nx, Kg)
        errors[ks] = (diff.max(axis=2) / scale).max(axis=0)
    return errors


def refine_mesh(mesh: Mesh, errors: np.ndarray, settings: MeshRefinement) -> Mesh:
    """The next mesh (PHR 2015 ph rule); returns ``mesh`` itself if every error is within tolerance."""
    if np.all(errors <= settings.tol):
        return mesh
    breaks = [mesh.breaks[0]]
    degrees: list[int] = []
    for k, e in enumerate(errors):
        N = int(mesh.degrees[k])
        a, b = mesh.breaks[k], mesh.breaks[k + 1]
        if e <= settings.tol:
            breaks.append(b)
            degrees.append(N)
            continue
        P = max(1, math.ceil(math.log(e / settings.tol) / math.log(max(N, 2))))
        if N + P <= settings.max_degree:
            breaks.append(b)
            degrees.append(N + P)
        else:
            parts = max(math.ceil((N + P) / settings.min_degree), 2)
            breaks.extend(np.linspace(a, b, parts + 1)[1:])
            degrees.extend([settings.min_degree] * parts)
    return Mesh(np.array(breaks), np.array(degrees))
