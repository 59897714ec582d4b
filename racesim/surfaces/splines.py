"""Periodic quintic splines in ``s`` for closed circuits, numeric (scipy) and symbolic (CasADi MX).

A channel sampled on a grid ``s_0 = 0 < s_1 < ... < s_{N-1} < L`` is interpolated by a periodic
B-spline of degree 5 (C4 everywhere, including across the start line ``s = 0 = L``), so its first
and second derivatives are C3 and C2. Several channels share one knot vector and are evaluated
together. Symbolic evaluation (CasADi MX, exact derivatives, C code generation) looks up the
polynomial piece that holds ``s`` (``casadi.low`` on the breakpoints, one binary search) and
evaluates its Taylor coefficients by Horner's rule: the same spline to round-off. A track's ``q(s)``
and ``dq/ds`` (orders 0-2 of the centre spline, :func:`racesim.model.stepper.track_function`) take 1.0 us
compiled at random ``s`` on the Darlington and Suzuka against 2.2-3.1 us for ``casadi.Function.bspline``
nodes, which search the knots and run de Boor's recursion for every order; on CasADi's virtual
machine, which copies the coefficient table at every evaluation, 37-42 us against 16-25 us.
``s`` is wrapped into ``[0, L)`` first, so any ``s`` is accepted.

Symbols: ``s`` distance along the centre line (m), ``L`` lap length (m).
"""

from __future__ import annotations

import math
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
        self._pieces: tuple[ca.DM, ca.DM, ca.DM] | None = None
        #: breakpoints and the value's piece table as MX constants, shared by every symbolic evaluation
        self._mx: tuple[ca.DM, ca.MX, ca.MX] | None = None
        self._ca: list[ca.Function | None] = [None, None, None]

    def __call__(self, s: Any, order: int = 0) -> np.ndarray:
        """Numeric values (``len(s)`` x ``m``) of the channels or of their ``order``-th s-derivative."""
        return self._spl[order](wrap(s, self.length))

    def pieces(self) -> tuple[ca.DM, ca.DM, ca.DM]:
        """The channels as polynomial pieces: ``(edges, starts, table)``.

        ``edges`` are the breakpoints ``0 = b_0 < ... < b_P = L`` (P + 1), ``starts`` the first P of them;
        column ``i`` of ``table`` (``m (k + 1)`` x P, k the degree) holds the Taylor coefficients of
        ``(s - b_i)^j`` for ``j = 0..k``, power-major, so that on ``[b_i, b_{i+1}]`` the channel ``c`` is
        ``sum_j table[j m + c, i] (s - b_i)^j``.
        """
        if self._pieces is None:
            base = self._spl[0]
            starts = np.unique(np.r_[0.0, base.t[(base.t > 0.0) & (base.t < self.length)]])
            orders = range(base.k + 1)
            taylor = np.stack([base.derivative(j)(starts) / math.factorial(j) if j else base(starts) for j in orders])
            table = taylor.transpose(0, 2, 1).reshape(-1, len(starts))
            self._pieces = (ca.DM(np.append(starts, self.length)), ca.DM(starts), ca.DM(table))
        return self._pieces

    def casadi(self, order: int = 0) -> ca.Function:
        """MX Function ``s_wrapped -> (m x 1)`` of the ``order``-th derivative."""
        if self._ca[order] is None:
            s = ca.MX.sym("s")
            self._ca[order] = ca.Function(f"periodic_spline_d{order}", [s], [self._horner(s, order)])
        return self._ca[order]

    def _horner(self, sw: Any, order: int) -> Any:
        """The ``order``-th derivative at wrapped MX ``sw`` from the piece that holds it.

        Every order reads the value's own coefficients (the ``order``-th derivative of ``sum_j c_j d^j`` has
        the coefficients ``c_j j! / (j - order)!``) from one shared MX constant: CasADi's virtual machine
        copies a constant whole at every evaluation, so one table for the three orders keeps it about as
        fast there as ``Function.bspline`` (three tables took 3x as long)."""
        if self._mx is None:
            edges, starts, table = self.pieces()
            self._mx = (edges, ca.MX(starts), ca.MX(table))
        edges, starts, table = self._mx
        i = ca.low(edges, sw)  # clipped to 0..P-1 (a NaN gives 0: no read out of range)
        ds = sw - starts[i]
        column = table[:, i]
        m = self.m
        degree = (table.size1() // m) - 1

        def coefficient(j: int) -> Any:  # of ds^(j - order) in the order-th derivative
            return column[j * m : (j + 1) * m] * float(math.factorial(j) // math.factorial(j - order))

        value = coefficient(degree)
        for j in range(degree - 1, order - 1, -1):
            value = value * ds + coefficient(j)
        return value

    def symbolic(self, s: Any, order: int = 0) -> Any:
        """The ``order``-th derivative at symbolic (MX) ``s``, an ``m`` x 1 column."""
        if isinstance(s, ca.SX):
            raise TypeError(
                "track splines are CasADi MX nodes: pass s as MX (an SX Function can still be called inside an MX graph)"
            )
        return self._horner(wrap(s, self.length), order)
