"""Plan-view crossings of a survey: a bridge or tunnel (accepted, warned) told apart from a fold (refused).

A plan-view survey of a circuit that passes over itself (Suzuka's figure of eight) has a centre
line and boundaries that cross a far part of the lap. A boundary that folds over itself (its
offset larger than the corner's radius, a spike in the data) also crosses itself. Every crossing
of the centre line or of a boundary with itself (plan view, segments ``i`` and ``j`` of the closed
polylines, stations 1-based in messages) is measured by

* its separation along the lap, ``d = min(|s_a - s_b|, L - |s_a - s_b|)`` (``s`` the arc length of
  the centre stations' polyline, ``L`` its length, m), in track widths ``W`` (the largest full
  plan width ``|left - right|`` of the four stations, m), and
* its angle ``alpha`` between the two segments, 0 to 90 deg.

**Rule.** A crossing is a bridge or tunnel when ``d > CROSSING_MIN_WIDTHS W`` (10) and
``alpha > CROSSING_MIN_ANGLE_DEG`` (30 deg); anything else is a fold or bad data, a ConfigError
naming the stations. Why these bounds:

* A fold is a corner's inner edge: where a corner turning by ``D`` has a radius ``R`` below the
  edge's offset ``w``, the two straight offsets cross each other ``2 (w - R) tan(D/2) + R D`` apart
  along ``s``, at most ``2 w tan(D/2)`` (the sharp kink, ``R = 0``), at the angle ``180 deg - D``.
  At ``alpha = 30 deg`` that is ``2 w tan(75 deg) = 7.5 w``, and ``w < W``: no fold of a corner
  meets both bounds. A fold with a larger separation is a near-reversal (``D`` near 180 deg),
  whose offsets cross at a small angle; a spike crosses between neighbouring stations.
* A bridge joins parts of the lap separated by a whole loop of road: Suzuka's crossing is
  2.4 km (about 170 widths) from its other pass, at 60 deg. Two parts of a lap meeting at 30 deg
  or less would share road over ``W / sin(alpha) >= 2 W``: a lap retracing itself or two roads
  whose data overlap, not a crossing.

A boundary crossing must also lie at a crossing of the centre line (each of its two passes
within ``2 W / sin(alpha)`` plus two station spacings of the centre line's, the farthest the
edges of two crossing roads meet from their centre lines' crossing); a boundary crossing a far
part of the lap where the centre line does not is two parts of the road overlapping, refused.

**Winding.** :func:`plan_turns` is the heading's net rotation around the closed centre polyline,
in turns: the sum of its exterior angles (each in ``(-pi, pi]``) over ``2 pi``, a whole number by
construction (+-1 for a simple circuit, 0 for a figure of eight). Whitney's theorem ties it to the
crossings: a closed plane curve crossing itself ``c`` times (transversally) winds by ``c + 1``
turns modulo 2, so a winding of the wrong parity is a ConfigError (a heading reversal in the data,
or a crossing the survey does not show).

Symbols: ``s`` arc length (m), ``L`` lap length (m), ``W`` track width (m), ``alpha`` crossing angle (deg).
"""

from __future__ import annotations

import math

import attrs
import numpy as np

from racesim.core.errors import ConfigError

#: Least separation along the lap of a bridge crossing, in track widths (module docstring).
CROSSING_MIN_WIDTHS = 10.0
#: Least angle of a bridge crossing, deg (module docstring).
CROSSING_MIN_ANGLE_DEG = 30.0
#: Round-off margin of the segment fractions of :func:`segment_crossings`.
_EPS = 1e-9


@attrs.frozen
class Crossing:
    """A crossing of the centre line over a far part of the lap: both passes' ``s`` (m, s_a < s_b), the angle (deg)."""

    s_a: float
    s_b: float
    angle_deg: float

    def reversed(self, length: float) -> Crossing:
        """The same crossing on the lap run the other way (``s' = L - s``, ``length`` L in m)."""
        return Crossing(length - self.s_b, length - self.s_a, self.angle_deg)

    def warning(self, scale: float = 1.0) -> str:
        """The fit's warning, with ``s`` times ``scale`` (fitted length over survey length)."""
        return (
            f"the circuit crosses itself at s = {self.s_a * scale:.0f} m and s = {self.s_b * scale:.0f} m, "
            f"at {self.angle_deg:.0f} deg (a bridge or tunnel in a plan-view survey)"
        )


