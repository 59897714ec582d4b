"""The sweep's start tree (racesim.sweep.runner.start_tree): which solved point each point starts from."""

from __future__ import annotations

import numpy as np

from racesim.sweep.runner import start_tree

K = "car.suspension.k_rl"


def test_a_one_parameter_sweep_runs_as_two_chains_outward_from_the_nominal() -> None:
    """20 rear-spring points from 42 to 78 kN/m about the nominal 50.75: the two points either side of the
    nominal start from it, every other from its neighbour toward the nominal, and each is submitted after
    the point it starts from."""
    ks = np.linspace(42e3, 78e3, 20)
    points = [{K: float(k)} for k in ks]
    order, parents = start_tree(points, {K: 50750.0})
    assert sorted(order) == list(range(20))
    position = {i: n for n, i in enumerate(order)}
    below, above = int(np.searchsorted(ks, 50750.0)) - 1, int(np.searchsorted(ks, 50750.0))
    assert parents[below] is None and parents[above] is None
    for i in range(20):
        if i < below:
            assert parents[i] == i + 1
        elif i > above:
            assert parents[i] == i - 1
        if parents[i] is not None:
            assert position[parents[i]] < position[i]


def test_a_grid_tree_only_takes_parents_nearer_than_the_nominal_and_scales_by_the_nominal() -> None:
    """A 5 x 5 grid of two parameters whose nominal values differ by four orders of magnitude (distances
    relative to the nominal), and a third parameter whose nominal is zero (scaled by its span): every
    parent is nearer the point than the nominal is, and submitted before it; most points have one."""
    nominal = {"a": 5.0e4, "b": 2.0, "c": 0.0}
    points = [{"a": a, "b": b, "c": c} for a in np.linspace(4e4, 6e4, 5) for b in np.linspace(1.6, 2.4, 5)
              for c in (-0.1, 0.1)]  # fmt: skip
    order, parents = start_tree(points, nominal)
    x = np.array([[(p["a"] - 5e4) / 5e4, (p["b"] - 2.0) / 2.0, p["c"] / 0.2] for p in points])
    position = {i: n for n, i in enumerate(order)}
    chained = 0
    for i, parent in enumerate(parents):
        if parent is None:
            continue
        chained += 1
        assert np.linalg.norm(x[i] - x[parent]) < np.linalg.norm(x[i])
        assert position[parent] < position[i]
    assert chained > len(points) // 2
    assert start_tree([], nominal) == ([], [])
