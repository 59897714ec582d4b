"""Initial centre line from a survey and the association of survey points with ``s``.

* :func:`initial_guess`: the closed polyline of centre stations resampled at ``N = round(L0/step)``
  equal arc-length steps ``h0 = L0/N``; tangents by central differences over two nodes,
  ``theta = unwrap(atan2(t_y, t_x))``, ``mu = asin(-t_z)`` (z down, eq. 5), ``phi`` from the
  boundary-to-boundary vector ``v``: ``n_z = cos(mu) sin(phi)`` (eq. 3) so
  ``phi = asin(v_z / (|v| cos(mu)))``; half-widths from the boundaries' lateral offsets; the
  winding ``turns`` from the summed heading increments (any whole number the data give: +-1, 0
  for a figure of eight), which must equal the survey stations' (:attr:`Survey.turns`).
* :func:`project`: each point's interval ``k`` and fraction ``tau`` (so ``s = (k + tau) h``) with
  the along-track offset zero against linearly blended tangents,
  ``tau = f_k / (f_k - f_{k+1})``, ``f_j = (P - C_j) . t_j`` (exact for a circular arc),
  starting from the nearest node: of all nodes (3D k-d tree) for an unordered point (a cloud), or
  for a survey station and its paired boundary points of the nodes within
  ``PROJECTION_WINDOW_WIDTHS`` track widths along ``s`` of the station's own arc length
  (:func:`station_hints`). Where the lap crosses itself (a bridge in a plan-view survey,
  :mod:`racesim.fitting.crossings`) a boundary point of one pass lies nearer the other pass's
  centre line than its own; the window (3 widths, under half the 10 widths that separate the
  passes of a crossing) keeps every station on its own pass. Elsewhere the nearest node lies in
  the window and the association is the k-d tree's.

Symbols: ``C`` node positions (N, 3) m, ``T`` unit tangents, ``h`` step (m).
"""

from __future__ import annotations

import math

import attrs
import numpy as np
from scipy.spatial import cKDTree

from racesim.core.errors import ConfigError
from racesim.fitting.crossings import CROSSING_MIN_WIDTHS
from racesim.fitting.survey import Survey
from racesim.surfaces.centreline import rotation

#: Half-width of the window of nodes a survey station is projected onto, in track widths (module docstring).
PROJECTION_WINDOW_WIDTHS = 3.0
assert PROJECTION_WINDOW_WIDTHS < CROSSING_MIN_WIDTHS / 2


@attrs.frozen(kw_only=True)
class Hints:
    """Expected ``s`` (m) of ordered points and the half-width of the window of nodes they may project onto, m."""

    s: np.ndarray = attrs.field(eq=False)
    window: float


def station_hints(sv: Survey, length: float) -> Hints:
    """Hints for the survey's stations (and their paired boundary points) on a line of ``length`` m."""
    scale = length / sv.polyline_length()
    return Hints(s=sv.station_s() * scale, window=PROJECTION_WINDOW_WIDTHS * sv.max_width())


@attrs.frozen
class Guess:
    """Node values of the initial centre line (arrays of length N)."""

    h: float
    p: np.ndarray = attrs.field(eq=False)  # (N, 3)
    theta: np.ndarray = attrs.field(eq=False)
    mu: np.ndarray = attrs.field(eq=False)
    phi: np.ndarray = attrs.field(eq=False)
    wl: np.ndarray = attrs.field(eq=False)
    wr: np.ndarray = attrs.field(eq=False)
    turns: int

    @property
    def n(self) -> int:
        return len(self.theta)

    def frames(self) -> np.ndarray:
        return rotation(self.theta, self.mu, self.phi)


