"""A collocation mesh on the lap ``[0, L]`` and the Radau transcription strategy.

Symbols
-------
==========  ===============================================================
``s_k``     interval break points, ``0 = s_0 < ... < s_K = L`` (m)
``h_k``     interval length ``s_{k+1} - s_k`` (m)
``N_k``     LGR degree of interval ``k`` (collocation points per interval)
==========  ===============================================================

State nodes: the ``N_k`` collocation points of every interval plus the lap end ``s = L``
(``sum N_k + 1`` nodes; interval ``k`` uses its own points and the first node of ``k + 1``).
Controls and algebraic variables live at the collocation points only (``sum N_k`` points).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import attrs
import numpy as np

from racesim.ocp import lgr


def _as_breaks(value: object) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 1 or len(arr) < 2 or np.any(np.diff(arr) <= 0.0):
        raise ValueError("mesh break points must be a strictly increasing 1-D array of length >= 2")
    arr.setflags(write=False)
    return arr


def _as_degrees(value: object) -> np.ndarray:
    arr = np.asarray(value, dtype=int)
    if arr.ndim != 1 or np.any(arr < 1):
        raise ValueError("mesh degrees must be a 1-D array of integers >= 1")
    arr.setflags(write=False)
    return arr


@attrs.frozen(eq=False)
class Mesh:
    """Break points (m) and the LGR degree of each interval."""

    breaks: np.ndarray = attrs.field(converter=_as_breaks)
    degrees: np.ndarray = attrs.field(converter=_as_degrees)

    def __attrs_post_init__(self) -> None:
        if len(self.degrees) != len(self.breaks) - 1:
            raise ValueError("need one degree per mesh interval")

    @classmethod
    def uniform(cls, length: float, intervals: int, degree: int = 3) -> Mesh:
        return cls(np.linspace(0.0, length, intervals + 1), np.full(intervals, degree))

    @property
    def intervals(self) -> int:
        return len(self.degrees)

    @property
    def length(self) -> float:
        return float(self.breaks[-1] - self.breaks[0])

    @property
    def h(self) -> np.ndarray:
        """Interval lengths (m)."""
        return np.diff(self.breaks)

    @property
    def offsets(self) -> np.ndarray:
        """Index of each interval's first collocation point (length K + 1; last = total points)."""
        return np.concatenate([[0], np.cumsum(self.degrees)])

    @property
    def n_collocation(self) -> int:
        return int(self.degrees.sum())

    @property
    def n_nodes(self) -> int:
        return self.n_collocation + 1

    def collocation_points(self) -> np.ndarray:
        """s (m) of every collocation point, ascending."""
        out = [self.breaks[k] + 0.5 * h * (lgr.points(N) + 1.0) for k, (h, N) in enumerate(zip(self.h, self.degrees))]
        return np.concatenate(out)

    def state_nodes(self) -> np.ndarray:
        """s (m) of every state node: the collocation points and the lap end."""
        return np.append(self.collocation_points(), self.breaks[-1])

    def same_as(self, other: Mesh) -> bool:
        return (
            len(self.breaks) == len(other.breaks)
            and np.array_equal(self.degrees, other.degrees)
            and np.allclose(self.breaks, other.breaks, rtol=0.0, atol=1e-12 * max(1.0, self.length))
        )

    def locate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Interval index and reference coordinate ``tau`` in [-1, 1] of each ``s`` (clipped to the lap)."""
        s = np.clip(np.asarray(s, dtype=float), self.breaks[0], self.breaks[-1])
        k = np.clip(np.searchsorted(self.breaks, s, side="right") - 1, 0, self.intervals - 1)
        tau = 2.0 * (s - self.breaks[k]) / self.h[k] - 1.0
        return k, tau

    def doubled(self) -> Mesh:
        """Every interval split in two halves, degrees kept."""
        mid = 0.5 * (self.breaks[:-1] + self.breaks[1:])
        breaks = np.sort(np.concatenate([self.breaks, mid]))
        return Mesh(breaks, np.repeat(self.degrees, 2))


@attrs.frozen
class Radau:
    """Legendre-Gauss-Radau collocation: ``degree`` points per interval on ``intervals`` intervals.

    ``breaks`` (optional, m, from 0 to L) gives a non-uniform mesh instead of ``intervals`` equal ones.
    """

    degree: int = 3
    intervals: int = 100
    breaks: tuple[float, ...] | None = None

    def mesh(self, length: float) -> Mesh:
        if self.breaks is not None:
            b = np.asarray(self.breaks, dtype=float)
            return Mesh(b, np.full(len(b) - 1, self.degree))
        return Mesh.uniform(length, self.intervals, self.degree)


def continuation_levels(value: int | Sequence[int]) -> tuple[int, ...]:
    """``coarse_intervals`` as an increasing tuple of interval counts (0 or empty: no continuation)."""
    if isinstance(value, (int, np.integer)):
        levels: tuple = (value,)
    elif isinstance(value, (list, tuple, np.ndarray)):  # not any iterable: a dict's keys or bytes are no levels
        levels = tuple(value)
    else:
        raise ValueError(f"coarse_intervals must be a whole number or a list of them, not {value!r}")
    if levels == (0,):
        return ()
    whole = all(isinstance(n, (int, np.integer)) and not isinstance(n, bool) for n in levels)
    if not whole or any(n < 1 for n in levels) or any(b <= a for a, b in itertools.pairwise(levels)):
        raise ValueError(f"coarse_intervals must be 0 or increasing whole numbers of intervals >= 1, not {value!r}")
    return tuple(int(n) for n in levels)
