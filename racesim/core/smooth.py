"""Smooth replacements for ``abs``, ``min``, ``max`` and ``sign`` on CasADi symbols.

Each takes a smoothing parameter ``eps`` in the units of its argument; as ``eps -> 0`` it
tends to the exact function. They are twice continuously differentiable, which keeps IPOPT's
exact Hessian well behaved.
"""

from __future__ import annotations

from typing import Any

import casadi as ca


def smooth_abs(x: Any, eps: float = 1e-6) -> Any:
    """``sqrt(x^2 + eps^2)``: |x| within eps."""
    return ca.sqrt(x * x + eps * eps)


def smooth_max(a: Any, b: Any, eps: float = 1e-6) -> Any:
    """``(a + b + |a - b|_eps) / 2``: max(a, b) within eps/2."""
    return 0.5 * (a + b + smooth_abs(a - b, eps))


def smooth_min(a: Any, b: Any, eps: float = 1e-6) -> Any:
    """``(a + b - |a - b|_eps) / 2``: min(a, b) within eps/2."""
    return 0.5 * (a + b - smooth_abs(a - b, eps))


def smooth_sign(x: Any, eps: float = 1e-6) -> Any:
    """``x / |x|_eps``."""
    return x / smooth_abs(x, eps)
