"""A kinematic tree of rigid bodies and its dynamics algorithms (Featherstone, *Rigid Body Dynamics
Algorithms*, 2008: RNEA ch. 5.3, CRBA ch. 6.2, ABA ch. 7.3).

Bodies are added parent first, so a tree cannot hold a loop; body 0 is the world (``parent = -1``
for a body on the world). Each body ``i`` has a joint (:mod:`racesim.multibody.joints`) between its
parent's frame and its own, placed in the parent frame by a fixed transform ``X_T`` (the joint
frame), so the parent-to-body transform is ``X_J(q_i) X_T``. A body's inertia is given in its own
frame.

Coordinates: ``q`` stacks the joints' configuration coordinates in body order, ``v`` (and the
accelerations and joint forces ``tau``) their velocity coordinates. Gravity is a 3-vector in world
coordinates (m/s^2): racesim's tracks have z down, so ``(0, 0, 9.81)``; Pinocchio's default is
``(0, 0, -9.81)`` with z up. External forces: a spatial force per body (N m, N) in body coordinates
at the body origin (:func:`point_force` makes one from a force at a point).

Every algorithm is written with CasADi operations: numbers give numbers (``DM``), symbols give
expressions, and :meth:`MultibodyTree.functions` compiles them as ``ca.Function``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.multibody.joints import Joint
from racesim.multibody.spatial import Transform, as_matrix, crf, crm, spatial_inertia


@attrs.frozen
class Body:
    """A rigid body: ``mass`` (kg), mass centre ``com`` (m, body frame) and rotational inertia ``inertia``
    about the mass centre (3x3, kg m^2, body axes); checked positive (a mass > 0, a symmetric positive-
    definite inertia obeying the triangle inequality)."""

    name: str
    mass: float
    com: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia: np.ndarray = attrs.field(factory=lambda: np.eye(3) * 1e-3, eq=False)

    def __attrs_post_init__(self) -> None:
        check_body(self.name, self.mass, self.com, self.inertia)

    def spatial_inertia(self) -> Any:
        return spatial_inertia(self.mass, ca.DM(self.com), ca.DM(np.asarray(self.inertia, dtype=float)))


def check_body(name: str, mass: float, com: Sequence[float], inertia: Any) -> None:
    """Raise ValueError unless the body's mass, mass centre and inertia are physical."""
    if not (np.isfinite(mass) and mass > 0):
        raise ValueError(f"body '{name}': mass must be a positive number, got {mass}")
    if len(com) != 3 or not np.all(np.isfinite(com)):
        raise ValueError(f"body '{name}': com must be three finite numbers")
    J = np.asarray(inertia, dtype=float)
    if J.shape != (3, 3) or not np.all(np.isfinite(J)):
        raise ValueError(f"body '{name}': inertia must be a 3x3 matrix of finite numbers")
    if not np.allclose(J, J.T, rtol=1e-9, atol=1e-12 * max(1.0, float(np.abs(J).max()))):
        raise ValueError(f"body '{name}': inertia must be symmetric")
    principal = np.linalg.eigvalsh(J)
    if principal[0] <= 0:
        raise ValueError(f"body '{name}': inertia must be positive definite (principal moments {principal})")
    a, b, c = principal
    if c > a + b + 1e-9 * c:
        raise ValueError(f"body '{name}': principal moments {principal} break the triangle inequality")


@attrs.frozen
class Link:
    """Body ``body`` on joint ``joint`` from parent ``parent`` (index, -1 the world) at placement ``X_T``."""

    body: Body
    joint: Joint
    parent: int
    placement: Transform
    q_index: slice
    v_index: slice


