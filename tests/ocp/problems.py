"""Small lap problems with known solutions for the OCP backend tests.

Periodic linear-quadratic tracking on a lap of length L (omega = 2 pi / L):
    x' = -a x + u,   min ∮ (x - sin(omega s))^2 + r u^2 ds.
Fourier modes decouple (x = G u, G(i w) = 1/(i w + a)); per mode the optimum is
U = conj(G) Y / (|G|^2 + r), so only the omega mode is excited and
    x = c sin(omega s),  c = 1 / (1 + k),  k = r (omega^2 + a^2),
    u = x' + a x = c (omega cos(omega s) + a sin(omega s)),
    J = (L/2) [(1 - c)^2 + r c^2 (omega^2 + a^2)] = (L/2) k / (1 + k).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from racesim.core.variables import Variable, VariableSet
from racesim.ocp.problem import LapProblem


def analytic_lq(L: float, a: float, r: float) -> dict[str, float]:
    om = 2 * np.pi / L
    k = r * (om**2 + a**2)
    c = 1.0 / (1.0 + k)
    return {"c": c, "J": 0.5 * L * k / (1.0 + k), "omega": om}


def _sym(nx: int, nz: int, nu: int, nq: int, np_: int):
    return (ca.SX.sym("x", nx), ca.SX.sym("xd", nx), ca.SX.sym("z", nz), ca.SX.sym("u", nu), ca.SX.sym("q", nq),
            ca.SX.sym("p", np_))  # fmt: skip


def lq_problem(L: float = 10.0, a: float = 1.0, r: float = 0.5, *, dae: bool = False, time_state: bool = False,
               u_max: float = np.inf, target=None, x_nominal: float = 1.0) -> LapProblem:  # fmt: skip
    """The LQ tracking problem; ``dae``: cost and dynamics through an algebraic z = x^2 (implicit form);
    ``time_state``: adds a non-periodic t with t' = 1 + x^2 (t(L) = L (1 + c^2/2)); ``target``: q(s) override."""
    om = 2 * np.pi / L
    target = target or (lambda s: np.sin(om * np.asarray(s)))
    states = VariableSet().add(Variable("x", "-", "tracking state", nominal=x_nominal))
    if time_state:
        states.add(Variable("t", "s", "time-like state", nominal=L))
    controls = VariableSet().add(Variable("u", "-", "control", nominal=1.0, upper=u_max, lower=-u_max))
    algebraics = VariableSet()
    if dae:
        algebraics.add(Variable("z", "-", "x squared", nominal=1.0))
    nx, nz = len(states), len(algebraics)
    x, xd, z, u, q, p = _sym(nx, nz, 1, 1, 2)
    a_, r_ = p[0], p[1]
    rows = []
    if dae:
        # (1 + z) x' = (1 + x^2)(-a x + u) with z = x^2: implicit in x', z inside the dynamics
        rows.append((1 + z[0]) * xd[0] - (1 + x[0] ** 2) * (-a_ * x[0] + u[0]))
    else:
        rows.append(xd[0] + a_ * x[0] - u[0])
    if time_state:
        rows.append(xd[1] - (1 + x[0] ** 2))
    if dae:
        rows.append(z[0] - x[0] ** 2)
        L_int = z[0] - 2 * x[0] * q[0] + q[0] ** 2 + r_ * u[0] ** 2
    else:
        L_int = (x[0] - q[0]) ** 2 + r_ * u[0] ** 2
    F = ca.Function("dae", [x, xd, z, u, q, p], [ca.vertcat(*rows)])
    path = ca.Function("path", [x, z, u, q, p], [ca.vertcat(x[0] - q[0])])
    cost = ca.Function("cost", [x, z, u, q, p], [L_int])
    outputs = ca.Function("outputs", [x, z, u, q, p], [ca.vertcat(x[0] - q[0], u[0] ** 2)])
    return LapProblem(
        states=states,
        controls=controls,
        algebraics=algebraics,
        dae=F,
        path=path,
        path_names=("error",),
        path_lower=np.array([-10.0]),
        path_upper=np.array([10.0]),
        path_nominal=np.array([1.0]),
        cost=cost,
        local_data=lambda s: np.atleast_2d(target(s)),
        length=L,
        parameters=np.array([a, r]),
        residual_nominal=np.ones(nx + nz) * np.array([x_nominal] + [L] * (nx - 1) + [1.0] * nz)[: nx + nz],
        non_periodic={"t": 0.0} if time_state else {},
        outputs=outputs,
        output_names=("error", "u2"),
    )
