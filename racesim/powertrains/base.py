"""Powertrain component interface: power limit, differential, brakes (paper Section 5)."""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

from racesim.core.component import Component, PathConstraint


class Powertrain(Component):
    """Engine, differential and brake system as path constraints on the wheel torques."""

    kind = "powertrains"

    @abstractmethod
    def constraints(self, wheels: Any) -> list[PathConstraint]:
        """Path constraints given the wheel quantities (torques, spins, forces, speed)."""
