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

from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np

from racesim.chassis import CORNERS
from racesim.core.periodic import periodic_rate
from racesim.tyres.peaks import peak_slip_angles, peak_slip_ratios

_FREE = ["v", "chi", "omega_z", "delta", *[f"kappa_{c}" for c in CORNERS]]
_ROWS = ["u", "v", "n", "chi", "omega_z", "vertical", "roll", "pitch", "fourth"]
#: a station whose apex speed is below this fraction of both neighbours' is solved again from theirs
DIP_RATIO = 0.85
#: steer window (rad) about the kinematic steer ``(a + b) Omega_z`` in every steady-state solve: the
#: station NLPs have spurious optima with the front tyres far past their peak (the steer at its
#: 0.5 rad bound in a 15 m/s hairpin); a real steady state steers within a few peak slip angles of it
STEER_WINDOW = 0.2
#: every steady state keeps each tyre within this multiple of its peak slip angle and slip ratio (the
#: same multiple the lap solve's slide check warns at, racesim.lap.sliding): beyond it the station NLPs
#: find sliding states (rear slip ratio -0.3, six times its peak, as the "largest deceleration")
SLIP_LIMIT = 2.0
#: iteration cap of an acceleration solve's first try under every row (``SteadyStates._solver``)
FIRST_TRY_MAX_ITER = 40
#: path constraints a steady state at a given lateral position leaves out: the track edges (the line is
#: inside them); every other path constraint of the model holds at each station (power, differential,
#: brake balance, brake-only fronts, the splitter clearance of the aero map, any component's own)
_EDGE_PREFIX = "track_"


#: the path constraints the apex-speed solves impose: the powertrain's. The others (the splitter
#: clearance) hold in the acceleration and braking solves only. At an apex the car coasts, and there
#: the clearance made spurious dips: on Darlington's banking transition (s = 1289 m, a 469 m radius)
#: the apex speed with it was 33.8 m/s from every start, 93.1 m/s without it, while the lap optimum
#: passes at 60-65 m/s with the clearance held.
APEX_CONSTRAINTS = ("power", "differential", "brake_balance", "front_right_brake_only", "front_left_brake_only")


def station_constraints(path_names: tuple[str, ...] | list[str]) -> list[str]:
    """The path constraints a steady-state station solve imposes (all but the track edges)."""
    return [name for name in path_names if not name.startswith(_EDGE_PREFIX)]


