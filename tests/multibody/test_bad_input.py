"""Refusals of the multibody layer: bodies that cannot exist, curves that are not functions, unknown parents."""

from __future__ import annotations

import numpy as np
import pytest

from racesim.multibody import Body, Curve, FreeFlyer, MultibodyTree, Revolute
from racesim.multibody.forces import JointSpring


@pytest.mark.parametrize(
    ("kwargs", "reason"),
    [
        ({"mass": 0.0}, "mass must be a positive"),
        ({"inertia": np.diag([1.0, 1.0, -1.0])}, "positive definite"),
        ({"inertia": np.diag([1.0, 1.0, 3.0])}, "triangle inequality"),
        ({"inertia": np.array([[1.0, 0.2, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])}, "symmetric"),
        ({"com": (0.0, float("nan"), 0.0)}, "com must be three finite"),
    ],
)
def test_a_body_that_cannot_exist_is_refused(kwargs, reason) -> None:
    data = {"name": "hub", "mass": 10.0, "com": (0.0, 0.0, 0.0), "inertia": np.eye(3), **kwargs}
    with pytest.raises(ValueError, match=reason):
        Body(**data)


def test_curves_must_be_functions_and_characteristics_increasing() -> None:
    with pytest.raises(ValueError, match="strictly increasing"):
        Curve([0.0, 0.1, 0.1], [0.0, 1.0, 2.0], name="camber")
    with pytest.raises(ValueError, match="y must be strictly increasing"):
        Curve([0.0, 0.1, 0.2], [0.0, 2.0, 1.0], monotonic="increasing", name="spring")
    curve = Curve([-0.1, 0.0, 0.1, 0.2], [-1.0, 0.0, 0.5, 0.7])
    for x, y in zip(curve.x, curve.y):  # through its table
        assert float(curve(x)) == pytest.approx(y, abs=1e-12)
    slope = (float(curve(0.2 + 1e-7)) - float(curve(0.2 - 1e-7))) / 2e-7  # slope continuous at the end
    assert float(curve(0.3)) == pytest.approx(0.7 + slope * 0.1, rel=1e-6)


def test_a_tree_refuses_an_unknown_parent_and_a_repeated_name() -> None:
    tree = MultibodyTree()
    tree.add(Body("chassis", 10.0), Revolute())
    with pytest.raises(ValueError, match="no body named 'hub'"):
        tree.add(Body("wheel", 1.0), Revolute(), parent="hub")
    with pytest.raises(ValueError, match="added twice"):
        tree.add(Body("chassis", 1.0), Revolute(), parent="chassis")
    with pytest.raises(ValueError, match="non-zero"):
        Revolute((0.0, 0.0, 0.0))
    tree.add_element(JointSpring("chassis", 10.0))
    tree.add(Body("flyer", 1.0), FreeFlyer(), parent="chassis")
    tree.add_element(JointSpring("flyer", 10.0))
    with pytest.raises(ValueError, match="one-coordinate joint"):
        tree.dynamics(tree.neutral(), np.zeros(tree.nv), np.zeros(tree.nv))
