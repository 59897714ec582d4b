"""Tyre component interface.

Conventions (MODEL_NOTES §1–2): wheel frame x forward, y right; ``fz`` is the signed
normal load, **negative** in contact (Table A3); ``kappa`` is the longitudinal slip ratio,
``alpha`` the lateral slip angle in radians. Forces are returned in the wheel frame, N.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

import attrs

from racesim.core.component import Component


@attrs.frozen
class TyreForces:
    """Tyre forces in the wheel frame: ``fx`` longitudinal, ``fy`` lateral (y right), N."""

    fx: Any
    fy: Any


class Tyre(Component):
    """A tyre: forces from slip and load. Subclass and implement :meth:`forces`."""

    kind = "tyres"

    @abstractmethod
    def forces(self, kappa: Any, alpha: Any, fz: Any) -> TyreForces:
        """Wheel-frame forces for slip ratio ``kappa`` (-), slip angle ``alpha`` (rad) and
        signed normal load ``fz`` (N, negative in contact). Floats or CasADi symbols."""

    #: whether :meth:`forces_cambered` uses the camber (the multibody car passes it to every tyre)
    uses_camber = False

    def forces_cambered(self, kappa: Any, alpha: Any, fz: Any, camber: Any) -> TyreForces:
        """:meth:`forces` at camber ``camber`` (rad: the wheel's rotation about its forward axis, top to the
        right positive, relative to the road normal). A tyre without camber terms (the paper's) ignores it."""
        return self.forces(kappa, alpha, fz)

    @property
    def radius(self) -> Any:
        """Rolling radius, m (Table A2 ``R_ij``)."""
        return self.params.radius
