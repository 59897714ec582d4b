"""Steady-cornering start state (trim) of a forward run.

A run that starts at speed ``u0`` with ``v = delta = 0`` on a curved, banked road is far from any
motion the car can hold: the tyres carry no side force, so the first steps see lateral and yaw
accelerations of the order of ``u0^2 / R`` (25 m/s^2 at 80 m/s on a 250 m ring). The loads then
change faster than the stepper's warm-started Newton iterations follow, the residual check fires and
the run ends in a ``solver_failure`` on its first step. Instead the simulator starts from the
**trim**: at the given ``s``, ``n``, ``u`` and slips, solve for

* ``v``, ``delta`` (steady cornering: ``dv/dt = 0``, ``d omega_z/dt = 0``, eqs. 48, 49),
* ``chi``, ``omega_z`` (on the line: ``n_dot = 0`` (23), ``chi_dot = 0`` (15)),
* ``du/dt`` (free: drag is not balanced, the driver's throttle does that) and the loads ``F_ijz``
  (eqs. 50-52, A14),

nine equations in nine unknowns, one Newton root-finder (CasADi ``rootfinder``). Beyond the car's
cornering limit there is no trim; :func:`trim` then returns ``None`` and the run starts from the
kinematic state (the car is sliding from the start, which the events report).

Symbols: ``u`` forward speed (m/s), ``v`` lateral speed (m/s), ``delta`` steer angle (rad),
``chi`` heading relative to the centre line (rad), ``omega_z`` yaw rate (rad/s),
``w = (du/dt, dv/dt, domega_z/dt, F_frz, F_flz, F_rrz, F_rlz)`` (m/s^2, rad/s^2, N).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from racesim.model.stepper import StageSolver, track_data

#: State entries the trim solves for.
TRIMMED = ("v", "delta", "chi", "omega_z")
#: Unknown scales (v, delta, chi, omega_z, du/dt, four loads): the Newton works on O(1) numbers.
_SCALE = np.array([1.0, 0.01, 0.01, 0.1, 1.0, 1e4, 1e4, 1e4, 1e4])


class Trim:
    """``solve(x, w) -> (x_trim, w_trim) | None`` for one model (the root-finder built once)."""

    def __init__(self, stage: StageSolver, surface: Any, max_iterations: int = 30) -> None:
        self.stage = stage
        self.surface = surface
        names = list(stage.names)
        self.index = {n: names.index(n) for n in names}
        X = ca.SX.sym("x", stage.nx)
        U = ca.SX.sym("u", stage.nu)
        Q = ca.SX.sym("q", stage.nq)
        QS = ca.SX.sym("q_s", stage.nq)
        A, Z, r_imp, xs_dot, _ = stage.residual_parts(X, U, Q, QS)
        Y = ca.SX.sym("y", len(_SCALE))  # scaled unknowns
        y = Y * ca.DM(_SCALE)
        xt = [X[i] for i in range(stage.nx)]
        for k, name in enumerate(TRIMMED):
            xt[self.index[name]] = y[k]
        xt = ca.vertcat(*xt)
        acc = ca.vertcat(y[4], 0, 0)
        sub_old = ca.vertcat(X, A, Z)
        sub_new = ca.vertcat(xt, acc, y[5:])
        rows = ca.vertcat(
            r_imp * ca.DM([1.0, 1.0, 1.0 / stage.model.car.chassis.i_zz, 1.0, 1e-4, 1e-4, 1e-2]),
            xs_dot[self.index["n"]],
            xs_dot[self.index["chi"]],
        )
        rows = ca.substitute(rows, sub_old, sub_new)
        g = ca.Function("trim_residual", [Y, ca.vertcat(X, U, Q, QS)], [rows])
        self.rootfinder = ca.rootfinder(
            "trim",
            "newton",
            g,
            {"max_iter": max_iterations, "abstol": 1e-10, "error_on_fail": False, "print_iteration": False},
        )
        self.residual = g

    def solve(self, x: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """Trim of state ``x`` (its ``s``, ``n``, ``u``, slips kept; :data:`TRIMMED` solved), controls zero.

        ``w`` is a guess of the loads (the kinematic start's). ``None`` when the Newton fails (no steady
        cornering at this speed) or lands outside ``|sideslip| < 0.2`` rad, ``|delta| < 0.3`` rad.
        """
        q, qs = (np.asarray(a).ravel() for a in track_data(self.surface, float(x[0])))
        p = np.r_[x, np.zeros(self.stage.nu), q, qs]
        y0 = np.r_[[x[self.index[n]] for n in TRIMMED], w[0], w[3:]] / _SCALE
        y = np.asarray(self.rootfinder(y0, p)).ravel()
        res = np.asarray(self.residual(y, p)).ravel()
        if not np.all(np.isfinite(y)) or np.max(np.abs(res)) > 1e-8:
            return None
        y = y * _SCALE
        xt = np.array(x, float)
        for k, name in enumerate(TRIMMED):
            xt[self.index[name]] = y[k]
        u = xt[self.index["u"]]
        if abs(np.arctan2(xt[self.index["v"]], u)) > 0.2 or abs(xt[self.index["delta"]]) > 0.3 or np.any(y[5:] >= 0):
            return None
        return xt, np.r_[y[4], 0.0, 0.0, y[5:]]
