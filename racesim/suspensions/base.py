"""Suspension component interface (paper Appendices 4–5).

Corner order everywhere is fr, fl, rr, rl. Loads ``fz`` are signed (negative in contact);
the suspension works with magnitudes ``|F_z|``.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

import attrs

from racesim.core.component import Component


@attrs.frozen
class StaticSetup:
    """Appendix 5 result: CoG offsets ``c``, ``d`` (m), corner travel ``X`` and preloads ``p`` (m)."""

    c: float
    d: float
    X: tuple[float, float, float, float]
    p: tuple[float, float, float, float]


@attrs.frozen
class Posture:
    """Chassis posture from the four loads: ride heights (m), roll, pitch (rad), heave (m)."""

    front_ride_height: Any
    rear_ride_height: Any
    roll: Any
    pitch: Any
    heave: Any


class Suspension(Component):
    """Corner springs with preloads: static set-up, the fourth equation, chassis posture."""

    kind = "suspensions"

    @abstractmethod
    def static_setup(self, chassis: Any) -> StaticSetup:
        """Solve (A27)–(A41) for the chassis (Table A2 corner masses and geometry)."""

    @abstractmethod
    def fourth_equation(self, fz: Any, chassis: Any) -> Any:
        """Residual of the fourth (co-planarity) equation (A13)/(A14) for loads ``fz``."""

    @abstractmethod
    def posture(self, fz: Any, chassis: Any) -> Posture:
        """Ride heights, roll, pitch and heave for loads ``fz`` (A13)–(A16), points P1–P7."""
