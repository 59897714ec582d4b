"""Fit report: residuals per channel from the written track, closure, IPOPT statistics, plots, accuracy.

Residuals are recomputed from the exported surface (the file a lap solver will read), not from
the NLP, so they also check the export. Each survey point is associated with the fitted line by
:func:`racesim.fitting.projection.project` on a fine (0.5 m) sampling of the surface (a station
and its boundary points near the station's own ``s``, so a bridge's two passes stay apart); with
``d = R(s)^T (P - x_C(s))`` (frame components):

* ``centre``: ``|P - x_C(s)|`` for the centre stations, m (for boundary midpoints the in-plane
  part ``|(d_t, d_n)|`` only: a cambered road's edge midpoint lies off the centre line along ``m``);
* ``left_edge`` / ``right_edge``: ``|(d_n -+ w, d_m - m(s, -+w))|`` (the distance in the normal
  plane to the boundary curve), m;
* ``surface_height``: ``d_m - m(s, d_n)``, the cloud point's height along the road normal ``m``
  (positive below the surface), m. Points beyond ``3 delta`` (pseudo-Huber scale) count as
  down-weighted outliers.

:func:`accuracy` compares a fitted surface with a known truth (the synthetic survey's track)
station by station (every 1 m of the truth, projected onto the fit).

:func:`inward_bank` is the guard against a survey read with the wrong banking sign: the
curvature-weighted mean bank toward the inside of the turns,
``B = integral(Omega_z phi ds) / integral(|Omega_z| ds)``. A left turn has ``Omega_z < 0`` and
is banked inward (outside, right edge up) with ``phi < 0`` (:mod:`racesim.surfaces.base`); a right
turn has both signs the other way; so ``Omega_z phi > 0`` wherever a road is banked into its turn.
Below :data:`ADVERSE_BANK_DEG` the track falls toward the outside of most of its turning, as no
real circuit does.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from racesim.fitting.projection import PROJECTION_WINDOW_WIDTHS, Guess, Hints, project, station_hints
from racesim.fitting.survey import Survey
from racesim.io.atomic import atomic_write_text
from racesim.surfaces.local_data import LOCAL_DATA_NAMES

#: ``B`` (deg) below which a fitted track counts as adversely banked. Ovals are banked into their
#: turns (Indianapolis 9 deg, Darlington 23-25 deg: ``B`` of about their turn banking); road
#: courses have crossfalls of 1-2 deg that fall either way from corner to corner, so their ``B``
#: stays within about a degree of 0; a plan-view file gives exactly 0. The same oval read with the
#: reversed sign gives ``-B`` (Indianapolis about -9 deg). -3 deg lies clear of both.
ADVERSE_BANK_DEG = -3.0


def fine_guess(surface: Any, ds: float = 0.5) -> Guess:
    """A Guess-like sampling of a surface's centre line (for projection)."""
    n = max(16, round(surface.length / ds))
    s = np.arange(n) * (surface.length / n)
    e = surface.centre.euler(s)
    wl, wr = np.asarray(surface.half_width_left(s)), np.asarray(surface.half_width_right(s))
    return Guess(surface.length / n, surface.position(s, 0.0), e[:, 0], e[:, 1], e[:, 2], wl, wr, 0)


def _frame_components(
    surface: Any, points: np.ndarray, fg: Guess, hints: Hints | None = None
) -> tuple[np.ndarray, np.ndarray]:
    _, _, s = project(points, fg, hints)
    R = surface.frame(s)
    d = np.einsum("nji,nj->ni", R, points - surface.position(s, 0.0))
    return s, d


def _stats(r: np.ndarray, s: np.ndarray) -> dict[str, Any]:
    a = np.abs(r)
    i = int(np.argmax(a)) if len(a) else 0
    return {
        "points": len(r),
        "rms_m": float(np.sqrt(np.mean(r**2))) if len(r) else 0.0,
        "max_m": float(a.max()) if len(a) else 0.0,
        "max_at_s_m": float(s[i]) if len(a) else 0.0,
    }


def residuals(surface: Any, sv: Survey, huber_delta: float, cloud_used: np.ndarray | None = None) -> dict[str, Any]:
    """Per-channel residual arrays ``{channel: (s, r)}`` of ``sv`` against ``surface``."""
    fg = fine_guess(surface)
    hints = station_hints(sv, surface.length)
    out: dict[str, Any] = {}
    s, d = _frame_components(surface, sv.centre, fg, hints)
    out["centre"] = (s, np.linalg.norm(d[:, :2] if sv.centre_is_midpoint else d, axis=1))
    for name, pts, sign in (("left_edge", sv.left, -1.0), ("right_edge", sv.right, 1.0)):
        s, d = _frame_components(surface, pts, fg, hints)
        w = np.asarray(surface.half_width_left(s) if sign < 0 else surface.half_width_right(s))
        m = surface.camber_height(s, sign * w)
        out[name] = (s, np.hypot(d[:, 1] - sign * w, d[:, 2] - m))
    if sv.cloud is not None:
        pts = sv.cloud if cloud_used is None else sv.cloud[cloud_used]
        s, d = _frame_components(surface, pts, fg)
        out["surface_height"] = (s, d[:, 2] - surface.camber_height(s, d[:, 1]))
    return out


