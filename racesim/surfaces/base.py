"""Road-surface component interface (paper Sections 2–3) and the sign conventions of racesim.

A surface maps curvilinear coordinates ``(s, n)`` (distance along the centre line and lateral
offset, m) to a point ``x_P(s, n) = x_C(s) + n n(s) + m(s, n) m(s)`` (eq. 7) and supplies the
differential geometry the car model needs.

Conventions (worked out from eqs. 3, 5, 8, 9, 12, 13 and the body axes of MODEL_NOTES §1)
-----------------------------------------------------------------------------------------
* Body axes: x forward, y RIGHT, z DOWN (eq. 9: ``e_z^b = e_m``, tyre loads negative).
* Inertial axes ``e^g``: x, y horizontal, z DOWN; gravity is ``+g e_z^g``. Eq. (5) (with the
  MODEL_NOTES typo fix) ``t = (c_theta c_mu, s_theta c_mu, -s_mu)`` so ``mu > 0`` climbs.
* Darboux frame ``t, n, m`` = columns of ``R = Rz(theta) Ry(mu) Rx(phi)`` (eq. 3). At zero angles
  ``t, n, m = e_x^g, e_y^g, e_z^g``: ``n`` points to the RIGHT of the direction of travel and
  ``m`` points DOWN. The lateral coordinate ``n`` is therefore positive to the right; the left
  boundary is at ``n = -half_width_left``, the right one at ``n = +half_width_right``.
* ``e_m = d_s x_P x d_n x_P / |.|`` (eq. 8) is the downward road normal (``= m`` on the centre
  line), equal to body z (eq. 9). ``m(s, n) > 0`` is road below the tangent plane.
* ``Omega`` (rad/m) is the frame's angular velocity per metre about ``t, n, m`` (eq. 4). About a
  downward axis a left turn is negative: an anticlockwise circuit (seen from above) of left
  turns has ``Omega_z < 0`` and ``theta`` winding by ``-2 pi`` (``turns = -1``). The inside of a
  left turn is ``n < 0``, so ``1 - n Omega_z < 1`` there and the legacy flat-ribbon map
  ``s_dot = (u cos xi - v sin xi)/(1 - n Omega_z)``, ``n_dot = u sin xi + v cos xi``,
  ``xi_dot = omega_z - Omega_z s_dot`` (MODEL_NOTES §4) holds with ``v`` positive right.
* Heading ``chi`` (eq. 12): angle from ``d_s x_P`` to body x, positive yawing right (about the
  downward normal). Co-heading ``xi`` (eq. 13/14) is measured from ``d_n x_P`` to body y.
* Banking on an oval raised on the outside (right) has ``phi < 0``; reported bank/camber angles
  (``lateral_slope_deg``) are positive when the road rises toward +n.
* Plots and 3D exports (:mod:`racesim.surfaces.mesh`) use z UP: ``(x, -y, -z)`` (a half turn
  about x, still right-handed), so an anticlockwise track looks anticlockwise from above.

Interface used by the car model and the OCP (see :class:`racesim.surfaces.road.RoadSurface`)
--------------------------------------------------------------------------------------------
``local_data(s) -> q`` (NQ x 1, DM for numeric s, MX for MX s), ``local_data_names``,
``local_data_grid(s_array) -> (NQ, N)``, ``geometry(q, n) -> Geometry``,
``kinematics(q, n, chi, u, v) -> Kinematics``, ``gravity(q, n, chi, g) -> Gravity``,
``position(s, n)``, ``frame(s)``, ``reversed()``, ``mirrored()``; layout of ``q`` in
:mod:`racesim.surfaces.local_data`.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any

from racesim.core.component import Component


class Surface(Component):
    """A 3D road surface around a closed circuit. See :mod:`racesim.surfaces` for models."""

    kind = "surfaces"

    @property
    @abstractmethod
    def length(self) -> float:
        """Centre-line length of the lap, m."""

    @abstractmethod
    def half_width_left(self, s: Any) -> Any:
        """Distance from the centre line to the left boundary at ``s``, m (positive; boundary at n < 0)."""

    @abstractmethod
    def half_width_right(self, s: Any) -> Any:
        """Distance from the centre line to the right boundary at ``s``, m (positive; boundary at n > 0)."""

    @abstractmethod
    def point(self, s: Any, n: Any) -> Any:
        """Inertial position ``x_P(s, n)`` of eq. (7), a 3-vector, m (inertial z down)."""

    @abstractmethod
    def local_data(self, s: Any) -> Any:
        """Local track data column ``q(s)`` (layout :data:`racesim.surfaces.local_data.LOCAL_DATA`)."""

    @abstractmethod
    def geometry(self, q: Any, n: Any) -> Any:
        """Surface geometry at lateral offset ``n`` from ``q(s)``, in Darboux components."""
