"""Joints of a multibody tree: the motion of a body's frame relative to its parent's joint frame.

A joint has ``nq`` configuration and ``nv`` velocity coordinates and gives, at ``q`` (and ``qd``):

* ``transform(q)``: the :class:`~racesim.multibody.spatial.Transform` ``X_J`` from the joint's
  predecessor frame to the body frame;
* ``motion_subspace(q)``: ``S`` (6 x nv), the body's spatial velocity relative to the predecessor,
  in body coordinates, is ``S qd``;
* ``bias(q, qd)``: ``c_J``, the velocity-product part of the relative acceleration
  (``a_J = S qdd + c_J``; Featherstone's ring derivative of ``S``, zero where ``S`` is constant);
* ``integrate(q, qd, dt)``: the configuration after moving at ``qd`` for ``dt`` (s).

Kinds: :class:`Revolute` and :class:`Prismatic` (any unit axis), :class:`Fixed`, :class:`FreeFlyer`
(position and unit quaternion ``(x, y, z, w)``; velocity ``[v; omega]`` in body coordinates, linear
first, as Pinocchio's free-flyer), and :class:`CurveJoint`, one coordinate whose frame follows
tabulated curves (a suspension's travel with camber, toe and track change). All formulas are CasADi
expressions, numeric or symbolic alike.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import casadi as ca
import numpy as np

from racesim.multibody.curves import Curve
from racesim.multibody.spatial import Transform, as_matrix, quaternion_rotation, rotation, vee


def _unit(axis: Sequence[float]) -> np.ndarray:
    a = np.asarray(axis, dtype=float).reshape(3)
    norm = float(np.linalg.norm(a))
    if not np.isfinite(norm) or norm < 1e-12:
        raise ValueError(f"a joint axis must be a non-zero vector, got {list(a)}")
    return a / norm


class Joint:
    """Base of the joint kinds (module docstring)."""

    kind: ClassVar[str] = ""
    nq: ClassVar[int] = 0
    nv: ClassVar[int] = 0

    def transform(self, q: Any) -> Transform:
        raise NotImplementedError

    def motion_subspace(self, q: Any) -> Any:
        raise NotImplementedError

    def bias(self, q: Any, qd: Any) -> Any:
        return ca.DM.zeros(6)

    def integrate(self, q: Any, qd: Any, dt: Any) -> Any:
        return as_matrix(q) + as_matrix(qd) * dt

    def rate(self, q: Any, qd: Any) -> Any:
        """``dq/dt`` for the velocity ``qd`` (an ODE integrator's configuration rate)."""
        return as_matrix(qd)

    def normalise(self, q: Any) -> Any:
        """``q`` projected back onto the configuration manifold after an integrator step."""
        return as_matrix(q)

    def neutral(self) -> np.ndarray:
        return np.zeros(self.nq)


class Revolute(Joint):
    """Rotation by ``q`` (rad) about a unit ``axis`` of the predecessor frame."""

    kind = "revolute"
    nq = nv = 1

    def __init__(self, axis: Sequence[float] = (0.0, 0.0, 1.0)) -> None:
        self.axis = _unit(axis)

    def transform(self, q: Any) -> Transform:
        return Transform(rotation(self.axis, q[0]).T, ca.DM.zeros(3))

    def motion_subspace(self, q: Any) -> Any:
        return ca.DM(np.r_[self.axis, 0.0, 0.0, 0.0])


class Prismatic(Joint):
    """Translation by ``q`` (m) along a unit ``axis`` of the predecessor frame."""

    kind = "prismatic"
    nq = nv = 1

    def __init__(self, axis: Sequence[float] = (0.0, 0.0, 1.0)) -> None:
        self.axis = _unit(axis)

    def transform(self, q: Any) -> Transform:
        return Transform(ca.DM.eye(3), ca.DM(self.axis) * q[0])

    def motion_subspace(self, q: Any) -> Any:
        return ca.DM(np.r_[0.0, 0.0, 0.0, self.axis])


class Fixed(Joint):
    """No motion: the body is welded to its predecessor."""

    kind = "fixed"

    def transform(self, q: Any) -> Transform:
        return Transform.identity()

    def motion_subspace(self, q: Any) -> Any:
        return ca.DM.zeros(6, 0)


class FreeFlyer(Joint):
    """Six degrees of freedom: ``q = (x, y, z, qx, qy, qz, qw)`` (the body origin in the predecessor
    frame, m, and the unit quaternion of its orientation), ``qd = (v, omega)`` in body coordinates."""

    kind = "free_flyer"
    nq, nv = 7, 6
    _S: ClassVar[np.ndarray] = np.block([[np.zeros((3, 3)), np.eye(3)], [np.eye(3), np.zeros((3, 3))]])

    def transform(self, q: Any) -> Transform:
        q = as_matrix(q)
        return Transform(quaternion_rotation(q[3:7]).T, q[:3])

    def motion_subspace(self, q: Any) -> Any:
        return ca.DM(self._S)

    def integrate(self, q: Any, qd: Any, dt: Any) -> Any:
        """Position by the body-frame velocity rotated to the predecessor frame; orientation by the
        exponential of the body-frame rotation ``omega dt`` (exact for constant ``qd`` over ``dt``
        to second order in the position), renormalised."""
        q, qd = as_matrix(q), as_matrix(qd)
        R = quaternion_rotation(q[3:7])
        pos = q[:3] + ca.mtimes(R, qd[:3]) * dt
        w = qd[3:] * dt
        angle = ca.sqrt(ca.dot(w, w) + 1e-300)
        half = angle / 2
        axis_sin = ca.if_else(angle > 1e-8, ca.sin(half) / angle, 0.5 - angle * angle / 48) * w
        dq = ca.vertcat(axis_sin, ca.cos(half))  # (x, y, z, w)
        x1, y1, z1, w1 = (q[3 + i] for i in range(4))
        x2, y2, z2, w2 = (dq[i] for i in range(4))
        quat = ca.vertcat(
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        )
        return ca.vertcat(pos, quat / ca.sqrt(ca.dot(quat, quat)))

    def rate(self, q: Any, qd: Any) -> Any:
        """``(R v, q x (omega, 0) / 2)``: the origin's rate in the predecessor frame and the quaternion's."""
        q, qd = as_matrix(q), as_matrix(qd)
        x, y, z, w = (q[3 + i] for i in range(4))
        wx, wy, wz = qd[3], qd[4], qd[5]
        quat_rate = ca.vertcat(
            w * wx + y * wz - z * wy,
            w * wy - x * wz + z * wx,
            w * wz + x * wy - y * wx,
            -(x * wx + y * wy + z * wz),
        )
        return ca.vertcat(ca.mtimes(quaternion_rotation(q[3:7]), qd[:3]), quat_rate / 2)

    def normalise(self, q: Any) -> Any:
        q = as_matrix(q)
        return ca.vertcat(q[:3], q[3:7] / ca.sqrt(ca.dot(q[3:7], q[3:7])))

    def neutral(self) -> np.ndarray:
        return np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])


