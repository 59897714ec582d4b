"""Time-varying LQR gains along a recorded lap, from the simulator's own model (no second model).

The plant is the simulator's ODE ``x_dot = F(x, a(x, T))`` (:class:`racesim.model.stepper.StageSolver`
with the actuator :class:`racesim.model.actuator.Actuator` in slips mode) written in distance,
``dx/ds = F / s_dot`` (eq. 23), for the error ``e = x - x_ref(s)`` of the eleven states other than
``s`` (references are looked up at the car's own ``s``, so there is no distance error). Linearised
at each reference row ``k`` in the targets ``T = (steer, kappa_fr, kappa_fl, kappa_rr, kappa_rl)``
(feed-forward rates held at the reference's):

``de/ds = A_k e + B_k dT``; exact zero-order-hold discretisation over ``ds_k`` (matrix exponential of
``[[A, B], [0, 0]] ds_k``); the periodic discrete Riccati recursion run backward over ``laps`` laps,
``K_k = (R ds + B_d' P B_d)^-1 B_d' P A_d``, ``P <- Q ds + A_d' P (A_d - B_d K_k)``, gives the feedback
``dT = -K(s) e``.

Symbols: ``Q`` (per metre) weights on the state errors, ``R`` (per metre) on the target corrections.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from racesim.chassis import CORNERS

#: the LQR's inputs: corrections of these actuator targets
INPUTS = ("steer", *(f"kappa_{c}" for c in CORNERS))


def linearise(
    model: Any, actuator: Any, x_ref: np.ndarray, t_ref: np.ndarray, fz_ref: np.ndarray, newton_iterations: int = 6
) -> tuple[np.ndarray, np.ndarray]:
    """``A`` (N x 11 x 11), ``B`` (N x 11 x 5) of ``dx/ds`` at the reference rows.

    ``x_ref`` (N x 12) simulator states, ``t_ref`` (N x len(actuator.target_names)) targets,
    ``fz_ref`` (N x 4) loads (N, negative) as the Newton solve's start.
    """
    from racesim.model.stepper import StageSolver

    stage = StageSolver(model, newton_iterations)
    nx, nt = stage.nx, len(actuator.target_names)
    X = ca.SX.sym("x", nx)
    T = ca.SX.sym("T", nt)
    Q = ca.SX.sym("q", stage.nq)
    QS = ca.SX.sym("qs", stage.nq)
    W0 = ca.SX.sym("w0", 7)
    zeros = ca.SX.zeros(4)
    u, _ = actuator.fn(X, zeros, zeros, zeros, T)
    xdot = stage.fn(X, u, Q, QS, W0)[0]
    g = xdot[1:] / xdot[0]
    idx = [actuator.target_names.index(k) for k in INPUTS]
    Tin = ca.vertcat(*[T[i] for i in idx])
    jac = ca.Function("replay_lin", [X, T, Q, QS, W0], [ca.jacobian(g, X[1:]), ca.jacobian(g, Tin)])
    n = len(x_ref)
    q = np.asarray(model.local_data(x_ref[:, 0]))
    nq = stage.nq
    w0 = np.c_[np.zeros((n, 3)), fz_ref]
    A, B = jac.map(n)(x_ref.T, t_ref.T, q[:nq], q[nq:], w0.T)
    A = np.asarray(A).reshape(nx - 1, n, nx - 1).transpose(1, 0, 2)
    B = np.asarray(B).reshape(nx - 1, n, len(INPUTS)).transpose(1, 0, 2)
    return A, B


def _expm_fn(size: int, squarings: int = 10, order: int = 8) -> ca.Function:
    """Matrix exponential by scaling and squaring of a Taylor polynomial (CasADi, no BLAS threads)."""
    M = ca.SX.sym("M", size, size)
    X = M / 2.0**squarings
    E, term = ca.SX.eye(size), ca.SX.eye(size)
    for k in range(1, order + 1):
        term = ca.mtimes(term, X) / k
        E = E + term
    for _ in range(squarings):
        E = ca.mtimes(E, E)
    return ca.Function("expm", [M], [E])


def _riccati_step(
    P: np.ndarray, Ad: np.ndarray, Bd: np.ndarray, Q: np.ndarray, R: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One backward Riccati step ``(P, A_d, B_d, Q, R) -> (K, P_prev)`` (numpy: about 20 us at 11 x 5,
    where a CasADi Function call took 1.3 ms)."""
    bp = Bd.T @ P
    K = np.linalg.solve(R + bp @ Bd, bp @ Ad)
    Pn = Q + Ad.T @ P @ (Ad - Bd @ K)
    return K, 0.5 * (Pn + Pn.T)


def periodic_gains(
    A: np.ndarray, B: np.ndarray, ds: np.ndarray, Q: np.ndarray, R: np.ndarray, laps: int = 3
) -> np.ndarray:
    """Gains ``K`` (N x 5 x 11) of the periodic discrete LQR (module docstring); ``ds[k]`` row k to k+1 (m)."""
    n, nx, nu = B.shape
    M = np.zeros((n, nx + nu, nx + nu))
    M[:, :nx, :nx], M[:, :nx, nx:] = A, B
    M *= ds[:, None, None]
    E = np.asarray(_expm_fn(nx + nu).map(n)(np.hstack(list(M)))).reshape(nx + nu, n, nx + nu).transpose(1, 0, 2)
    Ad, Bd = E[:, :nx, :nx], E[:, :nx, nx:]
    P = Q * ds.mean()
    K = np.zeros((n, nu, nx))
    for _ in range(laps):
        for k in range(n - 1, -1, -1):
            K[k], P = _riccati_step(P, Ad[k], Bd[k], Q * ds[k], R * ds[k])
    return K
