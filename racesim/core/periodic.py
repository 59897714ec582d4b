"""Derivatives round a closed lap."""

from __future__ import annotations

import numpy as np


def periodic_rate(values: np.ndarray, s: np.ndarray, length: float) -> np.ndarray:
    """``d values / ds`` at the increasing stations ``s`` (m) of a closed lap of ``length`` m, by central
    differences that wrap round the lap (second order on an even grid); zeros for fewer than three stations."""
    values = np.asarray(values, dtype=float)
    s = np.asarray(s, dtype=float)
    if values.size < 3:
        return np.zeros(values.size)
    ahead, behind = np.r_[s[1:], s[0] + length], np.r_[s[-1] - length, s[:-1]]
    return (np.roll(values, -1) - np.roll(values, 1)) / (ahead - behind)
