"""Time steppers over the car-on-track equations of :mod:`racesim.model.car_on_track` (no second model).

The model is ``R(x, xdot, z, u, q(s), q_s(s)) = 0`` (eqs. 41-52, 23, 28, 15, A14), linear in
``xdot`` and nonlinear in the loads ``z``. Its rows split into

* **explicit** rows ``xdot_i = f_i(x, u)``: ``n`` (23), ``chi`` (15), ``delta``, ``delta_rate``,
  ``kappa_*`` (53)-(54), plus ``s_dot`` of (23) for the distance;
* **implicit** rows (47), (48), (49), (50), (51), (52), (A14): seven equations in the seven unknowns
  ``w = (du/dt, dv/dt, domega_z/dt, F_frz, F_flz, F_rrz, F_rlz)``; the roll and pitch rate
  derivatives ``d omega_x/dt``, ``d omega_y/dt`` (chain rule through ``n, chi, u, v``) couple them.

:class:`StageSolver` solves the implicit rows by a fixed number of Newton iterations written out
in CasADi SX (one compiled Function, warm-started from the previous loads), which turns the DAE
into an explicit ODE ``x_dot = f(x, u)`` for the simulator state
``(s, u, v, n, chi, omega_z, delta, delta_rate, kappa_fr, kappa_fl, kappa_rr, kappa_rl)``.
Fixed-step: classical RK4 on that ODE (:func:`rk4_step`), the loads solved at every stage.
Variable-step: :func:`idas_integrator`, CasADi IDAS on the semi-explicit index-1 DAE with ``w``
as algebraic variables.

Symbols: ``h`` time step (s), ``q``, ``q_s`` local track data and ``dq/ds``, ``p`` model parameters.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from racesim.chassis import CORNERS

#: Rows of the residual that are explicit in their own derivative.
EXPLICIT = ("n", "chi", "delta", "delta_rate", *(f"kappa_{c}" for c in CORNERS))
#: Implicit rows and the unknowns they are solved for.
IMPLICIT_ROWS = ("u", "v", "omega_z", "vertical", "roll", "pitch", "fourth")
ACCELERATIONS = ("u", "v", "omega_z")


class StageSolver:
    """Explicit ODE ``xdot = f(x, u)`` of the simulator state by a Newton solve of the implicit rows.

    ``fn(x[12], u[5], q[nq], q_s[nq], w0[7]) -> (xdot[12], w[7], residual_norm)``; ``w`` holds the
    three accelerations and the four loads (N, negative in contact). ``observe_fn`` takes the same inputs and
    adds the model's named outputs at the solved loads (one Function: their common terms computed once).
    """

    def __init__(self, model: Any, newton_iterations: int = 3) -> None:
        self.model = model
        self.names = model.sim_states.names
        self.nx = len(self.names)
        self.nu = len(model.controls)
        self.nq = model.nq
        self.newton_iterations = int(newton_iterations)
        self.fn, self.observe_fn = self._build()

    def ocp_x(self, xs: Any) -> Any:
        """OCP-layout state (``t`` = 0) from the simulator state."""
        return ca.vertcat(xs[1:], 0)

    def residual_parts(self, X: Any, U: Any, Q: Any, QS: Any) -> tuple[Any, Any, Any, Any, Any]:
        """Symbolic pieces: ``(A, W, r_implicit(A, W), xdot(A), s_dot)`` with A the accelerations."""
        model = self.model
        xd = dict(zip(self.names, [X[i] for i in range(self.nx)]))
        ocp_names = [n for n in model.states.names if n != "t"]
        XD = ca.SX.sym("xdot", len(ocp_names))
        Z = ca.SX.sym("z", 4)
        xdot = dict(zip(ocp_names, [XD[i] for i in range(len(ocp_names))]))
        xdot["t"] = ca.SX(1.0)
        xm = dict(xd)
        xm["t"] = ca.SX(0.0)
        eq = model.equations(xm, xdot, model.algebraics.unpack(Z), model.controls.unpack(U), Q, QS, model.parameters)
        res = eq["residual"]
        values = {}
        for name in EXPLICIT:
            # residual = xdot_i - f_i(x, u): f_i is minus the residual at xdot = 0
            values[name] = -ca.substitute(res[name], XD, ca.SX.zeros(XD.shape))
        A = ca.SX.sym("a", 3)
        for i, name in enumerate(ACCELERATIONS):
            values[name] = A[i]
        full = ca.vertcat(*[values[n] for n in ocp_names])
        r_imp = ca.vertcat(*[res[k] for k in IMPLICIT_ROWS])
        r_imp = ca.substitute(r_imp, XD, full)
        s_dot = eq["outputs"]["s_dot"]
        xs_dot = ca.vertcat(s_dot, full)
        return A, Z, r_imp, xs_dot, s_dot

    def _build(self) -> tuple[ca.Function, ca.Function]:
        """The stage Function and the same with the model's outputs (the observation a step starts with)."""
        X = ca.SX.sym("x", self.nx)
        U = ca.SX.sym("u", self.nu)
        Q = ca.SX.sym("q", self.nq)
        QS = ca.SX.sym("q_s", self.nq)
        W0 = ca.SX.sym("w0", 7)
        A, Z, r_imp, xs_dot, _ = self.residual_parts(X, U, Q, QS)
        Wv = ca.vertcat(A, Z)
        J = ca.jacobian(r_imp, Wv)
        newton = ca.Function("newton_step", [Wv, X, U, Q, QS], [Wv - ca.solve(J, r_imp), r_imp])
        w = W0
        for _ in range(self.newton_iterations):
            w, _r = newton(w, X, U, Q, QS)
        r_end = ca.Function("r", [Wv, X, U, Q, QS], [r_imp])(w, X, U, Q, QS)
        scale = np.array([1.0, 1.0, 1.0 / self.model.car.chassis.i_zz, 1.0, 1e-4, 1e-4, 1e-2])
        xdot = ca.substitute(xs_dot, Wv, w)
        outs = [xdot, w, ca.norm_inf(r_end * scale)]
        names = ["x", "u", "q", "q_s", "w0"], ["xdot", "w", "res"]
        model = self.model
        out = model.outputs_fn(self.ocp_x(X), w[3:], U, Q, QS, model.parameters)
        # common subexpressions merged (the Newton step, the residual after it and the outputs repeat the
        # geometry, tyre and aero terms): 6732 -> 5953 operations, and 9586 -> 6192 with the outputs
        stage = ca.Function("stage", [X, U, Q, QS, W0], ca.cse(outs), *names)
        observe = ca.Function("stage_observe", [X, U, Q, QS, W0], ca.cse([*outs, out]), names[0],
                              [*names[1], "outputs"])  # fmt: skip
        return stage, observe