def station_s(c: np.ndarray) -> tuple[np.ndarray, float]:
    """Arc length of each station along the closed polyline ``c`` (K, 2 or 3) from station 0, and its length, m."""
    seg = np.linalg.norm(np.diff(np.vstack([c, c[:1]]), axis=0), axis=1)
    return np.r_[0.0, np.cumsum(seg[:-1])], float(seg.sum())


def plan_turns(xy: np.ndarray) -> int:
    """Net heading rotation of the closed plan polyline ``xy`` (K, 2), in whole turns (module docstring)."""
    d = np.diff(np.vstack([xy, xy[:1]]), axis=0)
    heading = np.arctan2(d[:, 1], d[:, 0])
    turn = np.angle(np.exp(1j * (np.roll(heading, -1) - heading)))
    return round(float(turn.sum()) / (2 * math.pi))


def segment_crossings(xy: np.ndarray, chunk: int = 256) -> np.ndarray:
    """Every crossing of non-adjacent segments of the closed plan polyline ``xy`` (K, 2).

    Rows ``(i, j, t, u)``: segment ``i`` (station i to i+1, 0-based, ``i < j``) at fraction ``t`` meets
    segment ``j`` at fraction ``u``; fractions in ``[-eps, 1 - eps)`` (``eps`` = 1e-9) so a crossing
    through a station counts once whichever way round-off puts it.
    """
    a, b = xy, np.roll(xy, -1, axis=0)
    n = len(a)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    idx = np.arange(n)
    out = []
    for i0 in range(0, n, chunk):
        i = idx[i0 : i0 + chunk]
        ov = (lo[i, None, 0] <= hi[None, :, 0]) & (hi[i, None, 0] >= lo[None, :, 0])
        ov &= (lo[i, None, 1] <= hi[None, :, 1]) & (hi[i, None, 1] >= lo[None, :, 1])
        gap = idx[None, :] - i[:, None]
        ov &= (gap > 1) & (gap < n - 1)
        ii, jj = np.nonzero(ov)
        p, r = a[i[ii]], b[i[ii]] - a[i[ii]]
        q, sv = a[jj], b[jj] - a[jj]
        den = r[:, 0] * sv[:, 1] - r[:, 1] * sv[:, 0]
        qp = q - p
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (qp[:, 0] * sv[:, 1] - qp[:, 1] * sv[:, 0]) / den
            u = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / den
        hit = (np.abs(den) > 1e-12) & (t >= -_EPS) & (t < 1 - _EPS) & (u >= -_EPS) & (u < 1 - _EPS)
        out.append(np.column_stack([i[ii][hit], jj[hit], t[hit], u[hit]]))
    return np.vstack(out) if out else np.zeros((0, 4))


def _angle_deg(xy: np.ndarray, i: int, j: int) -> float:
    """Angle between segments ``i`` and ``j`` of the closed polyline ``xy``, 0 to 90 deg."""
    r = xy[(i + 1) % len(xy)] - xy[i]
    v = xy[(j + 1) % len(xy)] - xy[j]
    c = abs(float(r @ v)) / (np.linalg.norm(r) * np.linalg.norm(v))
    return math.degrees(math.acos(min(c, 1.0)))


@attrs.frozen
class _Hit:
    """A self-crossing of a line: segments ``i < j``, both passes' ``s``, separation, width (m), angle (deg)."""

    i: int
    j: int
    s_a: float
    s_b: float
    separation: float
    width: float
    angle: float

    def is_bridge(self) -> bool:
        return self.separation > CROSSING_MIN_WIDTHS * self.width and self.angle > CROSSING_MIN_ANGLE_DEG


