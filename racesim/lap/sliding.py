"""Tyres sliding past their peak in a lap solution: the mark of a spurious local optimum.

A minimum-lap-time solution keeps every tyre near or below the slip angle of its pure-slip
lateral-force peak. From some initial guesses IPOPT converges instead to a local optimum in which the
steering saws from side to side and the front tyres run at two to nine times their peak slip angle
(a synthetic Darlington with a 14.4 m width, guessed at 50 m stations: 30.35 s; at 10 m: 29.12 s). This
module finds such stretches, for any tyre component, at the collocation points of a solution.

Symbols: ``alpha`` slip angle (rad), ``alpha*`` the slip angle of the tyre's largest pure-slip lateral
force at the point's load and on the same side (:func:`racesim.tyres.peaks.peak_slip_angles`: a
0.002 rad grid up to 0.6 rad, at 33 loads spanning the solution's and interpolated between them), ``s`` (m).
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

from racesim.chassis import CORNERS
from racesim.tyres.peaks import peak_slip_angles


@attrs.frozen
class SlideSpan:
    """A stretch of the lap where one tyre runs beyond ``limit`` times its peak slip angle."""

    corner: str
    s_start: float
    s_end: float
    worst_ratio: float

    def describe(self) -> str:
        return f"{self.corner} at s = {self.s_start:.0f}-{self.s_end:.0f} m (up to {self.worst_ratio:.1f}x)"


def sliding_spans(model: Any, sol: Any, limit: float) -> list[SlideSpan]:
    """Stretches where a tyre's ``|alpha| / alpha*`` exceeds ``limit`` at the collocation points of ``sol``."""
    s = np.asarray(sol.s_collocation, dtype=float)
    if s.size == 0 or not np.all(np.isfinite(sol.x)):
        return []
    table = sol.sample(s)
    spans: list[SlideSpan] = []
    for c in CORNERS:
        alpha, fz = np.asarray(table[f"alpha_{c}"]), np.asarray(table[f"fz_{c}"])
        positive, negative = peak_slip_angles(model.car.tyres[c], fz)
        ratio = np.abs(alpha) / np.where(alpha >= 0.0, positive, negative)
        over = ratio > limit
        # runs of consecutive collocation points over the limit
        edges = np.flatnonzero(np.diff(np.r_[0, over.astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2]):
            spans.append(SlideSpan(c, float(s[start]), float(s[stop - 1]), float(ratio[start:stop].max())))
    return sorted(spans, key=lambda span: (span.s_start, span.corner))


#: steering reversals (m) either side of a slide that count toward sawing, and the smallest swing (rad)
SAW_WINDOW = 30.0
SAW_SWING = 0.05


def saws(sol: Any, span: SlideSpan) -> bool:
    """Whether the steering saws from side to side around ``span``: at least two reversals of the steer angle,
    each after a swing of at least ``SAW_SWING``, within ``SAW_WINDOW`` metres of it.

    This is the spurious optimum's own mark (the module docstring: the steering swung by 0.17-0.40 rad
    every 20 m). A front tyre can also run past its peak slip angle in a real optimum without it: a
    left-side tyre of the paper's asymmetric car, loaded past its tabulated range in a right-hand
    corner, saturates while the steer changes smoothly (Austin: 2.7x with one steer peak per corner).
    """
    s = np.asarray(sol.s_collocation, dtype=float)
    near = (s >= span.s_start - SAW_WINDOW) & (s <= span.s_end + SAW_WINDOW)
    delta = np.asarray(sol.sample(s[near], outputs=False)["delta"], dtype=float)
    reversals, direction, anchor = 0, 0.0, delta[0] if delta.size else 0.0
    for value in delta[1:]:
        change = value - anchor
        if abs(change) >= SAW_SWING:
            if direction and np.sign(change) != direction:
                reversals += 1
            direction, anchor = float(np.sign(change)), value
        elif direction and np.sign(change) == direction:
            anchor = value  # still moving the same way: follow the extreme
    return reversals >= 2


def describe(spans: list[SlideSpan], limit: float, most: int = 4) -> str:
    """One line for the CLI and ``summary.json``."""
    listed = "; ".join(span.describe() for span in spans[:most])
    more = f"; and {len(spans) - most} more" if len(spans) > most else ""
    return f"tyres slide beyond {limit:g}x their peak slip angle: {listed}{more}"