_TRACK_FNS: dict[int, tuple[Any, ca.Function]] = {}


def track_function(surface: Any) -> ca.Function:
    """MX Function ``s -> (q(s), dq/ds)`` (the surface's spline node has exact derivatives); cached."""
    key = id(surface)
    if key not in _TRACK_FNS or _TRACK_FNS[key][0] is not surface:
        s = ca.MX.sym("s")
        q = surface.local_data(s)
        _TRACK_FNS[key] = (surface, ca.Function("track_q", [s], [q, ca.jacobian(q, s)], ["s"], ["q", "q_s"]))
    return _TRACK_FNS[key][1]


def track_data(surface: Any, s: Any) -> tuple[Any, Any]:
    """``q(s)`` and ``dq/ds`` at MX (or numeric) ``s``."""
    q, qs = track_function(surface)(s)
    return q, qs


def rk4_step(stage: StageSolver, surface: Any, x: Any, u: Any, w0: Any, h: float) -> tuple[Any, Any, Any, Any]:
    """One classical RK4 step (MX) of ``h`` seconds with ``u`` held; loads solved at every stage.

    Returns ``(x_next, w_start, w_end_guess, residual)``: ``w_start`` solves the implicit rows at ``x``.
    """
    f = stage.fn

    def ev(xi: Any, wg: Any) -> tuple[Any, Any, Any]:
        q, qs = track_data(surface, xi[0])
        out = f(xi, u, q, qs, wg)
        return out[0], out[1], out[2]

    k1, w1, r1 = ev(x, w0)
    k2, w2, r2 = ev(x + 0.5 * h * k1, w1)
    k3, w3, r3 = ev(x + 0.5 * h * k2, w2)
    k4, w4, r4 = ev(x + h * k3, w3)
    x_next = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return x_next, w1, w4, ca.mmax(ca.vertcat(r1, r2, r3, r4))


def idas_integrator(stage: StageSolver, surface: Any, h: float, options: dict[str, Any] | None = None) -> ca.Function:
    """CasADi IDAS over one interval ``h`` with controls held: the DAE of the module docstring.

    Inputs ``x0`` (12), ``z0`` (7: accelerations and loads, a guess), ``p`` (5 controls);
    outputs ``xf``, ``zf``.
    """
    X = ca.MX.sym("x", stage.nx)
    Wz = ca.MX.sym("w", 7)
    U = ca.MX.sym("u", stage.nu)
    Xs = ca.SX.sym("x", stage.nx)
    Us = ca.SX.sym("u", stage.nu)
    Qs = ca.SX.sym("q", stage.nq)
    QSs = ca.SX.sym("q_s", stage.nq)
    A, Z, r_imp, xs_dot, _ = stage.residual_parts(Xs, Us, Qs, QSs)
    W = ca.vertcat(A, Z)
    dae_sx = ca.Function("dae_parts", [Xs, W, Us, Qs, QSs], [xs_dot, r_imp])
    q, qs = track_data(surface, X[0])
    ode, alg = dae_sx(X, Wz, U, q, qs)
    opts = {"abstol": 1e-8, "reltol": 1e-8, "calc_ic": True}
    opts.update(options or {})
    return ca.integrator("idas_step", "idas", {"x": X, "z": Wz, "p": U, "ode": ode, "alg": alg}, 0.0, h, opts)