def _hits(line: np.ndarray, s: np.ndarray, length: float, width: np.ndarray) -> list[_Hit]:
    """The self-crossings of the closed plan polyline ``line`` (K, 2) whose stations sit at ``s`` (m)."""
    k = len(line)
    seg = np.diff(np.r_[s, length])
    out = []
    for i, j, t, u in segment_crossings(line):
        i, j = int(i), int(j)
        sa, sb = s[i] + t * seg[i], s[j] + u * seg[j]
        d = abs(sb - sa)
        w = float(max(width[i], width[(i + 1) % k], width[j], width[(j + 1) % k]))
        out.append(_Hit(i, j, float(sa), float(sb), min(d, length - d), w, _angle_deg(line, i, j)))
    return out


def _fold_error(name: str, hit: _Hit, file: str | None) -> ConfigError:
    return ConfigError(
        f"the {name} intersects itself (plan view) between stations {hit.i + 1} and {hit.j + 1}",
        file=file,
        expected=f"a simple closed {name}, or a bridge or tunnel crossing between parts of the lap more than "
        f"{CROSSING_MIN_WIDTHS:g} track widths ({CROSSING_MIN_WIDTHS * hit.width:.0f} m here) apart along it "
        f"at more than {CROSSING_MIN_ANGLE_DEG:g} deg",
        found=f"{hit.separation:.1f} m apart along the lap at {hit.angle:.0f} deg (a fold or bad data)",
        has_found=True,
    )


def _lap_distance(a: float, b: float, length: float) -> float:
    d = abs(a - b) % length
    return min(d, length - d)


def _at_centre_crossing(hit: _Hit, centre: list[_Hit], spacing: float, length: float) -> bool:
    """Whether both passes of a boundary crossing lie at a centre-line crossing (module docstring)."""
    tol = 2.0 * hit.width / math.sin(math.radians(hit.angle)) + 2.0 * spacing
    for c in centre:
        for a, b in ((c.s_a, c.s_b), (c.s_b, c.s_a)):
            if _lap_distance(hit.s_a, a, length) <= tol and _lap_distance(hit.s_b, b, length) <= tol:
                return True
    return False


def check_crossings(
    centre: np.ndarray, left: np.ndarray, right: np.ndarray, file: str | None = None
) -> tuple[Crossing, ...]:
    """The centre line's bridge crossings of paired stations (K, 3); ConfigError for a fold (module docstring)."""
    s, length = station_s(centre)
    width = np.linalg.norm((left - right)[:, :2], axis=1)
    spacing = length / len(centre)
    centre_hits = _hits(centre[:, :2], s, length, width)
    for hit in centre_hits:
        if not hit.is_bridge():
            raise _fold_error("centre line", hit, file)
    for name, line in (("left boundary", left), ("right boundary", right)):
        for hit in _hits(line[:, :2], s, length, width):
            if not hit.is_bridge():
                raise _fold_error(name, hit, file)
            if not _at_centre_crossing(hit, centre_hits, spacing, length):
                raise ConfigError(
                    f"the {name} crosses itself between stations {hit.i + 1} and {hit.j + 1} (s = {hit.s_a:.0f} m "
                    f"and {hit.s_b:.0f} m) where the centre line does not cross: two parts of the road overlap",
                    file=file,
                    expected="boundaries that cross another part of the lap only where the centre line does "
                    "(a bridge or tunnel)",
                )
    return tuple(Crossing(h.s_a, h.s_b, h.angle) for h in centre_hits)


def check_winding(centre: np.ndarray, crossings: tuple[Crossing, ...], file: str | None = None) -> int:
    """The centre line's winding in turns (:func:`plan_turns`); ConfigError when its parity contradicts them.

    ``centre``: (K, 3) stations, m; ``crossings``: :func:`check_crossings`'s.
    """
    turns = plan_turns(centre[:, :2])
    if (turns + len(crossings)) % 2 == 0:
        raise ConfigError(
            f"the centre line's heading winds by {turns} turns but it crosses itself {len(crossings)} times",
            file=file,
            expected="an odd number of turns for an even number of crossings and an even one for an odd number "
            "(Whitney: +-1 for a simple circuit, 0 for a figure of eight); a heading reversal in the data breaks it",
        )
    return turns
