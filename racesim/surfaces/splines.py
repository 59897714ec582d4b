"""Periodic quintic splines in ``s`` for closed circuits, numeric (scipy) and symbolic (CasADi MX).

A channel sampled on a grid ``s_0 = 0 < s_1 < ... < s_{N-1} < L`` is interpolated by a periodic
B-spline of degree 5 (C4 everywhere, including across the start line ``s = 0 = L``), so its first
and second derivatives are C3 and C2. Several channels share one knot vector and are evaluated
together. Symbolic evaluation uses ``casadi.Function.bspline`` (an MX node with exact derivatives
and C code generation); ``s`` is wrapped into ``[0, L)`` first, so any ``s`` is accepted.

Symbols: ``s`` distance along the centre line (m), ``L`` lap length (m).
"""

from __future__ import annotations

from typing import Any

import casadi as ca
import numpy as np
from scipy.interpolate import BSpline, make_interp_spline

DEGREE = 5


def wrap(s: Any, length: float) -> Any:
    """``s`` wrapped into ``[0, L)`` (numpy arrays, floats, or CasADi symbols)."""
    if isinstance(s, (ca.SX, ca.MX, ca.DM)):
        return s - length * ca.floor(s / length)
    return np.mod(np.asarray(s, dtype=float), length)


class PeriodicSpline:
    """Periodic interpolating spline of ``m`` channels (columns of ``values``) over one lap."""

    def __init__(self, s: np.ndarray, values: np.ndarray, length: float, degree: int = DEGREE) -> None:
        s = np.asarray(s, dtype=float)
        values = np.asarray(values, dtype=float)
        if values.ndim == 1:
            values = values[:, None]
        self.length = float(length)
        self.m = values.shape[1]
        grid = np.append(s, self.length)
        data = np.vstack([values, values[:1]])
        self._spl: list[BSpline] = [make_interp_spline(grid, data, k=degree, bc_type="periodic")]
        for _ in range(2):
            self._spl.append(self._spl[-1].derivative())
        self._ca: list[ca.Function | None] = [None, None, None]

    def __call__(self, s: Any, order: int = 0) -> np.ndarray:
        """Numeric values (``len(s)`` x ``m``) of the channels or of their ``order``-th s-derivative."""
        return self._spl[order](wrap(s, self.length))

    def casadi(self, order: int = 0) -> ca.Function:
        """MX Function ``s_wrapped -> (m x 1)`` of the ``order``-th derivative."""
        if self._ca[order] is None:
            spl = self._spl[order]
            coeffs = np.asarray(spl.c)[: len(spl.t) - spl.k - 1]
            self._ca[order] = ca.Function.bspline(
                f"periodic_spline_d{order}", [list(map(float, spl.t))], list(coeffs.ravel()), [spl.k], self.m, {}
            )
        return self._ca[order]

    def symbolic(self, s: Any, order: int = 0) -> Any:
        """The ``order``-th derivative at symbolic (MX) ``s``, an ``m`` x 1 column."""
        if isinstance(s, ca.SX):
            raise TypeError(
                "track splines are CasADi MX nodes: pass s as MX (an SX Function can still be called inside an MX graph)"
            )
        return self.casadi(order)(wrap(s, self.length))
