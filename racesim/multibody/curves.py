"""Tabulated curves as CasADi expressions: suspension kinematics, spring and damper characteristics.

A :class:`Curve` is either a constant or a cubic spline through tabulated points ``(x_k, y_k)``
(``x`` strictly increasing), continued linearly beyond the table with the end slopes, so value and
slope stay continuous everywhere and the second derivative inside the table. Calling it on a number
gives a number (a 1x1 ``DM``), on a symbol an expression: one curve serves a simulation and its
derivatives. Units are those of the table.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np
from scipy.interpolate import CubicSpline


class Curve:
    """``y(x)``: a constant (``Curve.constant(c)``) or a natural cubic spline through a table."""

    def __init__(self, x: Sequence[float], y: Sequence[float], *, monotonic: str | None = None, name: str = "curve"):
        x = np.asarray(x, dtype=float).ravel()
        y = np.asarray(y, dtype=float).ravel()
        if x.size != y.size or x.size < 2:
            raise ValueError(f"{name}: a table of at least two points with as many x as y values")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ValueError(f"{name}: the table must hold finite numbers")
        if np.any(np.diff(x) <= 0):
            raise ValueError(f"{name}: x must be strictly increasing")
        if monotonic == "increasing" and np.any(np.diff(y) <= 0):
            raise ValueError(f"{name}: y must be strictly increasing (a spring or damper characteristic)")
        if monotonic not in (None, "increasing"):
            raise ValueError(f"{name}: monotonic must be None or 'increasing'")
        self.name = name
        self.x, self.y = x, y
        if x.size == 2:
            slope = (y[1] - y[0]) / (x[1] - x[0])
            self._coefficients = np.array([[0.0], [0.0], [slope], [y[0]]])
        else:
            self._coefficients = CubicSpline(x, y, bc_type="natural").c  # (4, n-1), highest power first
        c = self._coefficients
        h = x[-1] - x[-2]
        self._slope_left = c[2, 0]
        self._slope_right = 3 * c[0, -1] * h * h + 2 * c[1, -1] * h + c[2, -1]

    @staticmethod
    def constant(value: float, name: str = "constant") -> Curve:
        curve = Curve.__new__(Curve)
        curve.name = name
        curve.x = curve.y = None
        curve._value = float(value)
        return curve

    @property
    def is_constant(self) -> bool:
        return self.x is None

    def __call__(self, s: Any) -> Any:
        if self.is_constant:
            return 0 * s + self._value
        x, y, c = self.x, self.y, self._coefficients
        out = y[0] + self._slope_left * (s - x[0])  # linear below the table
        for k in range(c.shape[1]):
            d = s - x[k]
            piece = ((c[0, k] * d + c[1, k]) * d + c[2, k]) * d + c[3, k]
            out = ca.if_else(s >= x[k], piece, out)
        return ca.if_else(s >= x[-1], y[-1] + self._slope_right * (s - x[-1]), out)

    def __repr__(self) -> str:
        if self.is_constant:
            return f"Curve.constant({self._value})"
        return f"Curve({self.name}: {self.x.size} points on [{self.x[0]}, {self.x[-1]}])"
