"""Steady states of the full car-on-track model along a line (the g-g-v envelope per station).

At each station ``s_i`` of a line ``n(s)`` the car is in a quasi-steady state: every state
rate is zero in the distance domain except the speed, whose rate is the longitudinal
acceleration ``a_x`` (``u' = a_x / s_dot``), and the lateral position, which follows the line
(``n' = dn/ds``). The unknowns per station are ``v, chi, omega_z, delta``, the four slips and
the four loads; the equations are the model's own residual rows (47)-(52), (23), (15), (A14)
plus the powertrain's constraints. Because the residual is the same CasADi function the
optimal-control problem collocates, banking, camber and the aero map all enter.

All stations are independent given the speed, so each envelope quantity is one IPOPT solve
over all stations at once (a block-separable NLP):

- ``apex_speed``: the largest steady speed (``a_x = 0``) at each station;
- ``acceleration(u)``, ``deceleration(u)``: the largest and smallest ``a_x`` at a given speed.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from racesim.chassis import CORNERS

_FREE = ["v", "chi", "omega_z", "delta", *[f"kappa_{c}" for c in CORNERS]]
_ROWS = ["u", "v", "n", "chi", "omega_z", "vertical", "roll", "pitch", "fourth"]
_PATH = ["power", "differential", "brake_balance", "front_right_brake_only", "front_left_brake_only"]


class SteadyStates:
    """Batched steady-state NLPs of ``model`` (a :class:`~racesim.model.CarOnTrack`) along a line."""

    def __init__(self, model: Any, s: np.ndarray, n: np.ndarray | None = None, *, ipopt: dict | None = None) -> None:
        self.model = model
        self.s = np.asarray(s, dtype=float)
        self.N = len(self.s)
        n = np.zeros(self.N) if n is None else np.asarray(n, dtype=float)
        self.n = n
        L = model.surface.length
        ds = np.gradient(np.unwrap(self.s, period=L)) if self.N > 2 else np.ones(self.N)
        self.dn_ds = np.gradient(n) / ds if self.N > 2 else np.zeros(self.N)
        self.q = model.local_data(self.s)
        self.ipopt = {"print_level": 0, "tol": 1e-8, "max_iter": 300, "sb": "yes", **(ipopt or {})}
        self._build()
        self._solvers: dict[str, Any] = {}

    def _build(self) -> None:
        m = self.model
        st, ct, al = m.states, m.controls, m.algebraics
        nx, nz = len(st), len(al)
        w = ca.SX.sym("w", len(_FREE) + nz)
        uu = ca.SX.sym("u")
        ax = ca.SX.sym("ax")
        n = ca.SX.sym("n")
        dn = ca.SX.sym("dn")
        q = ca.SX.sym("q", self.q.shape[0])
        p = ca.SX.sym("p", len(m.parameters))
        x = [0] * nx
        idx = st.index
        x[idx["u"]] = uu
        x[idx["n"]] = n
        for k, name in enumerate(_FREE):
            x[idx[name]] = w[k]
        X = ca.vertcat(*x)
        Z = w[len(_FREE) :]
        U = ca.DM.zeros(len(ct))
        s_dot = m.outputs_q_fn(X, Z, U, q, p)[m.output_names.index("s_dot")]
        XP = [0] * nx
        XP[idx["u"]] = ax / s_dot
        XP[idx["n"]] = dn
        XP[idx["t"]] = 1 / s_dot
        r = m.dae_fn(X, ca.vertcat(*XP), Z, U, q, p)
        rows = [m.residual_names.index(k) for k in _ROWS]
        scale = m.residual_nominal[rows]
        res = ca.vertcat(*[r[i] / scale[j] for j, i in enumerate(rows)])
        g_all = m.path_fn(X, Z, U, q, p)
        prow = [m.path_names.index(k) for k in _PATH]
        g = ca.vertcat(*[g_all[i] / m.path_nominal[i] for i in prow])
        self.g_lower = np.array([m.path_lower[i] / m.path_nominal[i] for i in prow])
        self.g_upper = np.array([m.path_upper[i] / m.path_nominal[i] for i in prow])
        self.station = ca.Function("station", [w, uu, ax, n, dn, q, p], [res, g, s_dot])
        self.n_res = res.shape[0]
        self.n_g = g.shape[0]
        nom = np.array([st[name].nominal for name in _FREE] + [v.nominal for v in al])
        lo = np.array([st[name].lower for name in _FREE] + [v.lower for v in al])
        hi = np.array([st[name].upper for name in _FREE] + [v.upper for v in al])
        self.w_nominal, self.w_lower, self.w_upper = nom, lo, hi
        self.nw = len(nom)

    def _guess_station(self, i: int, speed: float, braking: bool = False) -> np.ndarray:
        ch = self.model.car.chassis
        g = ch.g
        w = np.zeros(self.nw)
        share = np.array(ch.corner_masses) / ch.setup_mass
        for k in range(4):
            w[len(_FREE) + k] = -share[k] * ch.mass * g * (1 + 0.0004 * speed**2 / g)
        for c in ("rr", "rl"):
            w[_FREE.index(f"kappa_{c}")] = -0.02 if braking else 0.01
        if braking:  # start on the braking side of the brake-balance constraint
            w[_FREE.index("kappa_fr")] = w[_FREE.index("kappa_fl")] = -0.02
        # kinematic steady cornering: yaw rate following the centre-line curvature, Ackermann steer
        omega_z = self.q[list(self.model.local_names).index("Omega_z"), i]
        w[_FREE.index("omega_z")] = speed * omega_z
        w[_FREE.index("delta")] = (ch.a + ch.b) * omega_z
        return w

    def _solver(self, free_speed: bool) -> Any:
        key = "apex" if free_speed else "accel"
        if key in self._solvers:
            return self._solvers[key]
        wn = ca.SX.sym("wn", self.nw)
        w = wn * self.w_nominal
        y = ca.SX.sym("y")  # the speed (apex) or the acceleration (accel), scaled
        par = ca.SX.sym("par", 5 + self.q.shape[0] + len(self.model.parameters))
        sign, other, n, dn = par[0], par[1], par[2], par[3]
        q = par[5 : 5 + self.q.shape[0]]
        p = par[5 + self.q.shape[0] :]
        if free_speed:
            uu, ax = y * 50.0, 0.0 * other
        else:
            uu, ax = other, y * 10.0
        res, g, _ = self.station(w, uu, ax, n, dn, q, p)
        nlp = {"x": ca.vertcat(wn, y), "p": par, "f": -sign * y, "g": ca.vertcat(res, g)}
        opts = {"ipopt": self.ipopt, "print_time": False, "error_on_fail": False}
        solver = ca.nlpsol(f"steady_{key}", "ipopt", nlp, opts)
        self._solvers[key] = solver
        return solver

    def solve_station(
        self,
        i: int,
        *,
        speed: float | None = None,
        maximise: bool = True,
        guess: np.ndarray | None = None,
        y0: float | None = None,
    ) -> dict[str, Any]:
        """One station: the apex speed (``speed=None``) or the extreme acceleration at ``speed``.

        ``maximise`` picks the largest acceleration (else the most negative). Returns the
        steady state ``w``, the result ``y`` (m/s or m/s^2) and IPOPT's success flag.
        """
        free_speed = speed is None
        solver = self._solver(free_speed)
        if guess is None:
            guess = self._guess_station(i, 60.0 if free_speed else float(speed), braking=not maximise)
        par = np.concatenate(
            [
                [1.0 if maximise else -1.0, 0.0 if free_speed else float(speed), self.n[i], self.dn_ds[i], 0.0],
                self.q[:, i],
                self.model.parameters,
            ]
        )
        lbx = np.concatenate([self.w_lower / self.w_nominal, [5.0 / 50.0 if free_speed else -6.0]])
        ubx = np.concatenate([self.w_upper / self.w_nominal, [110.0 / 50.0 if free_speed else 6.0]])
        scale = 50.0 if free_speed else 10.0
        y0 = (60.0 if free_speed else 0.0) / scale if y0 is None else y0 / scale
        lbg = np.concatenate([np.zeros(self.n_res), self.g_lower])
        ubg = np.concatenate([np.zeros(self.n_res), self.g_upper])
        sol = solver(x0=np.concatenate([guess / self.w_nominal, [y0]]), p=par, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        x = np.asarray(sol["x"]).ravel()
        ok = bool(solver.stats()["success"])
        return {"w": x[: self.nw] * self.w_nominal, "y": float(x[-1]) * scale, "success": ok}

    def apex_speed(self) -> dict[str, Any]:
        """Largest steady speed at every station (m/s), continuing along s from station to station."""
        W = np.zeros((self.nw, self.N))
        speed = np.zeros(self.N)
        ok = np.zeros(self.N, dtype=bool)
        prev = None
        for i in range(self.N):
            r = self.solve_station(i, guess=prev)
            if not r["success"]:
                r = self.solve_station(i)  # retry from the kinematic guess
            W[:, i], speed[i], ok[i] = r["w"], r["y"], r["success"]
            prev = r["w"] if r["success"] else None
        # second chance for a failed station: start from a finished neighbour's state and speed
        for i in np.where(~ok)[0]:
            for j in ((i - 1) % self.N, (i + 1) % self.N):
                if ok[j]:
                    r = self.solve_station(i, guess=W[:, j], y0=speed[j])
                    if r["success"]:
                        W[:, i], speed[i], ok[i] = r["w"], r["y"], True
                        break
        # a station that still fails takes its neighbours' apex speed (flagged in station_success)
        if (~ok).any() and ok.any():
            idx = np.arange(self.N)
            speed[~ok] = np.interp(idx[~ok], idx[ok], speed[ok], period=self.N)
        return {"w": W, "speed": speed, "success": bool(ok.all()), "station_success": ok}

    def unpack(self, w: np.ndarray) -> dict[str, np.ndarray]:
        names = _FREE + [v.name for v in self.model.algebraics]
        return {name: w[k] for k, name in enumerate(names)}