class MultibodyTree:
    """Rigid bodies joined in a tree (module docstring)."""

    def __init__(self, gravity: Sequence[float] = (0.0, 0.0, 9.81)) -> None:
        self.links: list[Link] = []
        #: force elements (racesim.multibody.forces): springs, dampers, stops, bars, point forces
        self.elements: list[Any] = []
        self.gravity = np.asarray(gravity, dtype=float).reshape(3)
        self.nq = 0
        self.nv = 0

    # ------------------------------------------------------------------ building
    def add(self, body: Body, joint: Joint, parent: str | int | None = None, placement: Transform | None = None) -> int:
        """Add ``body`` on ``joint`` to ``parent`` (a body name or index; None: the world); returns its index."""
        if body.name in self.names:
            raise ValueError(f"body '{body.name}' added twice")
        index = self.index(parent) if parent is not None else -1
        link = Link(
            body,
            joint,
            index,
            placement or Transform.identity(),
            slice(self.nq, self.nq + joint.nq),
            slice(self.nv, self.nv + joint.nv),
        )
        self.links.append(link)
        self.nq += joint.nq
        self.nv += joint.nv
        return len(self.links) - 1

    def add_element(self, element: Any) -> Any:
        """Add a force element (:mod:`racesim.multibody.forces`); returns it."""
        self.elements.append(element)
        return element

    @property
    def names(self) -> list[str]:
        return [link.body.name for link in self.links]

    def index(self, body: str | int) -> int:
        if isinstance(body, int):
            if not -1 <= body < len(self.links):
                raise ValueError(f"no body {body}")
            return body
        if body not in self.names:
            raise ValueError(f"no body named '{body}' (bodies: {', '.join(self.names) or 'none'})")
        return self.names.index(body)

    def neutral(self) -> np.ndarray:
        """The neutral configuration (zero angles and travels, identity quaternions)."""
        return np.concatenate([link.joint.neutral() for link in self.links]) if self.links else np.zeros(0)

    # ------------------------------------------------------------------ kinematics
    def _joint_state(self, link: Link, q: Any, v: Any) -> tuple[Transform, Any, Any, Any]:
        qi = q[link.q_index] if link.joint.nq else ca.DM.zeros(0)
        vi = v[link.v_index] if link.joint.nv else ca.DM.zeros(0)
        XJ = link.joint.transform(qi)
        X = link.placement.then(XJ)  # parent frame -> body frame
        S = link.joint.motion_subspace(qi)
        vJ = ca.mtimes(S, vi) if link.joint.nv else ca.DM.zeros(6)
        cJ = link.joint.bias(qi, vi) if link.joint.nv else ca.DM.zeros(6)
        return X, S, vJ, cJ

    def placements(self, q: Any) -> list[Transform]:
        """Each body's transform from the world frame (its pose: ``X.rotation`` its axes and ``X.r`` its
        origin in world coordinates, m)."""
        q = as_matrix(q)
        out: list[Transform] = []
        for link in self.links:
            X, *_ = self._joint_state(link, q, ca.DM.zeros(self.nv))
            out.append(X if link.parent < 0 else out[link.parent].then(X))
        return out

    def velocities(self, q: Any, v: Any) -> list[Any]:
        """Each body's spatial velocity in body coordinates (rad/s, m/s)."""
        q, v = as_matrix(q), as_matrix(v)
        out: list[Any] = []
        for link in self.links:
            X, _, vJ, _ = self._joint_state(link, q, v)
            out.append(vJ if link.parent < 0 else X.apply_motion(out[link.parent]) + vJ)
        return out

    # ------------------------------------------------------------------ dynamics
    def _base_acceleration(self) -> Any:
        return ca.vertcat(ca.DM.zeros(3), -ca.DM(self.gravity))  # gravity as a fictitious base acceleration

    def rnea(self, q: Any, v: Any, a: Any, f_ext: Sequence[Any] | None = None) -> Any:
        """Inverse dynamics: the joint forces ``tau`` (N m or N per velocity coordinate) that give the
        accelerations ``a`` at ``(q, v)`` under gravity and the external forces ``f_ext``."""
        q, v, a = as_matrix(q), as_matrix(v), as_matrix(a)
        n = len(self.links)
        X, S, vel, acc, f = [None] * n, [None] * n, [None] * n, [None] * n, [None] * n
        a0 = self._base_acceleration()
        for i, link in enumerate(self.links):
            X[i], S[i], vJ, cJ = self._joint_state(link, q, v)
            ai = a[link.v_index] if link.joint.nv else ca.DM.zeros(0)
            v_parent = ca.DM.zeros(6) if link.parent < 0 else vel[link.parent]
            a_parent = a0 if link.parent < 0 else acc[link.parent]
            vel[i] = X[i].apply_motion(v_parent) + vJ
            acc[i] = X[i].apply_motion(a_parent) + (ca.mtimes(S[i], ai) if link.joint.nv else 0) + cJ
            acc[i] = acc[i] + ca.mtimes(crm(vel[i]), vJ)
            inertia = link.body.spatial_inertia()
            f[i] = ca.mtimes(inertia, acc[i]) + ca.mtimes(crf(vel[i]), ca.mtimes(inertia, vel[i]))
            if f_ext is not None and f_ext[i] is not None:
                f[i] = f[i] - as_matrix(f_ext[i])
        tau = [None] * n
        for i in range(n - 1, -1, -1):
            link = self.links[i]
            if link.joint.nv:
                tau[i] = ca.mtimes(S[i].T, f[i])
            if link.parent >= 0:
                f[link.parent] = f[link.parent] + X[i].inverse_apply_force(f[i])
        parts = [tau[i] for i in range(n) if self.links[i].joint.nv]
        return ca.vertcat(*parts) if parts else ca.DM.zeros(0)

    def bias_forces(self, q: Any, v: Any, f_ext: Sequence[Any] | None = None) -> Any:
        """``C(q, v) v + g(q)`` less the external forces' share: :meth:`rnea` at zero acceleration."""
        return self.rnea(q, v, ca.DM.zeros(self.nv), f_ext)

    def mass_matrix(self, q: Any) -> Any:
        """The joint-space mass matrix ``M(q)`` (nv x nv) by the composite-rigid-body algorithm."""
        q = as_matrix(q)
        n = len(self.links)
        X, S = [None] * n, [None] * n
        composite = [None] * n
        for i, link in enumerate(self.links):
            X[i], S[i], _, _ = self._joint_state(link, q, ca.DM.zeros(self.nv))
            composite[i] = link.body.spatial_inertia()
        for i in range(n - 1, -1, -1):
            p = self.links[i].parent
            if p >= 0:
                Xm = X[i].matrix()
                composite[p] = composite[p] + ca.mtimes(Xm.T, ca.mtimes(composite[i], Xm))
        M = ca.DM.zeros(self.nv, self.nv) if isinstance(q, ca.DM) else type(q).zeros(self.nv, self.nv)
        for i in range(n):
            link = self.links[i]
            if not link.joint.nv:
                continue
            F = ca.mtimes(composite[i], S[i])
            M[link.v_index, link.v_index] = ca.mtimes(S[i].T, F)
            j = i
            while self.links[j].parent >= 0:
                F = ca.mtimes(X[j].matrix().T, F)
                j = self.links[j].parent
                lj = self.links[j]
                if lj.joint.nv:
                    block = ca.mtimes(F.T, S[j])
                    M[link.v_index, lj.v_index] = block
                    M[lj.v_index, link.v_index] = block.T
        return M

    def aba(self, q: Any, v: Any, tau: Any, f_ext: Sequence[Any] | None = None) -> Any:
        """Forward dynamics: the accelerations at ``(q, v)`` under the joint forces ``tau``, gravity and
        ``f_ext``, by the articulated-body algorithm (O(n))."""
        q, v, tau = as_matrix(q), as_matrix(v), as_matrix(tau)
        n = len(self.links)
        X, S, vel, c, IA, pA = ([None] * n for _ in range(6))
        for i, link in enumerate(self.links):
            X[i], S[i], vJ, cJ = self._joint_state(link, q, v)
            v_parent = ca.DM.zeros(6) if link.parent < 0 else vel[link.parent]
            vel[i] = X[i].apply_motion(v_parent) + vJ
            c[i] = cJ + ca.mtimes(crm(vel[i]), vJ)
            IA[i] = link.body.spatial_inertia()
            pA[i] = ca.mtimes(crf(vel[i]), ca.mtimes(IA[i], vel[i]))
            if f_ext is not None and f_ext[i] is not None:
                pA[i] = pA[i] - as_matrix(f_ext[i])
        U, D_inv, u = [None] * n, [None] * n, [None] * n
        for i in range(n - 1, -1, -1):
            link = self.links[i]
            if link.joint.nv:
                U[i] = ca.mtimes(IA[i], S[i])
                D = ca.mtimes(S[i].T, U[i])
                D_inv[i] = ca.inv(D) if link.joint.nv > 1 else 1 / D
                u[i] = tau[link.v_index] - ca.mtimes(S[i].T, pA[i])
                Ia = IA[i] - ca.mtimes(U[i], ca.mtimes(D_inv[i], U[i].T))
                pa = pA[i] + ca.mtimes(Ia, c[i]) + ca.mtimes(U[i], ca.mtimes(D_inv[i], u[i]))
            else:
                Ia = IA[i]
                pa = pA[i] + ca.mtimes(Ia, c[i])
            p = link.parent
            if p >= 0:
                Xm = X[i].matrix()
                IA[p] = IA[p] + ca.mtimes(Xm.T, ca.mtimes(Ia, Xm))
                pA[p] = pA[p] + X[i].inverse_apply_force(pa)
        acc = [None] * n
        qdd = [None] * n
        a0 = self._base_acceleration()
        for i, link in enumerate(self.links):
            a_parent = a0 if link.parent < 0 else acc[link.parent]
            acc[i] = X[i].apply_motion(a_parent) + c[i]
            if link.joint.nv:
                qdd[i] = ca.mtimes(D_inv[i], u[i] - ca.mtimes(U[i].T, acc[i]))
                acc[i] = acc[i] + ca.mtimes(S[i], qdd[i])
        parts = [qdd[i] for i in range(n) if self.links[i].joint.nv]
        return ca.vertcat(*parts) if parts else ca.DM.zeros(0)

    def element_forces(self, q: Any, v: Any) -> tuple[Any, list[Any]]:
        """The force elements' joint forces (nv) and external spatial forces (one per body or None)."""
        q, v = as_matrix(q), as_matrix(v)
        tau = ca.DM.zeros(self.nv)
        f_ext: list[Any] = [None] * len(self.links)
        if not self.elements:
            return tau, f_ext
        poses, velocities = self.placements(q), self.velocities(q, v)
        for element in self.elements:
            t, forces = element.forces(self, q, v, poses, velocities)
            tau = tau + t
            for i, f in enumerate(forces):
                if f is not None:
                    f_ext[i] = f if f_ext[i] is None else f_ext[i] + f
        return tau, f_ext

    def dynamics(self, q: Any, v: Any, tau: Any, f_ext: Sequence[Any] | None = None) -> Any:
        """The accelerations under the applied joint forces ``tau``, the force elements, gravity and ``f_ext``."""
        tau_e, f_e = self.element_forces(q, v)
        if f_ext is not None:
            f_e = [a if b is None else (b if a is None else a + b) for a, b in zip(f_e, f_ext)]
        return self.aba(q, v, as_matrix(tau) + tau_e, f_e)

    # ------------------------------------------------------------------ energy and momentum
    def kinetic_energy(self, q: Any, v: Any) -> Any:
        """``sum_i v_i^T I_i v_i / 2`` (J)."""
        total = 0
        for link, vi in zip(self.links, self.velocities(q, v)):
            total = total + ca.mtimes(vi.T, ca.mtimes(link.body.spatial_inertia(), vi)) / 2
        return total

    def potential_energy(self, q: Any) -> Any:
        """``-sum_i m_i g . x_i`` (J), ``x_i`` the mass centre in world coordinates, plus the conservative
        force elements' potentials."""
        total = 0
        poses = self.placements(q)
        for link, X in zip(self.links, poses):
            x = X.inverse_point(ca.DM(link.body.com))
            total = total - link.body.mass * ca.dot(ca.DM(self.gravity), x)
        for element in self.elements:
            total = total + element.potential(self, as_matrix(q), poses)
        return total

    def centre_of_mass(self, q: Any) -> tuple[float, Any]:
        """The tree's total mass (kg) and mass centre (3, world coordinates, m)."""
        total, moment = 0.0, ca.DM.zeros(3)
        for link, X in zip(self.links, self.placements(q)):
            total += link.body.mass
            moment = moment + link.body.mass * X.inverse_point(ca.DM(link.body.com))
        return total, moment / total

    def momentum(self, q: Any, v: Any) -> Any:
        """The spatial momentum of the tree in world coordinates at the world origin (N m s, N s)."""
        total = ca.DM.zeros(6)
        for link, X, vi in zip(self.links, self.placements(q), self.velocities(q, v)):
            total = total + X.inverse_apply_force(ca.mtimes(link.body.spatial_inertia(), vi))
        return total

    # ------------------------------------------------------------------ configuration
    def configuration_rate(self, q: Any, v: Any) -> Any:
        """``dq/dt`` (quaternion rates for free-flyers)."""
        q, v = as_matrix(q), as_matrix(v)
        parts = [link.joint.rate(q[link.q_index], v[link.v_index]) for link in self.links if link.joint.nq]
        return ca.vertcat(*parts) if parts else ca.DM.zeros(0)

    def normalise(self, q: Any) -> Any:
        q = as_matrix(q)
        parts = [link.joint.normalise(q[link.q_index]) for link in self.links if link.joint.nq]
        return ca.vertcat(*parts) if parts else ca.DM.zeros(0)

    def functions(self) -> dict[str, ca.Function]:
        """The algorithms compiled as SX Functions of ``(q, v, tau)``: ``aba``, ``dynamics`` (with the force
        elements), ``rnea`` (``q, v, a``), ``mass_matrix`` (``q``), ``bias`` (``q, v``), ``energy``
        (``q, v``: kinetic, potential)."""
        q, v, a = ca.SX.sym("q", self.nq), ca.SX.sym("v", self.nv), ca.SX.sym("a", self.nv)
        return {
            "aba": ca.Function("aba", [q, v, a], [self.aba(q, v, a)], ["q", "v", "tau"], ["a"]),
            "dynamics": ca.Function("dynamics", [q, v, a], [self.dynamics(q, v, a)], ["q", "v", "tau"], ["a"]),
            "rnea": ca.Function("rnea", [q, v, a], [self.rnea(q, v, a)], ["q", "v", "a"], ["tau"]),
            "mass_matrix": ca.Function("mass_matrix", [q], [self.mass_matrix(q)], ["q"], ["M"]),
            "bias": ca.Function("bias", [q, v], [self.bias_forces(q, v)], ["q", "v"], ["b"]),
            "energy": ca.Function(
                "energy", [q, v], [self.kinetic_energy(q, v), self.potential_energy(q)], ["q", "v"], ["T", "V"]
            ),
        }


def point_force(placement: Transform, point: Any, force: Any) -> Any:
    """The spatial force in body coordinates of a force ``force`` (N, world coordinates) acting at
    ``point`` (m, body coordinates) on a body whose world placement is ``placement``."""
    f_body = ca.mtimes(placement.E, as_matrix(force))
    return ca.vertcat(ca.cross(as_matrix(point), f_body), f_body)
