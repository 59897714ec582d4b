"""Conservation laws of the multibody algorithms, and the curve joint's kinematics.

A passive tree without damping keeps its total energy over 5 s (RK4, compiled, many steps per call);
a tree in free flight keeps its momentum; a body on a curve joint has the velocity and acceleration
that differences of its pose give.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from racesim.multibody import Body, Curve, CurveJoint, MultibodyTree, Prismatic, Revolute, Transform
from racesim.multibody.forces import AntiRollBar, JointDamper, JointSpring, PointSpring
from racesim.multibody.integrate import rk4_step
from racesim.multibody.joints import spatial_cross_check
from tests.multibody.randomtree import random_body, random_state, random_tree


def _rk4_run(tree: MultibodyTree, q0, v0, h: float, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """``steps`` RK4 steps of ``h`` seconds from ``(q0, v0)`` with zero joint forces; (steps + 1, nq), (.., nv)."""
    nq, nv = tree.nq, tree.nv
    zero = ca.DM.zeros(nv)
    step = rk4_step(tree, lambda x: ca.vertcat(tree.configuration_rate(x[:nq], x[nq:]),
                                               tree.dynamics(x[:nq], x[nq:], zero)), h)  # fmt: skip
    run = step.mapaccum("run", steps)
    traj = np.asarray(run(np.r_[q0, v0])).T
    traj = np.vstack([np.r_[q0, v0], traj])
    return traj[:, :nq], traj[:, nq:]


def _sprung_tree(seed: int) -> MultibodyTree:
    """11 random bodies on revolute, prismatic and fixed joints under gravity, a wheel carrier on a curve
    joint, springs on every travel, a spring between two bodies and an anti-roll bar."""
    rng = np.random.default_rng(seed)
    tree = random_tree(rng, 11, free_root=False, gravity=(0.0, 0.0, 9.81), kinds=("revolute", "prismatic", "fixed"))
    travel = np.linspace(-0.1, 0.1, 7)
    curve = CurveJoint(
        translation=(Curve(travel, 0.05 * travel**2), Curve.constant(0.2), Curve(travel, travel)),
        angles=(Curve(travel, -0.5 * travel), Curve(travel, 0.1 * travel**2), Curve.constant(0.0)),
    )
    tree.add(random_body(rng, "carrier"), curve, parent=3, placement=Transform.identity())
    travels = [link.body.name for link in tree.links if isinstance(link.joint, (Prismatic, CurveJoint))]
    for name in travels:
        tree.add_element(JointSpring(name, 4e3, rest=0.0, preload=5.0))
    tree.add_element(AntiRollBar(travels[0], "carrier", 2e3))
    tree.add_element(PointSpring("b2", (0.1, 0.0, 0.2), "b5", (0.0, -0.1, 0.0), 3e3, 0.3))
    tree.add_element(PointSpring("b1", (0.0, 0.0, 0.1), None, (0.0, 0.0, -0.5), 2e3, 0.4))  # to the world
    return tree


def test_a_passive_tree_keeps_its_energy_over_five_seconds() -> None:
    """|E - E0| < 1e-6 of the largest kinetic energy over 5 s, the carrier's travel inside its curves' table."""
    tree = _sprung_tree(3)
    rng = np.random.default_rng(4)
    q0, v0, _ = random_state(rng, tree)
    q0, v0 = 0.05 * q0, 0.5 * v0
    q, v = _rk4_run(tree, q0, v0, h=2e-4, steps=25_000)
    energy = tree.functions()["energy"].map(len(q))
    T, V = (np.asarray(e).ravel() for e in energy(q.T, v.T))
    E = T + V
    assert T.max() > 1.0  # the tree moves
    assert np.abs(q[:, -1]).max() < 0.1  # the carrier stays on its tabulated curves
    assert np.abs(E - E[0]).max() < 1e-6 * T.max()


def test_a_damper_only_takes_energy_out() -> None:
    tree = _sprung_tree(3)
    tree.add_element(JointDamper("carrier", 50.0))
    rng = np.random.default_rng(4)
    q0, v0, _ = random_state(rng, tree)
    q, v = _rk4_run(tree, 0.05 * q0, 0.5 * v0, h=2e-4, steps=5000)
    T, V = (np.asarray(e).ravel() for e in tree.functions()["energy"].map(len(q))(q.T, v.T))
    E = T + V
    assert np.all(np.diff(E) <= 1e-9 * T.max()) and E[0] - E[-1] > 1e-3 * T.max()


def test_free_flight_keeps_momentum_and_energy() -> None:
    """A free-flying tree without gravity: spatial momentum (world frame) and kinetic energy are constant."""
    rng = np.random.default_rng(8)
    tree = random_tree(rng, 10, free_root=True, gravity=(0.0, 0.0, 0.0))
    q0, v0, _ = random_state(rng, tree)
    q, v = _rk4_run(tree, q0, v0, h=1e-3, steps=3000)
    momenta = np.array([np.asarray(tree.momentum(q[k], v[k])).ravel() for k in (0, len(q) // 2, len(q) - 1)])
    scale = np.abs(momenta[0]).max()
    assert np.abs(momenta - momenta[0]).max() < 1e-8 * scale
    energy = tree.functions()["energy"]
    T0, T1 = (float(energy(q[k], v[k])[0]) for k in (0, -1))
    assert abs(T1 - T0) < 1e-8 * T0


def test_the_curve_joint_velocity_and_acceleration_are_the_pose_derivatives() -> None:
    travel = np.linspace(-0.08, 0.12, 9)
    joint = CurveJoint(
        translation=(Curve(travel, 0.02 * travel), Curve(travel, 0.3 * travel**2 - 0.01 * travel), Curve(travel, travel)),
        angles=(Curve(travel, -0.6 * travel + 2 * travel**2), Curve(travel, 0.05 * travel), Curve(travel, 0.4 * travel**3)),
    )  # fmt: skip
    for q, qd in ((0.03, 0.7), (-0.05, -1.3), (0.11, 0.2)):
        analytic, numeric = spatial_cross_check(joint, [q], [qd], eps=1e-6)
        np.testing.assert_allclose(analytic, numeric, rtol=1e-7, atol=1e-9)
        # c_J: the rate of S qd along the motion at qdd = 0 (body coordinates)
        eps = 1e-5
        S = lambda x: np.asarray(joint.motion_subspace(ca.DM([x]))).ravel()  # noqa: E731
        ring = (S(q + eps * qd) - S(q - eps * qd)) / (2 * eps) * qd
        np.testing.assert_allclose(np.asarray(joint.bias([q], [qd])).ravel(), ring, rtol=1e-6, atol=1e-9)


def test_revolute_and_prismatic_velocities_are_the_pose_derivatives() -> None:
    rng = np.random.default_rng(1)
    for joint in (Revolute(rng.normal(size=3)), Prismatic(rng.normal(size=3))):
        analytic, numeric = spatial_cross_check(joint, [0.4], [1.7])
        np.testing.assert_allclose(analytic, numeric, rtol=1e-7, atol=1e-9)


def test_a_pendulum_swings_at_its_small_angle_period() -> None:
    """A point-like bob on a massless rod: period 2 pi sqrt(L / g) at a small amplitude."""
    L, g = 1.3, 9.81
    tree = MultibodyTree(gravity=(0.0, 0.0, g))
    bob = Body("bob", 2.0, (0.0, 0.0, L), np.eye(3) * 1e-8)
    tree.add(bob, Revolute((0.0, 1.0, 0.0)))
    h, steps = 1e-3, 6000
    q, _ = _rk4_run(tree, np.array([1e-3]), np.array([0.0]), h, steps)
    crossings = np.flatnonzero(np.diff(np.sign(q[:, 0])) != 0)
    t = crossings * h
    period = 2 * np.mean(np.diff(t))
    assert abs(period - 2 * np.pi * np.sqrt(L / g)) < 3 * h
