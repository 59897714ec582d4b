"""The multibody algorithms against Pinocchio (a trusted rigid-body library, a test dependency): random
trees of 12-16 bodies with every joint kind Pinocchio shares with racesim (free-flyer, revolute and
prismatic about any axis, fixed), random states; mass matrix, bias forces, inverse and forward
dynamics agree to 1e-9 relative."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin  # a test dependency (pyproject [test])
import pytest

from tests.multibody.randomtree import pinocchio_model, random_state, random_tree

SEEDS = range(6)
RTOL = 1e-9


def _close(ours, theirs) -> None:
    theirs = np.asarray(theirs, dtype=float)
    ours = np.asarray(ours, dtype=float).reshape(theirs.shape)
    scale = max(1.0, float(np.abs(theirs).max()))
    np.testing.assert_allclose(ours, theirs, rtol=RTOL, atol=RTOL * scale)


@pytest.mark.parametrize("seed", SEEDS)
def test_mass_matrix_bias_and_dynamics_match_pinocchio(seed: int) -> None:
    rng = np.random.default_rng(seed)
    tree = random_tree(rng, 12 + seed % 5)
    model = pinocchio_model(tree)
    data = model.createData()
    assert model.nq == tree.nq and model.nv == tree.nv
    fns = tree.functions()
    for _ in range(3):
        q, v, a = random_state(rng, tree)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.rnea(model, data, q, np.zeros(tree.nv), np.zeros(tree.nv))
        columns = np.column_stack([pin.rnea(model, data, q, np.zeros(tree.nv), e) - g for e in np.eye(tree.nv)])
        _close(columns, M)
        _close(fns["mass_matrix"](q), M)
        _close(fns["bias"](q, v), pin.nonLinearEffects(model, data, q, v))
        _close(fns["rnea"](q, v, a), pin.rnea(model, data, q, v, a))
        _close(fns["aba"](q, v, a), pin.aba(model, data, q, v, a))


@pytest.mark.parametrize("seed", SEEDS[:3])
def test_the_mass_centre_matches_pinocchio(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    tree = random_tree(rng, 12 + seed)
    model = pinocchio_model(tree)
    data = model.createData()
    for _ in range(3):
        q, _, _ = random_state(rng, tree)
        mass, centre = tree.centre_of_mass(q)
        _close(centre, pin.centerOfMass(model, data, q))
        assert mass == pytest.approx(pin.computeTotalMass(model), rel=RTOL)


def test_the_random_trees_hold_every_joint_kind_and_fixed_bodies_with_children() -> None:
    kinds, fixed_parents = set(), 0
    for seed in SEEDS:
        tree = random_tree(np.random.default_rng(seed), 12 + seed % 5)
        kinds |= {type(link.joint).__name__ for link in tree.links}
        fixed = {i for i, link in enumerate(tree.links) if type(link.joint).__name__ == "Fixed"}
        fixed_parents += sum(link.parent in fixed for link in tree.links)
    assert kinds == {"FreeFlyer", "Revolute", "Prismatic", "Fixed"} and fixed_parents > 0


def test_numbers_in_give_the_compiled_functions_numbers() -> None:
    """The same algorithm on floats (DM arithmetic), as a compiled SX Function and on MX symbols, on a tree added in no
    particular order (subtrees interleaved): the mass matrix is the columns of inverse dynamics."""
    rng = np.random.default_rng(11)
    tree = random_tree(rng, 10, depth_first=False)
    q, v, tau = random_state(rng, tree)
    fns = tree.functions()
    np.testing.assert_allclose(np.asarray(tree.aba(q, v, tau)).ravel(), np.asarray(fns["aba"](q, v, tau)).ravel(),
                               rtol=1e-12, atol=1e-12)  # fmt: skip
    M = np.asarray(tree.mass_matrix(q))
    np.testing.assert_allclose(M, np.asarray(fns["mass_matrix"](q)), rtol=1e-12, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    Q, V, T = ca.MX.sym("q", tree.nq), ca.MX.sym("v", tree.nv), ca.MX.sym("tau", tree.nv)
    mx = ca.Function("aba_mx", [Q, V, T], [tree.aba(Q, V, T)])
    np.testing.assert_allclose(np.asarray(mx(q, v, tau)).ravel(), np.asarray(fns["aba"](q, v, tau)).ravel(),
                               rtol=1e-12, atol=1e-12)  # fmt: skip
    b = np.asarray(fns["bias"](q, v)).ravel()
    columns = np.column_stack([np.asarray(fns["rnea"](q, v, e)).ravel() - b for e in np.eye(tree.nv)])
    np.testing.assert_allclose(M, columns, rtol=1e-10, atol=1e-10 * np.abs(M).max())


def test_external_forces_enter_forward_and_inverse_dynamics_alike() -> None:
    """``rnea(q, v, aba(q, v, tau, f), f) = tau`` with a spatial force on every body."""
    rng = np.random.default_rng(5)
    tree = random_tree(rng, 12)
    q, v, tau = random_state(rng, tree)
    f_ext = [rng.normal(size=6) for _ in tree.links]
    a = tree.aba(q, v, tau, f_ext)
    np.testing.assert_allclose(np.asarray(tree.rnea(q, v, a, f_ext)).ravel(), tau, rtol=1e-10, atol=1e-10)
    # and the forces matter: without them the accelerations differ
    assert np.abs(np.asarray(tree.aba(q, v, tau) - a)).max() > 1e-3


def test_the_algorithms_differentiate() -> None:
    """A symbolic Jacobian of the forward dynamics equals central differences."""
    rng = np.random.default_rng(2)
    tree = random_tree(rng, 10, free_root=False)
    q, v, tau = random_state(rng, tree)
    Q = ca.SX.sym("q", tree.nq)
    jac = ca.Function("J", [Q], [ca.jacobian(tree.aba(Q, ca.DM(v), ca.DM(tau)), Q)])
    analytic = np.asarray(jac(q))
    eps = 1e-6
    numeric = np.column_stack([
        (np.asarray(tree.aba(q + eps * e, v, tau)) - np.asarray(tree.aba(q - eps * e, v, tau))).ravel() / (2 * eps)
        for e in np.eye(tree.nq)
    ])  # fmt: skip
    np.testing.assert_allclose(analytic, numeric, rtol=1e-5, atol=1e-5 * np.abs(analytic).max())
