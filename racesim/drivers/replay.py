"""Replay driver: an optimal-control (or any recorded) solution as feed-forward in distance, with feedback.

From a ``solution.csv`` (columns ``s, u, n, chi, delta, kappa_fr, kappa_fl, kappa_rr, kappa_rl``; more
used when present, e.g. all columns of a ``solution.csv`` of ``racesim solve`` or a ``trajectory.csv``
of an earlier run) it builds periodic tables in ``s`` and drives with slip targets
(``longitudinal = "slips"``). The references are the solution's **states** (steer angle, wheel slips),
which are smooth where its controls (``delta_acc``, ``kappa_rate_*``) chatter; the recorded rates
enter as the actuator's feed-forward (:mod:`racesim.model.actuator`), scaled from the reference's
time to the simulation's by ``rho = s_dot / s_dot_ref(s)`` (references are functions of ``s``, so
``d/dt ref(s) = ref'(s) s_dot``):

* ``steer = delta_ref(s + u T_lead) - K_n (n - n*(s)) - K_chi (chi - chi_ref(s)) - K_r (omega_z - omega_z,ref(s))``
  (``n`` right and ``delta`` right positive; the yaw-rate term counter-steers a lap at the grip limit
  out of a spin), ``steer_rate = rho delta_rate,ref(s)``, ``steer_acc = rho^2 delta_acc,ref(s)``;
* ``kappa_ij = kappa_ref,ij(s) + c_ij (K_u (u_ref(s) - u) - K_beta e_beta)`` with ``c = 1`` on the
  rear and only braking (negative) corrections on the front, ``kappa_rate_ij = rho kappa_rate,ref,ij(s)``;
  ``e_beta = max(sign(-omega_z,ref) (v - v_ref), 0)`` is the lateral-speed excess toward the
  outside of the turn (the rear stepping out), which eases the rear slips (no power oversteer).

``feedback: lqr`` (default, when the reference has ``v``, ``omega_z``, ``delta_rate`` and the loads
``fz_*``) replaces the hand-set gains above by a time-varying LQR on all eleven state errors
(:mod:`racesim.drivers.lqr`, linearised from the simulator's own model along the reference):
``(steer, kappa_ij) = (delta_ref, kappa_ref,ij)(s) - K(s) (x - x_ref(s))``, weights ``1 / tol^2``
from the ``tol_*`` parameters; ``feedback: gains`` uses the fixed gains.

The line ``n*(s)`` is the reference's ``n`` moved inward where a wheel of the reference comes closer
than ``edge_margin`` to a track edge (needs the ``wheel_n_*`` and ``half_width_*`` columns): an
optimal lap rides the edges at its collocation points, which closed-loop tracking cannot hold to the
millimetre. The run starts on the reference: its state at ``start_s`` (:meth:`initial_state`).

Symbols: ``K_n`` rad/m, ``K_chi`` -, ``K_r`` s, ``K_u`` s/m, ``K_beta`` s/m, ``T_lead`` s,
``edge_margin`` m, ``tol_*`` in the units of their state. ``symbolic = True``.
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.chassis import CORNERS
from racesim.core import params as _params
from racesim.core.errors import ConfigError
from racesim.core.params import quantity
from racesim.drivers.base import Driver
from racesim.drivers.lookup import PeriodicTable, PeriodicVectorTable, check_grid
from racesim.io.csvio import read_csv
from racesim.io.loading import resolve_reference

COLUMNS = ("s", "u", "n", "chi", "delta", *(f"kappa_{c}" for c in CORNERS))
#: the columns the targets read at the car's ``s`` (those present; ``n_line`` is made from ``n``)
AT_S = ("u", "v", "chi", "omega_z", "n_line", "s_dot", "delta", "delta_rate", "delta_acc",
        *(f"kappa_{c}" for c in CORNERS), *(f"kappa_rate_{c}" for c in CORNERS))  # fmt: skip
#: used when present: starting state, feed-forward rates, time scaling, edge margin
OPTIONAL = (
    "v",
    "omega_z",
    "delta_rate",
    "delta_acc",
    *(f"kappa_rate_{c}" for c in CORNERS),
    "s_dot",
    *(f"wheel_n_{c}" for c in CORNERS),
    "half_width_left",
    "half_width_right",
    *(f"fz_{c}" for c in CORNERS),
)


@attrs.frozen
class ReplayParams:
    lateral_gain: float = quantity("rad/m", "lateral position feedback K_n", default=0.01, lower=0.0)
    heading_gain: float = quantity("-", "heading feedback K_chi", default=0.3, lower=0.0)
    speed_gain: float = quantity("s/m", "speed feedback on the slips K_u", default=0.0, lower=0.0)
    lead_time: float = quantity("s", "steering feed-forward lead T_lead (the rates are fed forward too)", default=0.0)
    yaw_rate_gain: float = quantity(
        "s",
        "yaw-rate feedback K_r on omega_z - omega_z,ref (counter-steer; needs omega_z in the reference)",
        default=0.05,
        lower=0.0,
    )
    rear_slip_gain: float = quantity(
        "s/m",
        "rear-slip cut K_beta on the outward lateral-speed excess (needs v and omega_z in the reference)",
        default=0.0,
        lower=0.0,
    )
    edge_margin: float = quantity(
        "m", "keep the reference's wheels this far inside the track edges (0: the line as recorded)", default=0.1
    )
    feedback: str = attrs.field(default="lqr", validator=attrs.validators.in_(("lqr", "gains")))
    tol_u: float = quantity("m/s", "LQR: acceptable speed error", default=0.5, lower=1e-6)
    tol_v: float = quantity("m/s", "LQR: acceptable lateral-speed error", default=0.3, lower=1e-6)
    tol_n: float = quantity("m", "LQR: acceptable lateral-position error", default=0.05, lower=1e-6)
    tol_chi: float = quantity("rad", "LQR: acceptable heading error", default=0.005, lower=1e-6)
    tol_omega_z: float = quantity("rad/s", "LQR: acceptable yaw-rate error", default=0.03, lower=1e-6)
    tol_delta: float = quantity("rad", "LQR: acceptable steer-angle error", default=0.01, lower=1e-6)
    tol_slip: float = quantity("-", "LQR: acceptable slip error", default=0.01, lower=1e-6)
    tol_steer_target: float = quantity("rad", "LQR: steer-target correction scale", default=0.005, lower=1e-6)
    tol_slip_target: float = quantity("-", "LQR: slip-target correction scale", default=0.005, lower=1e-6)
    gain_spacing: float = quantity("m", "LQR: distance between the rows the gains are computed at", default=4.0)


class Replay(Driver):
    """Feed-forward of a solution's ``delta``, ``kappa_*`` in ``s`` with feedback; registry key ``replay``."""

    key = "replay"
    Params = ReplayParams
    longitudinal = "slips"
    symbolic = True

    def __init__(self, params: Any = None, *, solution: dict[str, Any] | None = None) -> None:
        super().__init__(params)
        self.solution = solution

    @classmethod
    def from_csv(cls, path: Any, params: Any = None) -> Replay:
        table = read_csv(path, required=COLUMNS)
        names = COLUMNS + tuple(k for k in OPTIONAL if k in table.header)
        return cls(params, solution={k: table.column(k) for k in names})

    @classmethod
    def from_mapping(cls, data: Any, *, file: str | None = None, key: str = "", ignore: tuple[str, ...] = ("model",)):
        data = dict(data)
        ref = data.pop("reference", None)
        params = _params.from_mapping(cls.Params, data, file=file, key=key, ignore=ignore)
        if ref is None:
            return cls(params)
        k = f"{key}.reference" if key else "reference"
        if not isinstance(ref, str):
            raise ConfigError("wrong type", file=file, key=k, expected="a solution.csv path", found=ref)
        return cls.from_csv(resolve_reference(ref, file, k), params)

    def line(self) -> np.ndarray:
        """``n*`` (m) at the reference's rows: ``n`` moved inward where a wheel is within ``edge_margin`` of an edge."""
        sol, m = self.solution, float(self.params.edge_margin)
        n = np.asarray(sol["n"], float)
        names = [f"wheel_n_{c}" for c in CORNERS] + ["half_width_left", "half_width_right"]
        if m <= 0 or any(k not in sol for k in names):
            return n
        wheels = np.column_stack([sol[f"wheel_n_{c}"] for c in CORNERS])
        right = np.maximum(wheels.max(axis=1) - (sol["half_width_right"] - m), 0.0)
        left = np.maximum(-sol["half_width_left"] + m - wheels.min(axis=1), 0.0)
        return n + left - right

    def reset(self, model: Any, surface: Any) -> None:
        if self.solution is None:
            raise ConfigError("the replay driver needs a reference solution (--reference solution.csv)")
        L = float(surface.length)
        self.model_names = list(model.sim_states.names)
        sol = dict(self.solution)
        s = np.asarray(sol["s"], float)
        sol["n_line"] = self.line()
        # one lap of the reference: the first L metres from its start
        keep = s < s[0] + L - 1e-6
        for k in sol:  # every column checked as a table of its own would be (finite, s increasing)
            if k != "s":
                check_grid(s[keep], sol[k][keep], f"ref_{k}")
        # the steer ahead of the car (gains feedback); the columns the targets read at s in one table: one interval
        # search a step instead of one per column (the same linear interpolation; 14 searches a step with the LQR)
        self._delta = PeriodicTable(s[keep], sol["delta"][keep], L, "ref_delta")
        self._at_keys = [k for k in AT_S if k in sol]
        self._at_table = PeriodicVectorTable(s[keep], np.column_stack([sol[k][keep] for k in self._at_keys]), L,
                                             "replay_ref")  # fmt: skip
        self._start = {k: (s[keep], sol[k][keep], L) for k in self.solution if k != "s"}
        need = ("v", "omega_z", "delta_rate", *(f"fz_{c}" for c in CORNERS))
        self._lqr = None
        if self.params.feedback == "lqr":
            missing = [k for k in need if k not in sol]
            if missing:
                raise ConfigError(
                    f"replay feedback 'lqr' needs the reference column {missing[0]!r} (or use feedback: gains)"
                )
            self._lqr = self._gains(model, {k: np.asarray(v, float)[keep] for k, v in sol.items()}, L)

    def _at(self, s: Any) -> dict[str, Any]:
        """The reference columns the targets read (:data:`AT_S`, those present) at ``s`` (m), from one lookup."""
        v = self._at_table(s)
        return {k: v[i] for i, k in enumerate(self._at_keys)}

    def _gains(self, model: Any, sol: dict[str, np.ndarray], length: float) -> tuple[Any, Any]:
        """Tables ``x_ref(s)`` (11) and ``K(s)`` (5 x 11, row-major) of the LQR (module docstring)."""
        from racesim.drivers.lqr import linearise, periodic_gains
        from racesim.model.actuator import Actuator

        p = self.params
        actuator = Actuator(model, getattr(self, "actuator", None), mode="slips")
        names = model.sim_states.names
        every = max(1, round(p.gain_spacing / max(float(np.median(np.diff(sol["s"]))), 1e-9)))
        sol = {k: v[::every] for k, v in sol.items()}
        n = len(sol["s"])
        x_ref = np.column_stack([sol[k] if k in sol else np.zeros(n) for k in names])
        t_ref = np.zeros((n, len(actuator.target_names)))
        for j, k in enumerate(actuator.target_names):
            src = {"steer": "delta", "steer_rate": "delta_rate", "steer_acc": "delta_acc"}.get(k, k)
            if src in sol:
                t_ref[:, j] = sol[src]
        fz = np.column_stack([sol[f"fz_{c}"] for c in CORNERS])
        A, B = linearise(model, actuator, x_ref, t_ref, fz)
        tol = {"u": p.tol_u, "v": p.tol_v, "n": p.tol_n, "chi": p.tol_chi, "omega_z": p.tol_omega_z}
        tol.update({"delta": p.tol_delta, "delta_rate": 10 * p.tol_delta})
        q = [1.0 / tol.get(k, p.tol_slip) ** 2 for k in names[1:]]
        r = [1.0 / p.tol_steer_target**2] + [1.0 / p.tol_slip_target**2] * 4
        ds = np.diff(np.r_[sol["s"], sol["s"][0] + length])
        K = periodic_gains(A, B, ds, np.diag(q), np.diag(r))
        x_line = x_ref[:, 1:].copy()
        x_line[:, names.index("n") - 1] = sol["n_line"]
        return (
            PeriodicVectorTable(sol["s"], x_line, length, "replay_x_ref"),
            PeriodicVectorTable(sol["s"], K.reshape(n, -1), length, "replay_gain"),
        )

    def initial_state(self, s0: float) -> dict[str, float]:
        """The reference's state at ``s0`` (m): the replay starts on the recorded lap."""
        return {k: float(np.interp(s0, grid, vals, period=L)) for k, (grid, vals, L) in self._start.items()}

    def targets(self, t: Any, state: dict[str, Any], outputs: dict[str, Any]) -> dict[str, Any]:
        p = self.params
        s, u = state["s"], state["u"]
        r = self._at(s)
        if self._lqr is not None:
            return self._lqr_targets(state, outputs, r)
        steer = (
            self._delta(s + u * p.lead_time)
            - p.lateral_gain * (state["n"] - r["n_line"])
            - p.heading_gain * (state["chi"] - r["chi"])
        )
        if "omega_z" in r:
            steer = steer - p.yaw_rate_gain * (state["omega_z"] - r["omega_z"])
        out = {**self._feedforward(state, outputs, r), "steer": steer}
        du = p.speed_gain * (r["u"] - u)
        if "v" in r and "omega_z" in r:  # the rear stepping out: lateral speed beyond the reference's, outward
            du = du - p.rear_slip_gain * ca.fmax(ca.sign(-r["omega_z"]) * (state["v"] - r["v"]), 0)
        for c in CORNERS:
            extra = du if c.startswith("r") else ca.fmin(du, 0)
            out[f"kappa_{c}"] = r[f"kappa_{c}"] + extra
        return out

    def _feedforward(self, state: dict[str, Any], outputs: dict[str, Any], r: dict[str, Any]) -> dict[str, Any]:
        """The recorded rates scaled to the simulation's time: ``rho ref_rate(s)``; ``r`` the references at s."""
        rho = outputs["s_dot"] / r["s_dot"] if "s_dot" in r else state["u"] / r["u"]
        out = {}
        if "delta_rate" in r:
            out["steer_rate"] = rho * r["delta_rate"]
        if "delta_acc" in r:
            out["steer_acc"] = rho * rho * r["delta_acc"]
        for c in CORNERS:
            if f"kappa_rate_{c}" in r:
                out[f"kappa_rate_{c}"] = rho * r[f"kappa_rate_{c}"]
        return out

    def _lqr_targets(self, state: dict[str, Any], outputs: dict[str, Any], r: dict[str, Any]) -> dict[str, Any]:
        from racesim.drivers.lqr import INPUTS

        x_tab, k_tab = self._lqr
        s = state["s"]
        names = [k for k in self.model_names if k != "s"]
        x = ca.vertcat(*[state[k] for k in names])
        e = x - x_tab(s)
        K = ca.reshape(k_tab(s), len(names), len(INPUTS)).T
        dT = -ca.mtimes(K, e)
        out = self._feedforward(state, outputs, r)
        out["steer"] = r["delta"] + dT[0]
        for i, c in enumerate(CORNERS):
            out[f"kappa_{c}"] = r[f"kappa_{c}"] + dT[1 + i]
        return out
