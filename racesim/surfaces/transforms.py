"""Running-direction transforms of surface data (Appendix 1, Table A1).

Two involutions on the grid data, both exact (no resampling: the reversed grid is ``L - s_k``):

* :func:`reverse_params`: the same road driven the other way round. ``s' = L - s``, ``n' = -n``,
  ``t' = -t``, ``n' = -n`` (the frame vector), ``m' = m``. Hence
  ``theta' = theta(L - s') + pi``, ``mu' = -mu``, ``phi' = -phi``, half-widths swap,
  ``a2' = a2``, ``a3' = -a3``, ``a4' = a4``, winding ``turns' = -turns`` and, for the curvatures,
  ``Omega_x' = Omega_x``, ``Omega_y' = Omega_y``, ``Omega_z' = -Omega_z`` at ``L - s'`` (their
  s'-derivatives change sign again). Every point of the road is unchanged:
  ``x_P'(L - s, -n) = x_P(s, n)``.
* :func:`mirror_params`: Table A1 as printed, the survey's y axis flipped (a mirror image run in
  the survey's direction): ``theta -> -theta``, ``mu -> mu``, ``phi -> -phi``,
  ``Omega_x -> -Omega_x``, ``Omega_y -> Omega_y``, ``Omega_z -> -Omega_z``, ``a2 -> a2``,
  ``a3 -> -a3``, half-widths swap. It equals the reversed track only for a track symmetric
  about an axis; the paper's "does not change the track's geometry" holds for lengths and
  curvature magnitudes, not chirality. ``direction: reverse`` in a scenario uses
  :func:`reverse_params`.
"""

from __future__ import annotations

import math
from typing import Any

import attrs
import numpy as np


def _wrap_angle(a: float) -> float:
    return float(a - 2 * math.pi * math.floor((a + math.pi) / (2 * math.pi)))


def reverse_params(p: Any, origin: Any = None) -> Any:
    """Grid data of the same road driven in the opposite direction.

    ``origin`` is the new start point ``x_C(L)`` (default: the old origin, exact for a closed line).
    """
    s = np.asarray(p.s, float)
    N = len(s)
    idx = np.r_[0, np.arange(N - 1, 0, -1)]
    s_new = np.r_[0.0, p.length - s[idx[1:]]]
    theta = np.asarray(p.theta, float)
    theta_L = theta[0] + 2 * math.pi * p.turns  # unwrapped theta at s = L
    th = np.r_[theta_L, theta[idx[1:]]] + math.pi
    th += _wrap_angle(th[0]) - th[0]
    changes: dict[str, Any] = {
        "s": tuple(s_new),
        "theta": tuple(th),
        "mu": tuple(-np.asarray(p.mu, float)[idx]),
        "phi": tuple(-np.asarray(p.phi, float)[idx]),
        "half_width_left": tuple(np.asarray(p.half_width_right, float)[idx]),
        "half_width_right": tuple(np.asarray(p.half_width_left, float)[idx]),
        "turns": -p.turns,
        "origin": tuple(float(v) for v in (p.origin if origin is None else origin)),
    }
    for key, sign in (("a2", 1.0), ("a3", -1.0), ("a4", 1.0)):
        if hasattr(p, key):
            changes[key] = tuple(sign * np.asarray(getattr(p, key), float)[idx])
    return attrs.evolve(p, **changes)


def mirror_params(p: Any) -> Any:
    """Grid data mirrored in the inertial x-z plane (Table A1)."""
    changes: dict[str, Any] = {
        "theta": tuple(-np.asarray(p.theta, float)),
        "phi": tuple(-np.asarray(p.phi, float)),
        "half_width_left": tuple(p.half_width_right),
        "half_width_right": tuple(p.half_width_left),
        "turns": -p.turns,
        "origin": (p.origin[0], -p.origin[1], p.origin[2]),
    }
    if hasattr(p, "a3"):
        changes["a3"] = tuple(-np.asarray(p.a3, float))
    return attrs.evolve(p, **changes)
