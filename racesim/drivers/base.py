"""Driver component interface (forward simulation).

The loop is ``driver.controls(...) -> model step``; a driver sees the time, the state and
the model's named outputs and returns the model's control vector by name.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

from racesim.component import Component


class Driver(Component):
    """A driver: maps what it sees to the model's controls. Subclass and implement :meth:`controls`."""

    kind = "drivers"

    def reset(self, model: Any, surface: Any) -> None:
        """Called once before a run with the assembled model and the road surface."""

    @abstractmethod
    def controls(self, t: float, state: dict[str, float], outputs: dict[str, float]) -> dict[str, float]:
        """Control values by name at time ``t`` (s) for the current state and outputs."""
