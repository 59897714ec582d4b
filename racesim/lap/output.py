"""The lap solve's result files: the solution sampled on a uniform ``s`` grid with every model output
and the 3D position (``solution.csv``, written atomically).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from racesim.io.atomic import atomic_write_text
from racesim.io.csvio import format_csv
from racesim.model import CarOnTrack


def solution_table(model: CarOnTrack, sol: Any, step: float) -> dict[str, np.ndarray]:
    """States, controls, loads and every model output on a uniform s grid, plus the 3D position."""
    L = model.surface.length
    n_rows = max(int(np.ceil(L / step)), 8)
    s = np.linspace(0.0, L, n_rows, endpoint=False)
    sampled = sol.sample(s)
    table = {"s": s}
    for k, v in sampled.items():
        if k != "s":
            table[k] = np.asarray(v, dtype=float)
    pos = model.surface.position(s, table["n"])
    table["x"], table["y"], table["z"] = pos[:, 0], pos[:, 1], pos[:, 2]
    return table


def write_table(path: Path, table: dict[str, np.ndarray], comments: list[str]) -> None:
    header = list(table)
    data = np.column_stack([table[k] for k in header])
    atomic_write_text(path, format_csv(header, data, comments))
