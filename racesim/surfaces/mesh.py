"""Triangle-mesh export of a road surface for visualisation (z UP plotting axes).

Vertices lie on a grid of ``n_s`` stations in s and ``n_lat`` points across the road from the
left boundary (``n = -w_l``) to the right one (``n = +w_r``); quads wrap around the start line
(no seam) and are split into two triangles wound anticlockwise seen from above, so face normals
point up. Coordinates are the plotting axes ``(x, -y, -z)`` of the inertial ones (see
:mod:`racesim.surfaces.base`): z is elevation, up.

Symbols: ``camber_deg`` the lateral slope of the road at the vertex (deg, positive rising to the
right), ``elevation`` the vertex height (m).
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

PLOT = np.array([1.0, -1.0, -1.0])


def to_plot(xyz: np.ndarray) -> np.ndarray:
    """Inertial (z down) points to plotting axes (z up): ``(x, -y, -z)``."""
    return np.asarray(xyz, float) * PLOT


@attrs.frozen
class TrackMesh:
    """Arrays for a 3D viewer: vertices (N,3), faces (M,3) int, normals (N,3) unit, per-vertex
    camber_deg (N,) and elevation (N,), and closed polylines (K+1,3) of the boundaries and the
    centre line (last point repeats the first). Vertex ``i * n_lat + j`` is station i, lateral j."""

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    camber_deg: np.ndarray
    elevation: np.ndarray
    left: np.ndarray
    right: np.ndarray
    centre: np.ndarray
    s: np.ndarray
    n_lat: int


def track_mesh(surface: Any, *, ds: float = 5.0, n_lat: int = 9) -> TrackMesh:
    """Mesh of ``surface`` with stations about ``ds`` m apart and ``n_lat`` points across."""
    n_s = max(8, round(surface.length / ds))
    s = np.arange(n_s) * (surface.length / n_s)
    wl, wr = np.asarray(surface.half_width_left(s)), np.asarray(surface.half_width_right(s))
    frac = np.linspace(0.0, 1.0, n_lat)
    n = -wl[:, None] + (wl + wr)[:, None] * frac[None, :]
    S = np.repeat(s[:, None], n_lat, axis=1)
    pts = to_plot(surface.position(S.ravel(), n.ravel()))
    q = surface.local_data_grid(S.ravel())
    normals = np.empty_like(pts)
    for k in range(0, len(pts), 20000):
        sl = slice(k, k + 20000)
        e_m = _normals(surface, q[:, sl], n.ravel()[sl], S.ravel()[sl])
        normals[sl] = -to_plot(e_m)  # up-pointing normal in plotting axes
    i = np.arange(n_s)[:, None]
    j = np.arange(n_lat - 1)[None, :]
    a = i * n_lat + j
    b = ((i + 1) % n_s) * n_lat + j
    # stations run along s; with j growing to the right, (a, a+1, b) is anticlockwise from above
    tri1 = np.stack([a, a + 1, b], axis=-1).reshape(-1, 3)
    tri2 = np.stack([a + 1, b + 1, b], axis=-1).reshape(-1, 3)
    faces = np.vstack([tri1, tri2]).astype(np.int64)
    grid = pts.reshape(n_s, n_lat, 3)

    def closed(p: np.ndarray) -> np.ndarray:
        return np.vstack([p, p[:1]])

    centre = to_plot(surface.position(s, np.zeros_like(s)))
    return TrackMesh(
        vertices=pts,
        faces=faces,
        normals=normals,
        camber_deg=np.asarray(surface.lateral_slope_deg(S.ravel(), n.ravel())),
        elevation=pts[:, 2].copy(),
        left=closed(grid[:, 0]),
        right=closed(grid[:, -1]),
        centre=closed(centre),
        s=s,
        n_lat=n_lat,
    )


def _normals(surface: Any, q: np.ndarray, n: np.ndarray, s: np.ndarray) -> np.ndarray:
    f = surface.geometry_function().map(q.shape[1])
    e_m = np.asarray(f(q, n[None, :])[5]).T  # Darboux components, (N, 3)
    R = surface.frame(s)
    return np.einsum("nij,nj->ni", R, e_m)