class CurveJoint(Joint):
    """One coordinate ``q`` (a suspension travel, m) whose frame follows tabulated curves.

    ``translation``: three curves of ``q``, the body origin in the predecessor frame (m);
    ``angles``: three curves, rotations about the predecessor's x, y, z axes applied in that order
    (rad; ``R = Rz(c) Ry(b) Rx(a)``): camber, toe and the like. A curve may be a constant. ``S`` and
    ``c_J`` follow from the curves' first and second derivatives, so the kinematics are exact for the
    curves given.
    """

    kind = "curve"
    nq = nv = 1

    def __init__(self, translation: Sequence[Curve], angles: Sequence[Curve]) -> None:
        if len(translation) != 3 or len(angles) != 3:
            raise ValueError("a curve joint needs three translation curves and three angle curves")
        self.translation = tuple(translation)
        self.angles = tuple(angles)
        z = ca.SX.sym("q")
        R, t = self._pose(z)
        dR, dt = ca.jacobian(ca.vec(R), z), ca.jacobian(t, z)
        S = ca.vertcat(vee(ca.mtimes(R.T, ca.reshape(dR, 3, 3))), ca.mtimes(R.T, dt))
        self._pose_fn = ca.Function("curve_pose", [z], [R, t])
        self._S_fn = ca.Function("curve_S", [z], [S])
        self._dS_fn = ca.Function("curve_dS", [z], [ca.jacobian(S, z)])

    def _pose(self, q: Any) -> tuple[Any, Any]:
        t = ca.vertcat(*(c(q) for c in self.translation))
        a, b, c = (curve(q) for curve in self.angles)
        R = ca.mtimes(rotation((0, 0, 1), c), ca.mtimes(rotation((0, 1, 0), b), rotation((1, 0, 0), a)))
        return R, t

    def transform(self, q: Any) -> Transform:
        R, t = self._pose_fn(q[0])
        return Transform(R.T, t)

    def motion_subspace(self, q: Any) -> Any:
        return self._S_fn(q[0])

    def bias(self, q: Any, qd: Any) -> Any:
        return self._dS_fn(q[0]) * qd[0] * qd[0]


def spatial_cross_check(joint: Joint, q: Any, qd: Any, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """``S qd`` and the same velocity by central differences of the joint's pose, both as numpy arrays
    (a check for a new joint kind: the body-frame angular velocity ``vee(R^T dR/dt)`` and linear
    velocity ``R^T dt/dt``)."""
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)

    def pose(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        X = joint.transform(ca.DM(x))
        return np.asarray(ca.DM(X.E)).T, np.asarray(ca.DM(X.r)).ravel()

    qp = np.asarray(ca.DM(joint.integrate(q, qd, eps))).ravel()
    qm = np.asarray(ca.DM(joint.integrate(q, qd, -eps))).ravel()
    (R, _), (Rp, tp), (Rm, tm) = pose(q), pose(qp), pose(qm)
    dR = (Rp - Rm) / (2 * eps)
    w = np.asarray(ca.DM(vee(ca.DM(R.T @ dR)))).ravel()
    v = R.T @ (tp - tm) / (2 * eps)
    analytic = np.asarray(ca.mtimes(joint.motion_subspace(ca.DM(q)), ca.DM(qd))).ravel()
    return analytic, np.r_[w, v]


__all__ = ["CurveJoint", "Fixed", "FreeFlyer", "Joint", "Prismatic", "Revolute", "spatial_cross_check"]
