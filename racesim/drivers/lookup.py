"""Tables drivers look things up in: linear interpolation in CasADi (works on floats and MX).

:class:`Table` interpolates ``values(x)`` linearly and holds the end values outside the grid (time
series); :class:`PeriodicTable` wraps ``x`` into one lap ``[0, L)`` first (distance-indexed data).
Both return the same numbers for floats and inside a compiled step.
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np

from racesim.core.errors import ConfigError
from racesim.core.periodic import periodic_rate


def check_grid(x: Any, values: Any, name: str) -> tuple[np.ndarray, np.ndarray]:
    """``x`` and ``values`` as float arrays, or a ConfigError naming ``name``: two or more finite points, one
    value each, ``x`` strictly increasing (what every table here needs)."""
    x = np.asarray(x, float).ravel()
    v = np.asarray(values, float).ravel()
    if len(x) != len(v) or len(x) < 2:
        raise ConfigError(f"{name}: need two or more points and as many values as abscissae", found=(len(x), len(v)))
    if not np.all(np.isfinite(x)) or not np.all(np.isfinite(v)):
        raise ConfigError(f"{name}: values must be finite numbers")
    if np.any(np.diff(x) <= 0):
        raise ConfigError(f"{name}: abscissae must be strictly increasing")
    return x, v


class Table:
    """Linear interpolation with end values held; ``table(x)`` for a float or an MX/SX-free MX ``x``."""

    def __init__(self, x: Any, values: Any, name: str = "table") -> None:
        x, v = check_grid(x, values, name)
        self.x, self.values = x, v
        self._fn = ca.interpolant(name, "linear", [list(x)], list(v))
        self.lo, self.hi = float(x[0]), float(x[-1])

    def __call__(self, x: Any) -> Any:
        xc = ca.fmin(ca.fmax(x, self.lo), self.hi)
        out = self._fn(xc)
        return float(out) if isinstance(out, ca.DM) else out


class PeriodicTable:
    """Linear interpolation over one lap of length ``L``, periodic in ``s``."""

    def __init__(self, s: Any, values: Any, length: float, name: str = "lap_table") -> None:
        s, v = check_grid(s, values, name)
        s_w = np.mod(s, length)
        order = np.argsort(s_w, kind="stable")
        s_w, v = s_w[order], v[order]
        keep = np.r_[True, np.diff(s_w) > 1e-9]
        s_w, v = s_w[keep], v[keep]
        self.length = float(length)
        # pad one period either side so every wrapped s in [0, L) sits inside the grid
        xs = np.r_[s_w[-1] - length, s_w, s_w[0] + length]
        vs = np.r_[v[-1], v, v[0]]
        self.s, self.values = s_w, v
        self._fn = ca.interpolant(name, "linear", [list(xs)], list(vs))

    def __call__(self, s: Any) -> Any:
        sw = s - self.length * ca.floor(s / self.length)
        out = self._fn(sw)
        return float(out) if isinstance(out, ca.DM) else out

    def derivative(self, name: str = "lap_table_rate") -> PeriodicTable:
        """Table of ``d values / ds`` by central differences on the (periodic) grid."""
        return PeriodicTable(self.s, periodic_rate(self.values, self.s, self.length), self.length, name)


class PeriodicVectorTable:
    """Linear interpolation of ``m`` values per point over one lap of length ``L`` (one CasADi interpolant).

    ``values`` has shape ``(N, m)``; ``table(s)`` returns an ``m``-vector (numpy for a float ``s``).
    """

    def __init__(self, s: Any, values: Any, length: float, name: str = "lap_vector_table") -> None:
        s = np.asarray(s, float).ravel()
        v = np.asarray(values, float)
        if v.ndim != 2 or len(s) != len(v) or len(s) < 2 or not np.all(np.isfinite(v)):
            raise ConfigError(f"{name}: need two or more points and an (N, m) array of finite values", found=v.shape)
        s_w = np.mod(s, length)
        order = np.argsort(s_w, kind="stable")
        s_w, v = s_w[order], v[order]
        keep = np.r_[True, np.diff(s_w) > 1e-9]
        s_w, v = s_w[keep], v[keep]
        self.length, self.m = float(length), v.shape[1]
        xs = np.r_[s_w[-1] - length, s_w, s_w[0] + length]
        vs = np.vstack([v[-1], v, v[0]])
        self._fn = ca.interpolant(name, "linear", [list(xs)], vs.ravel().tolist())

    def __call__(self, s: Any) -> Any:
        sw = s - self.length * ca.floor(s / self.length)
        out = self._fn(sw)
        return np.asarray(out).ravel() if isinstance(out, ca.DM) else out
