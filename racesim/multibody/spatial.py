"""Spatial (6D) vector algebra after Featherstone, *Rigid Body Dynamics Algorithms* (2008), ch. 2.

Every function takes and returns CasADi matrices (``SX``, ``MX`` or ``DM``); numbers and numpy
arrays are accepted and give ``DM``. So one set of formulas serves a numeric evaluation, a
symbolic model and its derivatives.

Conventions
    A spatial **motion** vector is ``[omega; v]`` (angular first; ``v`` the velocity of the body-fixed
    point at the frame's origin), a spatial **force** ``[n; f]`` (moment about the origin first),
    both in the coordinates of one frame. Units: rad/s and m/s; N m and N.

    A :class:`Transform` ``X`` from frame A to frame B holds ``E`` (3x3, B coordinates = ``E`` times A
    coordinates; ``E = R^T`` for the rotation ``R`` whose columns are B's axes in A) and ``r`` (B's
    origin in A coordinates, m). Its motion matrix is ``[[E, 0], [-E r^, E]]`` (``r^`` the cross-product
    matrix) and it maps motion and force vectors from A to B coordinates.

    Spatial inertia at a frame: ``[[I_c + m c^ c^T, m c^], [m c^T, m 1]]`` for mass ``m`` (kg), mass
    centre ``c`` (m) and rotational inertia ``I_c`` about the mass centre (kg m^2), all in that frame.
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca
import numpy as np


def as_matrix(x: Any) -> Any:
    """A CasADi matrix of ``x``: SX, MX and DM unchanged, numbers, lists and numpy arrays as DM."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return x
    return ca.DM(np.asarray(x, dtype=float))


def skew(v: Any) -> Any:
    """The cross-product matrix ``v^`` of a 3-vector: ``skew(v) @ w = v x w``."""
    v = as_matrix(v)
    z = 0 * v[0]
    return ca.vertcat(
        ca.horzcat(z, -v[2], v[1]),
        ca.horzcat(v[2], z, -v[0]),
        ca.horzcat(-v[1], v[0], z),
    )


def vee(m: Any) -> Any:
    """The 3-vector of a skew-symmetric matrix (its antisymmetric part)."""
    return ca.vertcat(m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]) / 2


def rotation(axis: Any, angle: Any) -> Any:
    """The rotation matrix ``R`` (columns: the rotated frame's axes) about a unit ``axis`` by ``angle``
    (rad, right-handed; Rodrigues' formula)."""
    k = skew(axis)
    return ca.DM.eye(3) + ca.sin(angle) * k + (1 - ca.cos(angle)) * ca.mtimes(k, k)


def quaternion_rotation(quat: Any) -> Any:
    """The rotation matrix of a unit quaternion ``(x, y, z, w)`` (Pinocchio's order; not normalised here)."""
    x, y, z, w = (quat[i] for i in range(4))
    return ca.vertcat(
        ca.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        ca.horzcat(2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        ca.horzcat(2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def crm(m: Any) -> Any:
    """Motion cross product ``m x`` as a 6x6 matrix: ``[[w^, 0], [v^, w^]]``."""
    m = as_matrix(m)
    w, v = skew(m[:3]), skew(m[3:])
    return ca.vertcat(ca.horzcat(w, ca.DM.zeros(3, 3)), ca.horzcat(v, w))


def crf(m: Any) -> Any:
    """Force cross product ``m x*`` as a 6x6 matrix: ``-crm(m)^T``."""
    return -crm(m).T


def spatial_inertia(mass: Any, com: Any, inertia: Any) -> Any:
    """The 6x6 spatial inertia of a body at a frame: mass (kg), mass centre ``com`` (m) and the
    rotational inertia about the mass centre (3x3, kg m^2), in that frame's coordinates."""
    c = skew(com)
    inertia = as_matrix(inertia)
    return ca.vertcat(
        ca.horzcat(inertia + mass * ca.mtimes(c, c.T), mass * c),
        ca.horzcat(mass * c.T, mass * ca.DM.eye(3)),
    )


@attrs.frozen
class Transform:
    """A coordinate transform from frame A to frame B (module docstring): ``E`` (3x3), ``r`` (3, m)."""

    E: Any
    r: Any

    @staticmethod
    def identity() -> Transform:
        return Transform(ca.DM.eye(3), ca.DM.zeros(3))

    @staticmethod
    def from_pose(rotation_matrix: Any, origin: Any) -> Transform:
        """The transform into a frame whose axes (columns of ``rotation_matrix``) and origin (m) are given
        in the current frame: ``E = R^T``, ``r = origin``."""
        return Transform(as_matrix(rotation_matrix).T, as_matrix(origin))

    @property
    def rotation(self) -> Any:
        """B's axes in A coordinates (``E^T``)."""
        return self.E.T

    def matrix(self) -> Any:
        """The 6x6 motion transform ``[[E, 0], [-E r^, E]]``."""
        E = as_matrix(self.E)
        return ca.vertcat(ca.horzcat(E, ca.DM.zeros(3, 3)), ca.horzcat(-ca.mtimes(E, skew(self.r)), E))

    def force_matrix(self) -> Any:
        """The 6x6 force transform ``[[E, -E r^], [0, E]]`` (the inverse transpose of :meth:`matrix`)."""
        E = as_matrix(self.E)
        return ca.vertcat(ca.horzcat(E, -ca.mtimes(E, skew(self.r))), ca.horzcat(ca.DM.zeros(3, 3), E))

    def apply_motion(self, m: Any) -> Any:
        m = as_matrix(m)
        w = ca.mtimes(self.E, m[:3])
        v = ca.mtimes(self.E, m[3:] - ca.cross(self.r, m[:3]))
        return ca.vertcat(w, v)

    def apply_force(self, f: Any) -> Any:
        f = as_matrix(f)
        n = ca.mtimes(self.E, f[:3] - ca.cross(self.r, f[3:]))
        return ca.vertcat(n, ca.mtimes(self.E, f[3:]))

    def inverse_apply_force(self, f: Any) -> Any:
        """A force in B coordinates expressed in A coordinates (``X^T f``)."""
        f = as_matrix(f)
        lin = ca.mtimes(self.E.T, f[3:])
        return ca.vertcat(ca.mtimes(self.E.T, f[:3]) + ca.cross(self.r, lin), lin)

    def inverse_apply_motion(self, m: Any) -> Any:
        """A motion in B coordinates expressed in A coordinates (``X^-1 m``)."""
        m = as_matrix(m)
        w = ca.mtimes(self.E.T, m[:3])
        return ca.vertcat(w, ca.mtimes(self.E.T, m[3:]) + ca.cross(self.r, w))

    def then(self, other: Transform) -> Transform:
        """The transform A -> C of ``self`` (A -> B) followed by ``other`` (B -> C)."""
        return Transform(ca.mtimes(other.E, self.E), self.r + ca.mtimes(self.E.T, other.r))

    def inverse(self) -> Transform:
        return Transform(self.E.T, -ca.mtimes(self.E, self.r))

    def point(self, p: Any) -> Any:
        """A point's B coordinates from its A coordinates (m)."""
        return ca.mtimes(self.E, as_matrix(p) - self.r)

    def inverse_point(self, p: Any) -> Any:
        """A point's A coordinates from its B coordinates (m)."""
        return self.r + ca.mtimes(self.E.T, as_matrix(p))
