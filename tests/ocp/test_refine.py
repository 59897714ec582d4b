"""hp mesh refinement (Patterson-Hager-Rao 2015) on a tracking problem with a sharp feature."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from racesim.ocp.casadi_lgr import CasadiLGR
from racesim.ocp.mesh import Mesh, Radau
from racesim.ocp.refine import MeshRefinement, interval_errors, refine_mesh

sys.path.insert(0, str(Path(__file__).parent))
from problems import lq_problem


def test_update_rule_raises_degree_or_splits() -> None:
    mesh = Mesh([0.0, 1.0, 2.0, 3.0], [3, 3, 8])
    settings = MeshRefinement(tol=1e-6, min_degree=3, max_degree=10)
    new = refine_mesh(mesh, np.array([1e-7, 1e-4, 1e-3]), settings)
    # interval 0 kept; interval 1: P = ceil(log(100)/log(3)) = 5 -> degree 8;
    # interval 2: P = ceil(log(1000)/log(8)) = 4 -> 12 > 10 -> split into ceil(12/3) = 4 parts of degree 3
    assert math.ceil(math.log(1e2) / math.log(3)) == 5
    np.testing.assert_array_equal(new.degrees, [3, 8, 3, 3, 3, 3])
    np.testing.assert_allclose(new.breaks, [0, 1, 2, 2.25, 2.5, 2.75, 3])
    assert refine_mesh(mesh, np.full(3, 1e-7), settings) is mesh


def test_error_estimate_vanishes_on_the_exact_solution_and_sees_a_wrong_one() -> None:
    # x' = -a x + u with x = sin-like polynomial data: use the analytic periodic solution interpolated
    pb = lq_problem(10.0, 1.0, 0.5, dae=True)
    mesh = Mesh.uniform(10.0, 8, 7)
    om = 2 * np.pi / 10.0
    c = 0.3
    sn, sc = mesh.state_nodes(), mesh.collocation_points()
    X = c * np.sin(om * sn)[None, :]
    U = c * (om * np.cos(om * sc) + np.sin(om * sc))[None, :]
    Z = (c * np.sin(om * sc))[None, :] ** 2
    e = interval_errors(pb, mesh, X, U, Z, pb.parameters)
    assert e.max() < 1e-7
    e_bad = interval_errors(pb, mesh, X, 1.1 * U, Z, pb.parameters)
    assert e_bad.max() > 1e-3


def test_refinement_reaches_tolerance_on_sharp_feature() -> None:
    def target(s: np.ndarray) -> np.ndarray:
        return np.exp(-(((np.asarray(s) - 5.0) / 0.15) ** 2))

    tol = 1e-6
    pb = lq_problem(10.0, 1.0, 0.01, target=target)
    sol = CasadiLGR(pb, transcription=Radau(3, 10), refinement=MeshRefinement(tol=tol, max_degree=8)).solve()
    assert sol.converged
    assert len(sol.history) >= 3 and sol.history[0]["mesh_error"] > 100 * tol
    assert sol.mesh_error <= tol
    # refined where the feature is: the smallest intervals around s = 5
    k_small = np.argmin(sol.mesh.h)
    assert abs(0.5 * (sol.mesh.breaks[k_small] + sol.mesh.breaks[k_small + 1]) - 5.0) < 1.0
    assert sol.mesh.h.max() / sol.mesh.h.min() > 5
    doubled = CasadiLGR(pb, mesh=sol.mesh.doubled()).solve()
    assert abs(doubled.J - sol.J) < tol * (1 + abs(sol.J))
    # the coarse starting mesh was visibly wrong
    assert abs(sol.history[0]["J"] - doubled.J) > 100 * tol
    assert sol.J == pytest.approx(doubled.J, rel=1e-6)
    # the same from the refined solution on an explicit mesh (warm start across meshes)
    again = CasadiLGR(pb, transcription=Radau(3, 10)).solve_on_mesh(sol.mesh.doubled(), warm_start=sol)
    assert again.converged and again.mesh.intervals == 2 * sol.mesh.intervals
    assert again.J == pytest.approx(doubled.J, rel=1e-6)
