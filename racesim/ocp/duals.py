"""IPOPT multipliers carried from one LGR mesh to another (a dual warm start across meshes).

Every interval row of the NLP (a scaled DAE residual or path constraint at one collocation point)
and every bound of a variable at a collocation point enters the KKT conditions with the weight the
point carries in the quadrature, ``(h_k / 2) w_i`` (m): its multiplier is that weight times a
smooth density along ``s`` (for the residual rows, the costate; GPOPS-II's costate estimate
``lambda / w`` up to the residual's ``2 / h`` form). So a multiplier moves to a new mesh as
``density = lambda / weight``, interpolated (piecewise linear, periodic) to the new points and
multiplied by their weights. The periodicity rows are the same on every mesh and are copied.

Layouts follow :class:`~racesim.ocp.transcription.LGRTranscription`: decision vector
``[vec(X) (nx, n_col + 1); vec(U) (nu, n_col); vec(Z) (nz, n_col)]`` (column-major, scaled), and
constraint rows degree group by degree group (ascending degree), interval by interval
``[vec(res) (nx + nz, N); vec(g) (ng, N)]``, then the periodicity rows.
"""

from __future__ import annotations

import numpy as np

from racesim.ocp import lgr
from racesim.ocp.mesh import Mesh


def point_weights(mesh: Mesh) -> np.ndarray:
    """``(h_k / 2) w_i`` (m) of every collocation point, in the order of ``mesh.collocation_points()``."""
    return np.concatenate([0.5 * h * lgr.quadrature_weights(int(N)) for h, N in zip(mesh.h, mesh.degrees)])


def row_layout(mesh: Mesh, n_res: int, n_path: int) -> tuple[np.ndarray, np.ndarray]:
    """Collocation point and row kind (``0 .. n_res + n_path - 1``) of every interval row of the NLP."""
    off = mesh.offsets
    points, kinds = [], []
    for N in sorted(set(int(d) for d in mesh.degrees)):
        for k in np.flatnonzero(mesh.degrees == N):
            for n_rows, first_kind in ((n_res, 0), (n_path, n_res)):
                points.append(off[k] + np.repeat(np.arange(N), n_rows))
                kinds.append(first_kind + np.tile(np.arange(n_rows), N))
    return np.concatenate(points).astype(np.int64), np.concatenate(kinds).astype(np.int64)


def _periodic_interp(s_old: np.ndarray, values: np.ndarray, s_new: np.ndarray, length: float) -> np.ndarray:
    """Rows of ``values`` (k, len(s_old)) interpolated linearly onto ``s_new``, periodic in ``length``."""
    return np.array([np.interp(s_new, s_old, row, period=length) for row in values]).reshape(len(values), len(s_new))


def transfer_duals(
    old: Mesh,
    new: Mesh,
    lam_x: np.ndarray,
    lam_g: np.ndarray,
    *,
    nx: int,
    nu: int,
    nz: int,
    n_path: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Bound and constraint multipliers of a solution on ``old`` as a start on ``new`` (same problem)."""
    length = float(old.breaks[-1])
    n_res = nx + nz
    w_old, w_new = point_weights(old), point_weights(new)
    s_old, s_new = old.collocation_points(), new.collocation_points()
    n_old, n_new = old.n_collocation, new.n_collocation
    lam_x = np.asarray(lam_x, dtype=float).reshape(-1)
    lam_g = np.asarray(lam_g, dtype=float).reshape(-1)
    # ---- constraint rows
    pts_old, kinds_old = row_layout(old, n_res, n_path)
    density = np.zeros((n_res + n_path, n_old))
    density[kinds_old, pts_old] = lam_g[: len(pts_old)] / w_old[pts_old]
    density_new = _periodic_interp(s_old, density, s_new, length)
    pts_new, kinds_new = row_layout(new, n_res, n_path)
    g_new = np.concatenate([density_new[kinds_new, pts_new] * w_new[pts_new], lam_g[len(pts_old) :]])
    # ---- variable bounds: states on the nodes (the lap-end node, not collocated, is copied)
    n_xo = nx * (n_old + 1)
    X = lam_x[:n_xo].reshape(nx, n_old + 1, order="F")
    Xn = np.empty((nx, n_new + 1))
    Xn[:, :n_new] = _periodic_interp(s_old, X[:, :n_old] / w_old, s_new, length) * w_new
    Xn[:, n_new] = X[:, n_old]
    parts = [Xn.ravel(order="F")]
    start = n_xo
    for n_var in (nu, nz):
        block = lam_x[start : start + n_var * n_old].reshape(n_var, n_old, order="F")
        start += n_var * n_old
        parts.append((_periodic_interp(s_old, block / w_old, s_new, length) * w_new).ravel(order="F"))
    return np.concatenate(parts), g_new
