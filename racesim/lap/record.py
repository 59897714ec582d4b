"""Rerun recording of lap results: the track mesh plus each run's line, car pose and series.

The car's orientation follows the road surface: its body axes are built from the surface
normal and the heading ``chi`` (eqs. 9, 12) in the Darboux frame and rotated to inertial axes
(z down) with the centre-line frame ``[t n m](s)``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from racesim.surfaces.geometry import body_axes

SERIES = {
    "speed": "u",
    "power_kW": ("engine_power", 1e-3),
    "lateral": "n",
    "sideslip_deg": ("sideslip", 180.0 / np.pi),
    "roll_deg": ("roll", 180.0 / np.pi),
    "ride_height/front_mm": ("front_ride_height", 1e3),
    "ride_height/rear_mm": ("rear_ride_height", 1e3),
    "aero/drag": "drag",
    "aero/downforce": "downforce",
    "aero/side_force": "side_force",
}


def body_rotations(surface: Any, s: np.ndarray, n: np.ndarray, chi: np.ndarray) -> np.ndarray:
    """World rotation matrices (T, 3, 3), columns the body axes x forward, y right, z down."""
    q = ca.SX.sym("q", len(surface.local_data_names))
    nn, cc = ca.SX.sym("n"), ca.SX.sym("chi")
    ex, ey, ez = body_axes(surface.geometry(q, nn), cc)
    f = ca.Function("axes", [q, nn, cc], [ca.horzcat(ex, ey, ez)])
    Q = surface.local_data_grid(s)
    frames = surface.frame(s)
    out = np.empty((len(s), 3, 3))
    fm = f.map(len(s))
    B = np.asarray(fm(Q, n.reshape(1, -1), chi.reshape(1, -1)))  # (3, 3T)
    for i in range(len(s)):
        out[i] = frames[i] @ B[:, 3 * i : 3 * i + 3]
    return out


def series_of(table: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    out = {}
    for name, src in SERIES.items():
        col, scale = (src, 1.0) if isinstance(src, str) else src
        if col in table:
            out[name] = np.asarray(table[col]) * scale
    for c in ("fr", "fl", "rr", "rl"):
        for kind in ("fz", "fy", "fx"):
            if f"{kind}_{c}" in table:
                out[f"tyres/{kind}/{c}"] = np.asarray(table[f"{kind}_{c}"])
    return out


def record_runs(path: Path, surface: Any, runs: dict[str, dict[str, np.ndarray]], *, name: str = "racesim") -> Path:
    """Write ``path`` (.rrd): the track mesh and one entity tree per run (``/runs/<label>``)."""
    from racesim.io.recording import Recording
    from racesim.surfaces.mesh import track_mesh

    mesh = track_mesh(surface)
    with Recording(path, recording_name=name, world_z_down=False) as rec:
        rec.log_track(mesh, colour_by="camber")
        for label, t in runs.items():
            R = body_rotations(surface, t["s"], t["n"], t["chi"])
            flip = np.diag([1.0, -1.0, -1.0])  # inertial z-down -> the mesh's z-up plotting frame
            pos = np.column_stack([t["x"], t["y"], t["z"]]) @ flip.T
            rot = np.einsum("ij,tjk->tik", flip, R)
            rec.log_run(label, t=t["t"], s=t["s"], position=pos, rotation=rot, series=series_of(t))
    return Path(path)
