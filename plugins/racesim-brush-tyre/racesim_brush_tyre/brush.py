"""Isotropic brush tyre with a parabolic pressure distribution (Pacejka, *Tire and Vehicle Dynamics*, §3.2).

Theoretical slips ``sigma_x = kappa / (1 + kappa)``, ``sigma_y = tan(alpha) / (1 + kappa)``,
``sigma = sqrt(sigma_x^2 + sigma_y^2)``, ``theta = C / (3 mu |F_z|)`` with ``C`` the brush
stiffness per unit slip (N). The resultant force is::

    F = mu |F_z| (3 theta sigma - 3 (theta sigma)^2 + (theta sigma)^3)   for theta sigma < 1
    F = mu |F_z|                                                        otherwise

which is twice continuously differentiable at full sliding. Components follow the slip
direction: ``F_x = F sigma_x / sigma``, ``F_y = F sigma_y / sigma``.
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca

from racesim.core.params import quantity
from racesim.tyres.base import Tyre, TyreForces


@attrs.frozen
class BrushParams:
    radius: float = quantity("m", "rolling radius", default=0.36, lower=0.05, upper=2.0)
    mu: float = quantity("-", "friction coefficient", default=1.0, lower=0.0, lower_open=True)
    stiffness: float = quantity(
        "N", "brush slip stiffness C (per unit theoretical slip)", default=1.5e5, lower=0.0, lower_open=True
    )
    eps: float = quantity("-", "regularisation of sigma at zero slip", default=1e-10, lower=0.0, lower_open=True)


class BrushTyre(Tyre):
    """Brush tyre; registry key ``brush`` (entry point of this plug-in package)."""

    key = "brush"
    Params = BrushParams

    def forces(self, kappa: Any, alpha: Any, fz: Any) -> TyreForces:
        p = self.params
        load = ca.sqrt(fz * fz + 1e-6)
        sx = kappa / (1 + kappa)
        sy = ca.tan(alpha) / (1 + kappa)
        sigma = ca.sqrt(sx * sx + sy * sy + p.eps)
        z = p.stiffness * sigma / (3 * p.mu * load)
        shape = ca.if_else(z < 1, 3 * z - 3 * z * z + z * z * z, 1)
        f = p.mu * load * shape
        return TyreForces(fx=f * sx / sigma, fy=f * sy / sigma)
