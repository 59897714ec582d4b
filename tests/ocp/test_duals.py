"""Multipliers moved between LGR meshes (racesim.ocp.duals) against the duals IPOPT finds on the new mesh."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from racesim.ocp.casadi_lgr import CasadiLGR
from racesim.ocp.duals import point_weights, row_layout, transfer_duals
from racesim.ocp.mesh import Mesh, Radau

sys.path.insert(0, str(Path(__file__).parent))
from problems import lq_problem


def test_point_weights_integrate_over_the_lap() -> None:
    mesh = Mesh([0.0, 1.0, 3.0, 3.5], [3, 5, 2])
    w = point_weights(mesh)
    s = mesh.collocation_points()
    assert w.sum() == pytest.approx(3.5, rel=1e-14)
    assert np.dot(w, s**2) == pytest.approx(3.5**3 / 3, rel=1e-12)  # exact to degree 2N - 2 per interval


def test_row_layout_follows_the_transcription() -> None:
    mesh = Mesh([0.0, 1.0, 2.0, 3.0], [3, 2, 3])  # degree groups 2 (interval 1) then 3 (intervals 0, 2)
    pts, kinds = row_layout(mesh, n_res=2, n_path=1)
    assert len(pts) == 3 * 8
    np.testing.assert_array_equal(pts[:6], [3, 3, 4, 4, 3, 4])  # interval 1: res (2 x 2), then g (1 x 2)
    np.testing.assert_array_equal(kinds[:6], [0, 1, 0, 1, 2, 2])
    np.testing.assert_array_equal(pts[6:15], [0, 0, 1, 1, 2, 2, 0, 1, 2])  # interval 0
    np.testing.assert_array_equal(pts[15:], [5, 5, 6, 6, 7, 7, 5, 6, 7])  # interval 2


def test_moved_duals_match_the_new_mesh_duals() -> None:
    pb = lq_problem(10.0, 1.0, 0.5, dae=True, u_max=0.3, time_state=True)  # active control bound, algebraic
    coarse = CasadiLGR(pb, transcription=Radau(4, 20)).solve()
    backend = CasadiLGR(pb, transcription=Radau(4, 50))
    fine = backend.solve()
    assert coarse.converged and fine.converged
    n_path = backend.transcribe(fine.mesh).ng
    assert n_path >= 1
    lam_x, lam_g = transfer_duals(coarse.mesh, fine.mesh, coarse.lam_x, coarse.lam_g, nx=pb.nx, nu=pb.nu,
                                  nz=pb.nz, n_path=n_path)  # fmt: skip
    assert lam_x.shape == fine.lam_x.shape and lam_g.shape == fine.lam_g.shape
    scale_g, scale_x = np.abs(fine.lam_g).max(), np.abs(fine.lam_x).max()
    assert scale_g > 1e-3 and scale_x > 1e-3  # both kinds of multiplier are in play
    assert np.abs(lam_g - fine.lam_g).max() < 0.05 * scale_g
    assert np.abs(lam_x - fine.lam_x).max() < 0.05 * scale_x

    # copied point for point, without the quadrature weights, they would be 2.5x (the mesh ratio) too large
    def first_residual(sol):  # multiplier of the first residual row at every collocation point
        pts, kinds = row_layout(sol.mesh, pb.nx + pb.nz, n_path)
        out = np.empty(sol.mesh.n_collocation)
        out[pts[kinds == 0]] = sol.lam_g[: len(pts)][kinds == 0]
        return out

    s_fine, s_coarse = fine.mesh.collocation_points(), coarse.mesh.collocation_points()
    copied = np.interp(s_fine, s_coarse, first_residual(coarse), period=10.0)
    assert np.abs(copied - first_residual(fine)).max() > 0.5 * np.abs(first_residual(fine)).max()
