"""Replay driver: an optimal-control (or any recorded) solution's controls as feed-forward in distance.

From a ``solution.csv`` (columns ``s, u, n, chi, delta, kappa_fr, kappa_fl, kappa_rr, kappa_rl``, more
allowed, e.g. a ``trajectory.csv`` of an earlier run) it builds periodic tables in ``s`` and drives
with slip targets (``longitudinal = "slips"``):

* ``steer = delta_ref(s + u T_lead) - K_n (n - n_ref(s)) - K_chi (chi - chi_ref(s))`` (the lead
  ``T_lead`` makes up for the steering tracker's lag; ``n`` right and ``delta`` right positive);
  ``- K_r (omega_z - omega_z,ref(s))`` when the reference has ``omega_z`` (counter-steer that keeps a
  lap at the grip limit from spinning);
* ``kappa_ij = kappa_ref,ij(s) + K_u (u_ref(s) - u) - K_v max(v_ref(s) - v, 0)`` (on the rear; on the
  front only when negative).

The run starts on the reference: its state at ``start_s`` (:meth:`initial_state`).

Symbols: ``K_n`` rad/m, ``K_chi`` -, ``K_r`` s, ``K_u`` s/m, ``K_v`` s/m, ``T_lead`` s. ``symbolic = True``.
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca

from racesim import params as _params
from racesim.chassis import CORNERS
from racesim.csvio import read_csv
from racesim.drivers.base import Driver
from racesim.drivers.lookup import PeriodicTable
from racesim.errors import ConfigError
from racesim.loading import resolve_reference
from racesim.params import quantity

COLUMNS = ("s", "u", "n", "chi", "delta", *(f"kappa_{c}" for c in CORNERS))
#: used for the starting state when present
OPTIONAL = ("v", "omega_z", "delta_rate")


@attrs.frozen
class ReplayParams:
    lateral_gain: float = quantity("rad/m", "lateral position feedback K_n", default=0.03, lower=0.0)
    heading_gain: float = quantity("-", "heading feedback K_chi", default=1.0, lower=0.0)
    speed_gain: float = quantity("s/m", "speed feedback on the slips K_u", default=0.01, lower=0.0)
    lead_time: float = quantity("s", "steering feed-forward lead T_lead", default=0.05, lower=0.0)
    yaw_rate_gain: float = quantity(
        "s",
        "yaw-rate feedback K_r on omega_z - omega_z,ref (counter-steer; needs omega_z in the reference)",
        default=0.05,
        lower=0.0,
    )
    rear_slip_gain: float = quantity(
        "s/m",
        "rear-slip cut K_v on the lateral-speed excess v_ref - v (needs v in the reference)",
        default=0.0,
        lower=0.0,
    )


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

    def reset(self, model: Any, surface: Any) -> None:
        if self.solution is None:
            raise ConfigError("the replay driver needs a reference solution (--reference solution.csv)")
        L = float(surface.length)
        sol = self.solution
        s = sol["s"]
        # one lap of the reference: the first L metres from its start
        keep = s < s[0] + L - 1e-6
        self._t = {k: PeriodicTable(s[keep], sol[k][keep], L, f"ref_{k}") for k in sol if k != "s"}
        self._start = {k: (s[keep], sol[k][keep], L) for k in sol if k != "s"}

    def initial_state(self, s0: float) -> dict[str, float]:
        """The reference's state at ``s0`` (m): the replay starts on the recorded lap."""
        import numpy as np

        return {k: float(np.interp(s0, grid, vals, period=L)) for k, (grid, vals, L) in self._start.items()}

    def targets(self, t: Any, state: dict[str, Any], outputs: dict[str, Any]) -> dict[str, Any]:
        p, r = self.params, self._t
        s, u = state["s"], state["u"]
        steer = (
            r["delta"](s + u * p.lead_time)
            - p.lateral_gain * (state["n"] - r["n"](s))
            - p.heading_gain * (state["chi"] - r["chi"](s))
        )
        if "omega_z" in r:
            steer = steer - p.yaw_rate_gain * (state["omega_z"] - r["omega_z"](s))
        du = p.speed_gain * (r["u"](s) - u)
        if "v" in r:  # sliding outward (v below its reference on a left turn): ease the rear slips
            du = du - p.rear_slip_gain * ca.fmax(r["v"](s) - state["v"], 0)
        out = {"steer": steer}
        for c in CORNERS:
            extra = du if c.startswith("r") else ca.fmin(du, 0)
            out[f"kappa_{c}"] = r[f"kappa_{c}"](s) + extra
        return out
