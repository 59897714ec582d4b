"""A fixed-step RK4 step for a multibody state ``x = (q, v, extra)``, compiled as one CasADi Function.

``rate(x)`` gives ``dx/dt`` (configuration rates, accelerations, the rates of any extra states such as
transient tyre slips); after each step the configuration is projected back onto its manifold
(:meth:`racesim.multibody.tree.MultibodyTree.normalise`: unit quaternions). ``step.mapaccum(n)``
advances ``n`` steps in one call.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import casadi as ca


def rk4_step(tree: Any, rate: Callable[[Any], Any], h: float, n_extra: int = 0, name: str = "rk4_step",
             symbol: Any = ca.SX) -> ca.Function:  # fmt: skip
    """``x -> x(t + h)`` for ``x = (q, v, extra)`` of ``tree`` (``n_extra`` extra states), RK4 with step ``h`` (s);
    ``symbol`` ``ca.MX`` for a rate that calls MX-only pieces (track splines)."""
    nq = tree.nq
    x = symbol.sym("x", nq + tree.nv + n_extra)
    f = ca.Function("rate", [x], [rate(x)])
    k1 = f(x)
    k2 = f(x + h / 2 * k1)
    k3 = f(x + h / 2 * k2)
    k4 = f(x + h * k3)
    xn = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function(name, [x], [ca.vertcat(tree.normalise(xn[:nq]), xn[nq:])])