class SteadyStates:
    """Batched steady-state NLPs of ``model`` (a :class:`~racesim.model.CarOnTrack`) along a line."""

    def __init__(self, model: Any, s: np.ndarray, n: np.ndarray | None = None, *, ipopt: dict | None = None) -> None:
        self.model = model
        self.s = np.asarray(s, dtype=float)
        self.N = len(self.s)
        n = np.zeros(self.N) if n is None else np.asarray(n, dtype=float)
        self.n = n
        self.q = model.local_data(self.s)
        L = model.surface.length
        #: the centre line's curvature at the stations, rad/m
        self.omega_z = self.q[list(model.local_names).index("Omega_z")]
        omega_z = self.omega_z
        #: slope of the line n' and the rate chi' of its heading relative to the centre line (flat-ribbon
        #: kinematics, chi = atan(n' / (1 - n Omega_z))), per metre, by periodic central differences
        self.dn_ds = periodic_rate(n, self.s, L)
        self.dchi_ds = periodic_rate(np.arctan2(self.dn_ds, 1.0 - n * omega_z), self.s, L)
        # the adaptive barrier: 13 IPOPT iterations a station solve against 20 (monotone), the same answers
        self.ipopt = {"print_level": 0, "tol": 1e-8, "max_iter": 300, "sb": "yes", "mu_strategy": "adaptive",
                      **(ipopt or {})}  # fmt: skip
        self._slip_limits: dict[str, dict[str, Any]] | None = None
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
        dchi = ca.SX.sym("dchi")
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
        out = m.outputs_q_fn(X, Z, U, q, p)
        s_dot = out[m.output_names.index("s_dot")]
        XP = [0] * nx
        XP[idx["u"]] = ax / s_dot
        XP[idx["n"]] = dn
        XP[idx["chi"]] = dchi
        XP[idx["t"]] = 1 / s_dot
        r = m.dae_fn(X, ca.vertcat(*XP), Z, U, q, p)
        rows = [m.residual_names.index(k) for k in _ROWS]
        scale = m.residual_nominal[rows]
        res = ca.vertcat(*[r[i] / scale[j] for j, i in enumerate(rows)])
        g_all = m.path_fn(X, Z, U, q, p)
        imposed = station_constraints(m.path_names)
        prow = [m.path_names.index(k) for k in imposed]
        #: rows of ``g`` the apex solves leave free (``APEX_CONSTRAINTS``)
        self.apex_free = np.array([k not in APEX_CONSTRAINTS for k in imposed] + [False] * 4)
        #: stations whose acceleration or braking solve held only the powertrain's rows (``solve_station``)
        self.relaxed: set[int] = set()
        alpha_limit = self.slip_limits()["alpha"]
        alpha = [out[m.output_names.index(f"alpha_{c}")] / alpha_limit[c] for c in CORNERS]
        g = ca.vertcat(*[g_all[i] / m.path_nominal[i] for i in prow], *alpha)
        self.g_lower = np.array([m.path_lower[i] / m.path_nominal[i] for i in prow] + [-1.0] * 4)
        self.g_upper = np.array([m.path_upper[i] / m.path_nominal[i] for i in prow] + [1.0] * 4)
        self.station = ca.Function("station", [w, uu, ax, n, dn, dchi, q, p], [res, g, s_dot])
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
        w[_FREE.index("omega_z")] = speed * self.omega_z[i]
        w[_FREE.index("delta")] = self.kinematic_steer(i)
        return w

    def slip_limits(self) -> dict[str, dict[str, Any]]:
        """``SLIP_LIMIT`` times each tyre's peak slip angle (rad) and its braking and driving peak slip ratios,
        at the corner's static load (:mod:`racesim.tyres.peaks`; the larger of the two sides for the angle)."""
        if self._slip_limits is None:
            ch = self.model.car.chassis
            alpha, kappa = {}, {}
            for c, mass in zip(CORNERS, ch.corner_masses):
                tyre, fz = self.model.car.tyres[c], np.array([-mass * ch.g])
                alpha[c] = SLIP_LIMIT * float(max(*(a[0] for a in peak_slip_angles(tyre, fz, load_points=1))))
                driving, braking = (SLIP_LIMIT * float(k[0]) for k in peak_slip_ratios(tyre, fz, load_points=1))
                kappa[c] = (braking, driving)
            self._slip_limits = {"alpha": alpha, "kappa": kappa}
        return self._slip_limits

    def kinematic_steer(self, i: int) -> float:
        """Ackermann steer (rad) of station ``i``: wheelbase times the centre line's curvature."""
        ch = self.model.car.chassis
        return float((ch.a + ch.b) * self.omega_z[i])

    def _steer_bounds(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of the unknowns at station ``i``: the variables' own, the steer within ``STEER_WINDOW``."""
        lo, hi = self.w_lower.copy(), self.w_upper.copy()
        for c, (braking, driving) in self.slip_limits()["kappa"].items():
            j = _FREE.index(f"kappa_{c}")
            lo[j], hi[j] = max(lo[j], -braking), min(hi[j], driving)
        k = _FREE.index("delta")
        kin = self.kinematic_steer(i)
        lo[k], hi[k] = max(lo[k], kin - STEER_WINDOW), min(hi[k], kin + STEER_WINDOW)
        return lo, hi

    def _solver(self, free_speed: bool, first_try: bool = False) -> Any:
        """The station NLP solver; ``first_try``: the acceleration solve under every row, with at most
        ``FIRST_TRY_MAX_ITER`` iterations (a solve that has no steady state under the clearance
        otherwise spent up to 150 iterations proving it before the relaxed solve)."""
        key = "apex" if free_speed else "accel_first" if first_try else "accel"
        if key in self._solvers:
            return self._solvers[key]
        wn = ca.SX.sym("wn", self.nw)
        w = wn * self.w_nominal
        y = ca.SX.sym("y")  # the speed (apex) or the acceleration (accel), scaled
        par = ca.SX.sym("par", 5 + self.q.shape[0] + len(self.model.parameters))
        sign, other, n, dn, dchi = par[0], par[1], par[2], par[3], par[4]
        q = par[5 : 5 + self.q.shape[0]]
        p = par[5 + self.q.shape[0] :]
        if free_speed:
            uu, ax = y * 50.0, 0.0 * other
        else:
            uu, ax = other, y * 10.0
        res, g, _ = self.station(w, uu, ax, n, dn, dchi, q, p)
        nlp = {"x": ca.vertcat(wn, y), "p": par, "f": -sign * y, "g": ca.vertcat(res, g)}
        ipopt = {**self.ipopt, "max_iter": min(int(self.ipopt.get("max_iter", 3000)), FIRST_TRY_MAX_ITER)}
        opts = {"ipopt": ipopt if first_try else self.ipopt, "print_time": False, "error_on_fail": False}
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
        relax: bool | None = None,
    ) -> dict[str, Any]:
        """One station: the apex speed (``speed=None``) or the extreme acceleration at ``speed``.

        ``maximise`` picks the largest acceleration (else the most negative). Returns the
        steady state ``w``, the result ``y`` (m/s or m/s^2) and IPOPT's success flag.
        An acceleration solve imposes every station row (``relax=False``), only the powertrain's
        (``relax=True``: the station is then listed in ``relaxed``), or, by default, every row first
        and the powertrain's only if that fails.
        """
        free_speed = speed is None
        if guess is None:
            guess = self._guess_station(i, 60.0 if free_speed else float(speed), braking=not maximise)
        par = np.concatenate(
            [
                [
                    1.0 if maximise else -1.0,
                    0.0 if free_speed else float(speed),
                    self.n[i],
                    self.dn_ds[i],
                    self.dchi_ds[i],
                ],
                self.q[:, i],
                self.model.parameters,
            ]
        )
        lo, hi = self._steer_bounds(i)
        lbx = np.concatenate([lo / self.w_nominal, [5.0 / 50.0 if free_speed else -6.0]])
        ubx = np.concatenate([hi / self.w_nominal, [110.0 / 50.0 if free_speed else 6.0]])
        scale = 50.0 if free_speed else 10.0
        y0 = (60.0 if free_speed else 0.0) / scale if y0 is None else y0 / scale
        x0 = np.concatenate([guess / self.w_nominal, [y0]])
        g_lo, g_hi = self.g_lower.copy(), self.g_upper.copy()
        differ = not free_speed and bool(self.apex_free.any())
        if not differ:
            tries: tuple[bool, ...] = (free_speed,)
        else:
            tries = (False, True) if relax is None else (bool(relax),)
        for relax in tries:
            if relax:
                g_lo[self.apex_free], g_hi[self.apex_free] = -np.inf, np.inf
            lbg = np.concatenate([np.zeros(self.n_res), g_lo])
            ubg = np.concatenate([np.zeros(self.n_res), g_hi])
            solver = self._solver(free_speed, first_try=differ and not relax)
            sol = solver(x0=x0, p=par, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
            ok = bool(solver.stats()["success"])
            if ok or relax:
                break
        # an acceleration or braking solve with no steady state under the rows beyond the powertrain's
        # (Darlington's banking transitions under the splitter clearance) is solved again without them
        if ok and relax and differ:
            self.relaxed.add(i)
        x = np.asarray(sol["x"]).ravel()
        return {"w": x[: self.nw] * self.w_nominal, "y": float(x[-1]) * scale, "success": ok}

    def apex_sweep(self, stations: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """States, apex speeds (m/s) and success flags at ``stations`` (indices, in order along s), each
        solve starting from the station before's state (from the kinematic guess after a failure)."""
        W = np.zeros((self.nw, len(stations)))
        speed = np.zeros(len(stations))
        ok = np.zeros(len(stations), dtype=bool)
        prev = None
        for k, i in enumerate(stations):
            r = self.solve_station(int(i), guess=prev)
            if not r["success"]:
                r = self.solve_station(int(i))  # retry from the kinematic guess
            W[:, k], speed[k], ok[k] = r["w"], r["y"], r["success"]
            prev = r["w"] if r["success"] else None
        return W, speed, ok

    def apex_speed(self, sweep: Callable[[np.ndarray], tuple] | None = None) -> dict[str, Any]:
        """Largest steady speed at every station (m/s), continuing along s from station to station.

        ``sweep`` replaces :meth:`apex_sweep` over all stations (e.g. one that splits them between two
        processes); failed stations and dips are then solved again here from their neighbours.
        """
        W, speed, ok = (sweep or self.apex_sweep)(np.arange(self.N))
        # second chance for a failed station: start from a finished neighbour's state and speed
        for i in np.where(~ok)[0]:
            for j in ((i - 1) % self.N, (i + 1) % self.N):
                if ok[j]:
                    r = self.solve_station(i, guess=W[:, j], y0=speed[j])
                    if r["success"]:
                        W[:, i], speed[i], ok[i] = r["w"], r["y"], True
                        break
        self._raise_dips(W, speed, ok)
        # a station that still fails takes its neighbours' apex speed (flagged in station_success)
        if (~ok).any() and ok.any():
            idx = np.arange(self.N)
            speed[~ok] = np.interp(idx[~ok], idx[ok], speed[ok], period=self.N)
        return {"w": W, "speed": speed, "success": bool(ok.all()), "station_success": ok}

    def _raise_dips(self, W: np.ndarray, speed: np.ndarray, ok: np.ndarray) -> None:
        """Solve again, from each neighbour's state and speed, every station whose apex speed lies below
        ``DIP_RATIO`` times both neighbours' (a local optimum of the station NLP is a slower steady
        state); the fastest answer is kept (a true dip, a kink in the line, stays as it was)."""
        if self.N < 3:
            return
        for i in range(self.N):
            nb = ((i - 1) % self.N, (i + 1) % self.N)
            if not all(ok[j] for j in nb) or speed[i] >= DIP_RATIO * min(speed[j] for j in nb):
                continue
            for j in nb:
                r = self.solve_station(i, guess=W[:, j], y0=speed[j])
                if r["success"] and (not ok[i] or r["y"] > speed[i]):
                    W[:, i], speed[i], ok[i] = r["w"], r["y"], True

    def unpack(self, w: np.ndarray) -> dict[str, np.ndarray]:
        names = _FREE + [v.name for v in self.model.algebraics]
        return {name: w[k] for k, name in enumerate(names)}
