"""Aerodynamics component interface (paper Appendix 3).

Coefficients follow the paper's equations (A7)–(A12) and the body axes of eqs. (41)–(46)
(x forward, y right, z down): ``F_ax`` enters (41) with a plus sign, so drag has
``CD_x < 0``; ``F_az`` enters (43) with a minus sign, so downforce has ``CD_z < 0``.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

import attrs

from racesim.core.component import Component


@attrs.frozen
class AeroCoefficients:
    """The six dimensionless coefficients ``CD_x, CD_y, CD_z, CM_x, CM_y, CM_z``."""

    cd_x: Any
    cd_y: Any
    cd_z: Any
    cm_x: Any
    cm_y: Any
    cm_z: Any


@attrs.frozen
class AeroLoads:
    """Forces ``F_ax, F_ay, F_az`` (N) and moments ``M_ax, M_ay, M_az`` (N m), paper signs."""

    f_ax: Any
    f_ay: Any
    f_az: Any
    m_ax: Any
    m_ay: Any
    m_az: Any
    coefficients: AeroCoefficients


class Aero(Component):
    """An aero map: coefficients from (front ride height, rear ride height, roll, side-slip)."""

    kind = "aero"

    @abstractmethod
    def coefficients(self, front_ride_height: Any, rear_ride_height: Any, roll: Any, sideslip: Any) -> AeroCoefficients:
        """Coefficients at ride heights (m), roll (rad) and side-slip (rad)."""

    @abstractmethod
    def loads(self, speed: Any, front_ride_height: Any, rear_ride_height: Any, roll: Any, sideslip: Any) -> AeroLoads:
        """Forces and moments (A7)–(A12) at forward speed ``speed`` (m/s)."""

    def constraints(self, front_ride_height: Any, rear_ride_height: Any, roll: Any, sideslip: Any) -> list[Any]:
        """Path constraints of the lap problem on the map's inputs (``PathConstraint`` list; none here)."""
        return []
