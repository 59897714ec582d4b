"""Force elements of a multibody tree: springs, dampers, bump stops, anti-roll bars, point forces.

An element adds joint forces ``tau`` (one per velocity coordinate, N or N m) and external spatial
forces (one per body, body coordinates at the body origin) at a state ``(q, v)``; a conservative one
also has a potential energy (J), so a tree of conservative elements keeps its total energy
(``tests/multibody/test_conservation.py``). Elements act on a one-coordinate joint (``JointSpring``,
``JointDamper``, ``BumpStop``, ``JointCoupling``, ``AntiRollBar``) or between points of two bodies (``PointSpring``,
``PointDamper``). All CasADi expressions; a characteristic may be a :class:`~racesim.multibody.curves.Curve`.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from racesim.core.smooth import smooth_max
from racesim.multibody.curves import Curve
from racesim.multibody.spatial import as_matrix


class ForceElement:
    """Base: ``forces(tree, q, v, poses, velocities) -> (tau, f_ext)``; ``potential(tree, q, poses)``."""

    conservative = True

    def forces(self, tree: Any, q: Any, v: Any, poses: list, velocities: list) -> tuple[Any, list]:
        raise NotImplementedError

    def potential(self, tree: Any, q: Any, poses: list) -> Any:
        return 0


def _coordinate(tree: Any, body: str | int, x: Any, *, velocity: bool) -> tuple[int, Any]:
    link = tree.links[tree.index(body)]
    index = link.v_index if velocity else link.q_index
    if link.joint.nv != 1 or link.joint.nq != 1:
        raise ValueError(f"body '{link.body.name}': a joint force element needs a one-coordinate joint")
    return link.v_index.start, x[index.start]


def _joint_tau(tree: Any, where: int, value: Any) -> Any:
    tau = ca.DM.zeros(tree.nv) if isinstance(value, (int, float, ca.DM)) else type(value).zeros(tree.nv)
    tau[where] = value
    return tau


class JointSpring(ForceElement):
    """``tau = -(k (q - rest) + preload)`` on body's joint coordinate (a corner spring on a suspension
    travel: ``k`` in N/m, ``preload`` in N), or ``tau = -F(q - rest)`` for a force curve ``F``
    (``stiffness`` a :class:`Curve`, increasing; its potential is then not formed)."""

    def __init__(self, body: str | int, stiffness: float | Curve, rest: float = 0.0, preload: float = 0.0) -> None:
        self.body, self.stiffness, self.rest, self.preload = body, stiffness, float(rest), float(preload)
        self.conservative = not isinstance(stiffness, Curve)

    def _force(self, x: Any) -> Any:
        if isinstance(self.stiffness, Curve):
            return self.stiffness(x - self.rest)
        return self.stiffness * (x - self.rest) + self.preload

    def forces(self, tree, q, v, poses, velocities):
        where, x = _coordinate(tree, self.body, q, velocity=False)
        return _joint_tau(tree, where, -self._force(x)), []

    def potential(self, tree, q, poses):
        if not self.conservative:
            return 0
        _, x = _coordinate(tree, self.body, q, velocity=False)
        d = x - self.rest
        return self.stiffness * d * d / 2 + self.preload * d


class JointDamper(ForceElement):
    """``tau = -c qd`` (N s/m or N m s/rad), or ``tau = -C(qd)`` for a force curve of the speed (bump and
    rebound branches in one increasing table)."""

    conservative = False

    def __init__(self, body: str | int, damping: float | Curve) -> None:
        self.body, self.damping = body, damping

    def forces(self, tree, q, v, poses, velocities):
        where, rate = _coordinate(tree, self.body, v, velocity=True)
        force = self.damping(rate) if isinstance(self.damping, Curve) else self.damping * rate
        return _joint_tau(tree, where, -force), []


class BumpStop(ForceElement):
    """A stop beyond ``upper`` (and below ``lower``) on a joint coordinate: ``k`` times the smoothed
    penetration (``smooth``, same units as ``q``); potential ``k p^2 / 2`` of the exact penetration, so
    with a small ``smooth`` it is conservative to the smoothing."""

    def __init__(self, body: str | int, stiffness: float, upper: float, lower: float = -ca.inf,
                 smooth: float = 1e-4) -> None:  # fmt: skip
        self.body, self.k, self.upper, self.lower, self.smooth = body, float(stiffness), upper, lower, smooth

    def forces(self, tree, q, v, poses, velocities):
        where, x = _coordinate(tree, self.body, q, velocity=False)
        push = self.k * smooth_max(x - self.upper, 0.0, self.smooth)
        if self.lower > -ca.inf:
            push = push - self.k * smooth_max(self.lower - x, 0.0, self.smooth)
        return _joint_tau(tree, where, -push), []

    def potential(self, tree, q, poses):
        _, x = _coordinate(tree, self.body, q, velocity=False)
        over = ca.fmax(x - self.upper, 0)
        energy = self.k * over * over / 2
        if self.lower > -ca.inf:
            under = ca.fmax(self.lower - x, 0)
            energy = energy + self.k * under * under / 2
        return energy


class JointCoupling(ForceElement):
    """A spring and damper on the difference of two joint coordinates ``a`` and ``b``:
    ``tau_a = -(k (q_a - q_b) + c (qd_a - qd_b))``, ``tau_b = -tau_a`` (a shaft's torsional compliance
    between two spins, N m/rad and N m s/rad; a bar between two travels, N/m)."""

    def __init__(self, a: str | int, b: str | int, stiffness: float, damping: float = 0.0) -> None:
        self.a, self.b, self.k, self.c = a, b, float(stiffness), float(damping)
        self.conservative = self.c == 0

    def forces(self, tree, q, v, poses, velocities):
        ia, xa = _coordinate(tree, self.a, q, velocity=False)
        ib, xb = _coordinate(tree, self.b, q, velocity=False)
        _, ra = _coordinate(tree, self.a, v, velocity=True)
        _, rb = _coordinate(tree, self.b, v, velocity=True)
        f = self.k * (xa - xb) + self.c * (ra - rb)
        return _joint_tau(tree, ia, -f) + _joint_tau(tree, ib, f), []

    def potential(self, tree, q, poses):
        _, xa = _coordinate(tree, self.a, q, velocity=False)
        _, xb = _coordinate(tree, self.b, q, velocity=False)
        return self.k * (xa - xb) ** 2 / 2


class AntiRollBar(JointCoupling):
    """A bar resisting the difference of two travels (left and right): ``tau_left = -k (q_l - q_r)``,
    ``tau_right = +k (q_l - q_r)``, ``k`` in N/m of travel difference."""

    def __init__(self, left: str | int, right: str | int, stiffness: float) -> None:
        super().__init__(left, right, stiffness)


class _PointPair(ForceElement):
    def __init__(self, body_a: str | int, point_a: Any, body_b: str | int | None, point_b: Any) -> None:
        self.body_a, self.point_a = body_a, as_matrix(point_a)
        self.body_b, self.point_b = body_b, as_matrix(point_b)  # body_b None: a point fixed in the world

    def _geometry(self, tree, poses, velocities):
        ia = tree.index(self.body_a)
        xa = poses[ia].inverse_point(self.point_a)
        va = _point_velocity(poses[ia], velocities[ia], self.point_a) if velocities else None
        if self.body_b is None:
            ib, xb, vb = None, self.point_b, 0 * self.point_b
        else:
            ib = tree.index(self.body_b)
            xb = poses[ib].inverse_point(self.point_b)
            vb = _point_velocity(poses[ib], velocities[ib], self.point_b) if velocities else None
        return ia, ib, xa, xb, va, vb

    def _apply(self, tree, poses, ia, ib, force_on_a):
        f_ext = [None] * len(tree.links)
        f_ext[ia] = _spatial(poses[ia], self.point_a, force_on_a)
        if ib is not None:
            f_ext[ib] = _spatial(poses[ib], self.point_b, -force_on_a)
        return ca.DM.zeros(tree.nv), f_ext


class PointSpring(_PointPair):
    """A linear spring between a point of body ``a`` and one of body ``b`` (or of the world): ``k`` N/m,
    free length ``length`` m; potential ``k (l - length)^2 / 2``."""

    def __init__(self, body_a, point_a, body_b, point_b, stiffness: float, length: float) -> None:
        super().__init__(body_a, point_a, body_b, point_b)
        self.k, self.length = float(stiffness), float(length)

    def forces(self, tree, q, v, poses, velocities):
        ia, ib, xa, xb, _, _ = self._geometry(tree, poses, [])
        d = xb - xa
        span = ca.sqrt(ca.dot(d, d) + 1e-18)
        return self._apply(tree, poses, ia, ib, self.k * (span - self.length) * d / span)

    def potential(self, tree, q, poses):
        _, _, xa, xb, _, _ = self._geometry(tree, poses, [])
        d = xb - xa
        span = ca.sqrt(ca.dot(d, d) + 1e-18)
        return self.k * (span - self.length) ** 2 / 2


class PointDamper(_PointPair):
    """A linear damper along the line between two points: ``c`` N s/m times the rate of the distance."""

    conservative = False

    def __init__(self, body_a, point_a, body_b, point_b, damping: float) -> None:
        super().__init__(body_a, point_a, body_b, point_b)
        self.c = float(damping)

    def forces(self, tree, q, v, poses, velocities):
        ia, ib, xa, xb, va, vb = self._geometry(tree, poses, velocities)
        d = xb - xa
        span = ca.sqrt(ca.dot(d, d) + 1e-18)
        e = d / span
        rate = ca.dot(vb - va, e)
        return self._apply(tree, poses, ia, ib, self.c * rate * e)


def _point_velocity(pose: Any, body_velocity: Any, point: Any) -> Any:
    """World-coordinate velocity (m/s) of a body-fixed point from the body's spatial velocity (body coordinates)."""
    w, v0 = body_velocity[:3], body_velocity[3:]
    return ca.mtimes(pose.E.T, v0 + ca.cross(w, point))


def _spatial(pose: Any, point: Any, force_world: Any) -> Any:
    f = ca.mtimes(pose.E, force_world)
    return ca.vertcat(ca.cross(point, f), f)
