"""Random kinematic trees for the multibody tests, and the same tree built in Pinocchio."""

from __future__ import annotations

import numpy as np

from racesim.multibody import Body, Fixed, FreeFlyer, MultibodyTree, Prismatic, Revolute, Transform


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_body(rng: np.random.Generator, name: str) -> Body:
    """A box-like body: principal moments of a box (so they obey the triangle inequality), rotated."""
    mass = rng.uniform(0.5, 5.0)
    a, b, c = rng.uniform(0.1, 0.8, size=3)
    principal = mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    R = random_rotation(rng)
    return Body(name, mass, tuple(rng.uniform(-0.3, 0.3, size=3)), R @ np.diag(principal) @ R.T)


def random_tree(
    rng: np.random.Generator,
    n_bodies: int,
    *,
    free_root: bool = True,
    gravity=(0.0, 0.0, -9.81),
    kinds=None,
    depth_first: bool = True,
) -> MultibodyTree:
    """``n_bodies`` bodies: a free-flyer root (or a revolute one), then random parents and joints among
    ``kinds`` (revolute about a random axis, prismatic along one, fixed). ``depth_first``: every subtree's
    bodies are added one after another, as Pinocchio's algorithms assume (its crba gave wrong blocks on a
    tree in another order); racesim's algorithms take any parent-first order."""
    kinds = kinds or ("revolute", "prismatic", "fixed")
    tree = MultibodyTree(gravity=gravity)
    tree.add(random_body(rng, "b0"), FreeFlyer() if free_root else Revolute(rng.normal(size=3)))
    path = [0]  # the bodies from the root to the last one added: a parent among them keeps depth-first order
    for i in range(1, n_bodies):
        kind = kinds[rng.integers(len(kinds))]
        axis = rng.normal(size=3)
        joint = {"revolute": Revolute, "prismatic": Prismatic}.get(kind)
        joint = joint(axis) if joint else Fixed()
        placement = Transform.from_pose(random_rotation(rng), rng.uniform(-0.5, 0.5, size=3))
        parent = path[int(rng.integers(len(path)))] if depth_first else int(rng.integers(i))
        if depth_first:
            path = [*path[: path.index(parent) + 1], i]
        tree.add(random_body(rng, f"b{i}"), joint, parent=parent, placement=placement)
    return tree


def random_state(rng: np.random.Generator, tree: MultibodyTree) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A configuration (unit quaternions for free-flyers), velocities and accelerations or forces."""
    q = rng.uniform(-1.0, 1.0, size=tree.nq)
    for link in tree.links:
        if isinstance(link.joint, FreeFlyer):
            quat = rng.normal(size=4)
            q[link.q_index.start + 3 : link.q_index.stop] = quat / np.linalg.norm(quat)
    return q, rng.uniform(-1.0, 1.0, size=tree.nv), rng.uniform(-1.0, 1.0, size=tree.nv)


def pinocchio_model(tree: MultibodyTree):
    """The same tree in Pinocchio: fixed bodies appended to their parent's joint at the composed placement."""
    import pinocchio as pin

    model = pin.Model()
    model.gravity = pin.Motion(np.r_[tree.gravity, 0.0, 0.0, 0.0])
    joint_of, offset_of = [], []  # each body's Pinocchio joint and its frame's placement in that joint's frame
    for i, link in enumerate(tree.links):
        parent_joint = 0 if link.parent < 0 else joint_of[link.parent]
        parent_offset = pin.SE3.Identity() if link.parent < 0 else offset_of[link.parent]
        R = np.asarray(link.placement.E).T
        placement = parent_offset * pin.SE3(R, np.asarray(link.placement.r, dtype=float).ravel())
        body = link.body
        inertia = pin.Inertia(body.mass, np.asarray(body.com, dtype=float), np.asarray(body.inertia, dtype=float))
        joint = link.joint
        if isinstance(joint, Fixed):
            model.appendBodyToJoint(parent_joint, placement.act(inertia), pin.SE3.Identity())
            joint_of.append(parent_joint)
            offset_of.append(placement)
            continue
        if isinstance(joint, FreeFlyer):
            jm = pin.JointModelFreeFlyer()
        elif isinstance(joint, Revolute):
            jm = pin.JointModelRevoluteUnaligned(*joint.axis)
        elif isinstance(joint, Prismatic):
            jm = pin.JointModelPrismaticUnaligned(*joint.axis)
        else:
            raise TypeError(f"no Pinocchio joint for {type(joint).__name__} (body {i})")
        jid = model.addJoint(parent_joint, jm, placement, body.name)
        model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
        joint_of.append(jid)
        offset_of.append(pin.SE3.Identity())
    return model