def summary(res_arrays: dict[str, Any], huber_delta: float) -> dict[str, Any]:
    out = {k: _stats(r, s) for k, (s, r) in res_arrays.items()}
    if "surface_height" in res_arrays:
        r = res_arrays["surface_height"][1]
        out["surface_height"]["down_weighted_outliers"] = int((np.abs(r) > 3 * huber_delta).sum())
        inl = np.abs(r) <= 3 * huber_delta
        out["surface_height"]["rms_inliers_m"] = float(np.sqrt(np.mean(r[inl] ** 2))) if inl.any() else 0.0
    return out


def plot_residuals(res_arrays: dict[str, Any], path: str | Path, title: str = "") -> Path:
    """PNG of every channel's residual along s (atomic write)."""
    from racesim.io.plotting import pyplot, save_figure

    plt = pyplot()
    fig, axes = plt.subplots(len(res_arrays), 1, figsize=(10, 2.2 * len(res_arrays)), sharex=True, squeeze=False)
    for ax, (name, (s, r)) in zip(axes[:, 0], res_arrays.items()):
        ax.plot(s, r * 100, ".", ms=1.5)
        ax.set_ylabel(f"{name}\n[cm]")
        ax.grid(alpha=0.3)
        if name == "surface_height" and len(r):
            lim = max(5 * float(np.percentile(np.abs(r), 95)) * 100, 1.0)
            ax.set_ylim(-lim, lim)
    axes[-1, 0].set_xlabel("s [m]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, path, dpi=90)


def write_json(path: str | Path, data: dict[str, Any]) -> Path:
    import json

    return atomic_write_text(path, json.dumps(data, indent=2) + "\n")


def accuracy(fitted: Any, truth: Any, ds: float = 1.0) -> dict[str, float]:
    """Errors of ``fitted`` against ``truth`` (RoadSurfaces), sampled every ``ds`` m of the truth."""
    st = np.arange(0.0, truth.length, ds)
    fg = fine_guess(fitted)
    xt = truth.position(st, 0.0)
    width = np.asarray(truth.half_width_left(st)) + np.asarray(truth.half_width_right(st))
    hints = Hints(s=st * (fitted.length / truth.length), window=PROJECTION_WINDOW_WIDTHS * float(width.max()))
    _, _, sf = project(xt, fg, hints)
    out: dict[str, float] = {}
    out["centre_rms_m"] = float(np.sqrt(np.mean(np.sum((fitted.position(sf, 0.0) - xt) ** 2, axis=1))))
    bank = fitted.lateral_slope_deg(sf, 0.0) - truth.lateral_slope_deg(st, 0.0)
    out["banking_rms_deg"] = float(np.sqrt(np.mean(bank**2)))
    for name, sign in (("left", -1.0), ("right", 1.0)):
        wf = np.asarray(fitted.half_width_left(sf) if sign < 0 else fitted.half_width_right(sf))
        wt = np.asarray(truth.half_width_left(st) if sign < 0 else truth.half_width_right(st))
        out[f"half_width_{name}_rms_m"] = float(np.sqrt(np.mean((wf - wt) ** 2)))
        cam = fitted.lateral_slope_deg(sf, sign * wf) - truth.lateral_slope_deg(st, sign * wt)
        out[f"edge_camber_{name}_rms_deg"] = float(np.sqrt(np.mean(cam**2)))
        out[f"edge_camber_{name}_max_deg"] = float(np.abs(cam).max())
    i = LOCAL_DATA_NAMES.index("Omega_z")
    oz_f = fitted.local_data_grid(sf)[i]
    oz_t = truth.local_data_grid(st)[i]
    out["omega_z_rel_rms"] = float(np.sqrt(np.mean((oz_f - oz_t) ** 2)) / np.sqrt(np.mean(oz_t**2)))
    out["length_error_m"] = float(fitted.length - truth.length)
    return out


def closure(surface: Any) -> dict[str, float]:
    """Position gap ``|x_C(L) - x_C(0)|`` (m) and the heading winding error (rad) of a surface."""
    from racesim.surfaces.road import heading_turns

    turns = heading_turns(surface)
    return {
        "position_gap_m": float(np.linalg.norm(surface.closure_error())),
        "heading_error_rad": float(abs(turns - round(turns)) * 2 * math.pi),
        "heading_turns": float(turns),
    }


def inward_bank(surface: Any, ds: float = 1.0) -> dict[str, Any]:
    """``B``, the curvature-weighted mean bank toward the inside of the turns (module docstring), deg,
    on a uniform grid of about ``ds`` m, and whether it is adverse (below :data:`ADVERSE_BANK_DEG`)."""
    n = max(16, round(surface.length / ds))
    q = surface.local_data_grid(np.arange(n) * (surface.length / n))
    omega_z = q[LOCAL_DATA_NAMES.index("Omega_z")]
    phi = q[LOCAL_DATA_NAMES.index("phi")]
    bank = math.degrees(float(np.sum(omega_z * phi) / np.sum(np.abs(omega_z))))
    return {"inward_bank_deg": bank, "adverse_below_deg": ADVERSE_BANK_DEG, "adverse": bank < ADVERSE_BANK_DEG}
