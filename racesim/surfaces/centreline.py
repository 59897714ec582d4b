"""The centre line of a closed circuit: Euler angles on a periodic spline, curvatures, frame, position.

The Darboux frame is ``R = Rz(theta) Ry(mu) Rx(phi)`` (eq. 3), columns ``t, n, m``. On the grid
``s_k`` the file gives ``theta, mu, phi``; ``theta`` winds by ``2 pi turns`` over the lap, so the
spline carries the periodic part ``theta - 2 pi turns s / L`` and the derivatives add the
constant rate back. Curvatures follow from eq. (4) (and their s-derivatives by differentiating
it); the position of the centre line is ``x_C = origin + integral of t ds`` (eq. 5 with the
MODEL_NOTES §1 correction ``t = (c_theta c_mu, s_theta c_mu, -s_mu)``), evaluated by 8-point
Gauss–Legendre quadrature on every grid interval (exact to round-off for this smooth integrand).

Inertial axes are x, y horizontal and z DOWN (gravity is ``+g e_z^g``), so ``mu > 0`` climbs and
an anticlockwise circuit seen from above has ``theta`` decreasing (``turns = -1``).

Symbols: ``theta`` yaw, ``mu`` inclination, ``phi`` camber (rad); ``Omega_x,y,z`` (rad/m).
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from racesim.surfaces.splines import PeriodicSpline, wrap

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


def rotation(theta: Any, mu: Any, phi: Any) -> np.ndarray:
    """Eq. (3) for arrays of angles: shape (..., 3, 3), columns t, n, m."""
    ct, st = np.cos(theta), np.sin(theta)
    cm, sm = np.cos(mu), np.sin(mu)
    cp, sp = np.cos(phi), np.sin(phi)
    R = np.empty((*np.shape(theta), 3, 3))
    R[..., 0, 0] = ct * cm
    R[..., 0, 1] = ct * sm * sp - st * cp
    R[..., 0, 2] = ct * sm * cp + st * sp
    R[..., 1, 0] = st * cm
    R[..., 1, 1] = st * sm * sp + ct * cp
    R[..., 1, 2] = st * sm * cp - ct * sp
    R[..., 2, 0] = -sm
    R[..., 2, 1] = cm * sp
    R[..., 2, 2] = cm * cp
    return R


def curvatures(mu: Any, phi: Any, d1: tuple[Any, Any, Any], d2: tuple[Any, Any, Any]) -> tuple[list[Any], list[Any]]:
    """Eq. (4) and its s-derivative: ``([Ox, Oy, Oz], [Ox', Oy', Oz'])`` from the Euler angles.

    ``d1 = (theta', mu', phi')``, ``d2 = (theta'', mu'', phi'')``. Works on floats, DM, SX, MX.
    """
    th1, mu1, ph1 = d1
    th2, mu2, ph2 = d2
    cm, sm, cp, sp = ca.cos(mu), ca.sin(mu), ca.cos(phi), ca.sin(phi)
    Ox = ph1 - sm * th1
    Oy = cp * mu1 + cm * sp * th1
    Oz = -sp * mu1 + cm * cp * th1
    dOx = ph2 - cm * mu1 * th1 - sm * th2
    dOy = -sp * ph1 * mu1 + cp * mu2 + (-sm * mu1 * sp + cm * cp * ph1) * th1 + cm * sp * th2
    dOz = -cp * ph1 * mu1 - sp * mu2 + (-sm * mu1 * cp - cm * sp * ph1) * th1 + cm * cp * th2
    return [Ox, Oy, Oz], [dOx, dOy, dOz]


def euler_rates(mu: float, phi: float, omega: np.ndarray) -> np.ndarray:
    """Inverse of eq. (4) (MODEL_NOTES §1): ``(theta', mu', phi')`` from ``Omega``."""
    Ox, Oy, Oz = omega
    a = Oy * math.sin(phi) + Oz * math.cos(phi)
    return np.array([a / math.cos(mu), Oy * math.cos(phi) - Oz * math.sin(phi), Ox + math.tan(mu) * a])


def euler_from_curvatures(
    s: np.ndarray, omega: np.ndarray, length: float, start: tuple[float, float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Integrate the inverse of eq. (4) over one lap: Euler angles on ``s`` (3 x N) and at ``L``."""
    spl = PeriodicSpline(s, np.asarray(omega, dtype=float).T, length)

    def rhs(x: float, y: np.ndarray) -> np.ndarray:
        return euler_rates(y[1], y[2], spl(np.array([x]))[0])

    grid = np.append(s, length)
    sol = solve_ivp(rhs, (0.0, length), np.asarray(start, float), t_eval=grid, rtol=1e-11, atol=1e-12, method="DOP853")
    return sol.y[:, :-1], sol.y[:, -1]


class CentreLine:
    """Periodic centre line from Euler angles on a grid, with extra channels splined alongside.

    ``channels`` (N x k) are any further per-s data (half-widths, camber coefficients) that share
    the spline (their derivatives come with it).
    """

    def __init__(
        self,
        s: np.ndarray,
        theta: np.ndarray,
        mu: np.ndarray,
        phi: np.ndarray,
        length: float,
        turns: float,
        origin: np.ndarray,
        channels: np.ndarray,
    ) -> None:
        self.s = np.asarray(s, float)
        self.length = float(length)
        self.turns = float(turns)
        self.rate = 2.0 * math.pi * self.turns / self.length
        self.origin = np.asarray(origin, float)
        theta_p = np.asarray(theta, float) - self.rate * self.s
        data = np.column_stack([theta_p, mu, phi, channels])
        self.spline = PeriodicSpline(self.s, data, self.length)
        self.nchannels = data.shape[1] - 3
        self._build_position_table()

    # --- numeric evaluation -----------------------------------------------------
    def euler(self, s: Any) -> np.ndarray:
        """``(theta, mu, phi)`` at numeric ``s`` (N x 3); theta unwrapped from its value at s = 0."""
        s = np.atleast_1d(np.asarray(s, float))
        e = self.spline(s)[:, :3].copy()
        e[:, 0] += self.rate * s
        return e

    def frame(self, s: Any) -> np.ndarray:
        """Darboux frame at numeric ``s``: (N, 3, 3), columns t, n, m in inertial axes (z down)."""
        e = self.euler(s)
        return rotation(e[:, 0], e[:, 1], e[:, 2])

    def tangent(self, s: np.ndarray) -> np.ndarray:
        e = self.euler(s)
        cm = np.cos(e[:, 1])
        return np.column_stack([np.cos(e[:, 0]) * cm, np.sin(e[:, 0]) * cm, -np.sin(e[:, 1])])

    def _integral(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        half, mid = 0.5 * (b - a), 0.5 * (b + a)
        pts = mid[:, None] + half[:, None] * _GL_X[None, :]
        t = self.tangent(pts.ravel()).reshape(len(a), len(_GL_X), 3)
        return half[:, None] * np.einsum("k,nkd->nd", _GL_W, t)

    def _build_position_table(self) -> None:
        grid = np.append(self.s, self.length)
        pieces = self._integral(grid[:-1], grid[1:])
        self._knots = grid
        self._table = self.origin + np.vstack([np.zeros(3), np.cumsum(pieces, axis=0)])

    def closure_error(self) -> np.ndarray:
        """``x_C(L) - x_C(0)`` (m): zero for a closed circuit."""
        return self._table[-1] - self._table[0]

    def position(self, s: Any, *, wrap_lap: bool = True) -> np.ndarray:
        """Centre-line point ``x_C(s)`` (N x 3, inertial, z down). ``s`` is wrapped into one lap."""
        s = np.atleast_1d(np.asarray(s, float))
        sw = wrap(s, self.length) if wrap_lap else s
        k = np.clip(np.searchsorted(self._knots, sw, side="right") - 1, 0, len(self.s) - 1)
        return self._table[k] + self._integral(self._knots[k], sw)

    # --- local data -------------------------------------------------------------
    def derived(self, E: Any, E1: Any, E2: Any) -> tuple[list[Any], list[Any], Any, Any]:
        """Curvatures, their derivatives, mu and phi from spline rows (DM or MX, rows = channels)."""
        d1 = (E1[0, :] + self.rate, E1[1, :], E1[2, :])
        d2 = (E2[0, :], E2[1, :], E2[2, :])
        omega, domega = curvatures(E[1, :], E[2, :], d1, d2)
        return omega, domega, E[1, :], E[2, :]
