"""Road-surface component interface (paper Sections 2–3).

A surface maps curvilinear coordinates ``(s, n)`` (distance along the centre line and
lateral offset, m; n positive to the left as in the Darboux frame ``t, n, m``) to a point in
inertial space, and supplies the differential geometry the car model needs. Every method
accepts floats or CasADi symbols.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

from racesim.component import Component


class Surface(Component):
    """A 3D road surface around a closed circuit. See :mod:`racesim.surfaces` for models."""

    kind = "surfaces"

    @property
    @abstractmethod
    def length(self) -> float:
        """Centre-line length of the lap, m."""

    @abstractmethod
    def half_width_left(self, s: Any) -> Any:
        """Distance from the centre line to the left boundary at ``s``, m (positive)."""

    @abstractmethod
    def half_width_right(self, s: Any) -> Any:
        """Distance from the centre line to the right boundary at ``s``, m (positive)."""

    @abstractmethod
    def point(self, s: Any, n: Any) -> Any:
        """Inertial position ``x_P(s, n)`` of eq. (7), a 3-vector, m."""
