"""Solver defaults derived from the track: the collocation mesh, its continuation ladder, the guess's stations.

A 2 km oval and a 7 km road course with 12 m hairpins need different meshes, so the ``solver:``
settings left at ``auto`` are derived from the surface's length and centre-line curvature
``Omega_z(s)`` (rad/m):

* **Mesh** (``intervals: auto``): the interval length follows the corner radius,
  ``h(s) = clip(RADIUS_FRACTION * R(s), H_MIN, H_MAX)`` with ``R(s)`` the smallest radius within
  ``LOOK_AROUND`` metres of ``s`` (so corner entries and exits get the corner's resolution too);
  the breaks are placed at equal steps of ``integral ds / h`` (a non-uniform mesh, the interval count
  rounded up). A hairpin of 12 m radius gets intervals of 6 m, a straight 20 m.
* **Continuation** (``coarse_intervals: auto``): none. A coarse mesh on a road course does not
  resolve its corners, and its optimum is another lap: on Spielberg (4.3 km) the 59-interval level
  (the graded mesh at a quarter of its 237 intervals) converged to 96.4 s against about 100.4 s on
  the full mesh, and the 118-interval level started from it left feasibility (inf_pr 27, dual
  infeasibility 1e10) where a cold start on the full mesh converged. Ovals, whose coarse solutions
  are close to the fine ones, still gain from a ladder given explicitly (``scenarios/darlington.yaml``).
* **Guess stations** (``qss_step: auto``): ``clip(STEP_FRACTION * R_5, STEP_MIN, STEP_MAX)`` with
  ``R_5`` the 5th percentile of the radius over the lap: 8-20 m on road courses, 40 m on
  Darlington (183 m turns).

:func:`choose` returns the chosen values with one line saying what was chosen and why, which
``racesim solve`` prints.
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

from racesim.ocp.mesh import Mesh

#: interval length as a fraction of the local corner radius
RADIUS_FRACTION = 0.5
#: shortest and longest interval of an automatic mesh, m
H_MIN, H_MAX = 5.0, 20.0
#: a station takes the smallest radius within this distance either side, m
LOOK_AROUND = 40.0
#: guess stations: fraction of the 5th-percentile radius, and the bounds, m
STEP_FRACTION, STEP_MIN, STEP_MAX = 0.5, 8.0, 40.0
#: sampling step of the curvature, m
SAMPLE_STEP = 1.0


@attrs.frozen
class TrackScales:
    """Radii of a lap: ``s`` (m) samples, ``radius`` (m, the smallest within ``LOOK_AROUND``), length (m)."""

    s: np.ndarray = attrs.field(eq=False)
    radius: np.ndarray = attrs.field(eq=False)
    length: float

    @classmethod
    def of(cls, surface: Any) -> TrackScales:
        L = float(surface.length)
        s = np.linspace(0.0, L, max(int(np.ceil(L / SAMPLE_STEP)), 16), endpoint=False)
        names = list(surface.local_data_names)
        omega = np.abs(np.asarray(surface.local_data_grid(s), dtype=float)[names.index("Omega_z")])
        window = max(round(LOOK_AROUND / (L / s.size)), 0)
        peak = omega.copy()
        for shift in range(1, window + 1):  # running maximum of |Omega_z| over +-LOOK_AROUND (periodic)
            peak = np.maximum(peak, np.maximum(np.roll(omega, shift), np.roll(omega, -shift)))
        radius = 1.0 / np.maximum(peak, 1e-6)
        return cls(s, radius, L)

    def interval_length(self) -> np.ndarray:
        """Target interval length ``h(s)`` at the samples, m."""
        return np.clip(RADIUS_FRACTION * self.radius, H_MIN, H_MAX)

    def mesh(self, degree: int, intervals: int | None = None) -> Mesh:
        """The curvature-graded mesh: ``intervals`` of them (default: as ``interval_length`` asks)."""
        density = 1.0 / self.interval_length()
        ds = self.length / self.s.size
        cumulative = np.concatenate([[0.0], np.cumsum(density) * ds])
        total = cumulative[-1]
        n = int(np.ceil(total)) if intervals is None else int(intervals)
        grid = np.append(self.s, self.length)
        breaks = np.interp(np.linspace(0.0, total, n + 1), cumulative, grid)
        breaks[0], breaks[-1] = 0.0, self.length
        return Mesh(breaks, np.full(n, degree))

    def qss_step(self) -> float:
        """Station step of the quasi-steady guess, m."""
        return float(np.clip(STEP_FRACTION * np.percentile(self.radius, 5), STEP_MIN, STEP_MAX))


@attrs.frozen
class Chosen:
    """What ``auto`` became: the mesh, the continuation meshes, the guess step (m) and a line saying so."""

    mesh: Mesh | None
    continuation: list[Mesh] | None
    qss_step: float
    note: str


def choose(surface: Any, *, intervals: int | None, degree: int, coarse: Any, qss_step: float | None) -> Chosen:
    """Resolve the ``auto`` settings (``None``) for ``surface``; explicit values pass through.

    ``coarse`` is ``None`` (auto) or the explicit ``coarse_intervals`` tuple (then the backend builds
    uniform levels itself and ``continuation`` is None). ``mesh`` is None when ``intervals`` is explicit.
    """
    scales = TrackScales.of(surface)
    parts = []
    mesh = None
    if intervals is None:
        mesh = scales.mesh(degree)
        h = mesh.h
        parts.append(f"{mesh.intervals} intervals, {h.min():.1f}-{h.max():.1f} m long (by the corner radius)")
    continuation = None
    if coarse is None:
        continuation = []
        parts.append("no continuation")
    step = scales.qss_step() if qss_step is None else float(qss_step)
    if qss_step is None:
        parts.append(f"guess stations every {step:.1f} m")
    radius = np.percentile(scales.radius, 5)
    note = ""
    if parts:
        note = (f"solver settings from the track ({scales.length:.0f} m, 5th-percentile corner radius "
                f"{radius:.0f} m): " + "; ".join(parts))  # fmt: skip
    return Chosen(mesh, continuation, step, note)