def _resample(points: np.ndarray, n: int) -> tuple[np.ndarray, float]:
    closed = np.vstack([points, points[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    cum = np.r_[0.0, np.cumsum(seg)]
    length = float(cum[-1])
    s = np.arange(n) * (length / n)
    out = np.column_stack([np.interp(s, cum, closed[:, j]) for j in range(3)])
    return out, length


def _tangents(p: np.ndarray) -> np.ndarray:
    d = (np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)) * (8.0 / 12.0)
    d -= (np.roll(p, -2, axis=0) - np.roll(p, 2, axis=0)) / 12.0  # 4th-order central difference
    return d / np.linalg.norm(d, axis=1)[:, None]


def euler_from_tangents(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """``theta`` (unwrapped), ``mu`` and the winding (turns) of a closed line's unit tangents."""
    theta = np.unwrap(np.arctan2(t[:, 1], t[:, 0]))
    mu = np.arcsin(np.clip(-t[:, 2], -1.0, 1.0))
    close = (math.atan2(t[0, 1], t[0, 0]) - theta[-1] + math.pi) % (2 * math.pi) - math.pi
    total = theta[-1] + close - theta[0]
    turns = round(total / (2 * math.pi))
    return theta, mu, int(turns)


def initial_guess(sv: Survey, step: float) -> Guess:
    """Initial centre line on ``N = round(L0 / step)`` nodes (module docstring)."""
    length0 = sv.polyline_length()
    n = round(length0 / step)
    if n < 16:
        raise ConfigError(
            "step too large for the circuit", key="--step", expected=f"<= {length0 / 16:.2f} m", found=step
        )
    p, length = _resample(sv.centre, n)
    h = length / n
    t = _tangents(p)
    theta, mu, turns = euler_from_tangents(t)
    if turns != sv.turns:
        raise ConfigError(
            f"the centre line resampled at the step winds by {turns} turns, the survey's stations by {sv.turns}",
            file=sv.file,
            key="--step",
            expected=f"a step short enough to follow every corner (stations every {length0 / sv.stations:.2f} m)",
            found=step,
        )
    g0 = Guess(h, p, theta, mu, np.zeros(n), np.ones(n), np.ones(n), turns)
    hints = station_hints(sv, length)
    k, tau, _ = project(sv.centre, g0, hints)
    sl = k + tau
    vec = sv.right - sv.left
    width = np.linalg.norm(vec, axis=1)
    sin_phi_cm = vec[:, 2] / width
    nodes = np.arange(n)
    per = np.r_[sl - n, sl, sl + n]
    order = np.argsort(per)

    def interp(values: np.ndarray) -> np.ndarray:
        return np.interp(nodes, per[order], np.r_[values, values, values][order])

    phi = np.arcsin(np.clip(interp(sin_phi_cm) / np.cos(mu), -0.99, 0.99))
    g1 = attrs.evolve(g0, phi=phi)
    dl = lateral(sv.left, g1, hints)
    dr = lateral(sv.right, g1, hints)
    return attrs.evolve(g1, wl=np.maximum(interp(-dl), 0.1), wr=np.maximum(interp(dr), 0.1))


def _nearest_in_window(points: np.ndarray, g: Guess, hints: Hints) -> np.ndarray:
    """Index of the nearest node to each point among those within ``hints.window`` m of its ``hints.s``."""
    m = max(1, math.ceil(hints.window / g.h))
    k0 = np.rint(np.asarray(hints.s, float) / g.h).astype(int)
    cand = (k0[:, None] + np.arange(-m, m + 1)[None, :]) % g.n
    d2 = np.sum((g.p[cand] - points[:, None, :]) ** 2, axis=2)
    return cand[np.arange(len(points)), np.argmin(d2, axis=1)]


def project(points: np.ndarray, g: Guess, hints: Hints | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Interval ``k`` (int), fraction ``tau`` in [0, 1] and ``s = (k + tau) h`` of each point.

    ``hints``: the points are ordered survey stations (module docstring); None: nearest of all nodes.
    """
    n = g.n
    R = g.frames()
    C, T = g.p, R[:, :, 0]
    near = cKDTree(C).query(points)[1] if hints is None else _nearest_in_window(points, g, hints)
    f = np.einsum("ij,ij->i", points - C[near], T[near])
    k = np.where(f >= 0, near, (near - 1) % n)
    k1 = (k + 1) % n
    f0 = np.einsum("ij,ij->i", points - C[k], T[k])
    f1 = np.einsum("ij,ij->i", points - C[k1], T[k1])
    with np.errstate(divide="ignore", invalid="ignore"):
        tau = np.where(np.abs(f0 - f1) > 1e-12, f0 / (f0 - f1), 0.0)
    tau = np.clip(tau, 0.0, 1.0)
    return k.astype(int), tau, (k + tau) * g.h


def lateral(points: np.ndarray, g: Guess, hints: Hints | None = None) -> np.ndarray:
    """Lateral offset ``n`` (m, positive right) of points from the guess centre line (``hints``: :func:`project`)."""
    k, tau, _ = project(points, g, hints)
    k1 = (k + 1) % g.n
    R = g.frames()
    c = (1 - tau)[:, None] * g.p[k] + tau[:, None] * g.p[k1]
    nv = (1 - tau)[:, None] * R[k, :, 1] + tau[:, None] * R[k1, :, 1]
    return np.einsum("ij,ij->i", points - c, nv)
