"""Powertrain component interface: power limit, differential, brakes (paper Section 5)."""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

import attrs

from racesim.component import Component


@attrs.frozen
class PathConstraint:
    """``lower <= expr <= upper``; ``nominal`` scales it to order one in the NLP."""

    name: str
    expr: Any
    lower: float
    upper: float
    nominal: float = 1.0


class Powertrain(Component):
    """Engine, differential and brake system as path constraints on the wheel torques."""

    kind = "powertrains"

    @abstractmethod
    def constraints(self, wheels: Any) -> list[PathConstraint]:
        """Path constraints given the wheel quantities (torques, spins, forces, speed)."""
