"""Run outputs: ``trajectory.csv`` (rows of the run plus the 3D position) and ``summary.json``, atomic."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from racesim.io.atomic import atomic_write_text
from racesim.io.csvio import format_csv


def trajectory_table(result: Any, surface: Any) -> tuple[list[str], np.ndarray]:
    """Columns and data: the recorded rows with ``distance`` (= s) and ``x, y, z`` (inertial, z down, m)."""
    cols = list(result.columns)
    data = result.data
    if len(data):
        pos = surface.position(data[:, cols.index("s")], data[:, cols.index("n")])
    else:
        pos = np.zeros((0, 3))
    header = [*cols, "distance", "x", "y", "z"]
    return header, np.column_stack([data, data[:, cols.index("s")], pos]) if len(data) else np.zeros((0, len(header)))


def summary(result: Any, **extra: Any) -> dict[str, Any]:
    return {
        "complete": result.complete,
        "stop_reason": result.stop_reason,
        "lap_time_s": result.lap_times,
        "events": [e.to_mapping() for e in result.events],
        "simulated_time_s": result.sim_time,
        "wall_s": result.wall_s,
        "real_time_factor": result.real_time_factor,
        **extra,
    }


def write_run(out: Path, result: Any, surface: Any, **extra: Any) -> dict[str, Any]:
    """Write ``summary.json`` and ``trajectory.csv`` into ``out``; returns the summary.

    Order (each file atomic): ``summary.json`` saying ``"complete": false`` first, then
    ``trajectory.csv``, then (for a complete run only) the final ``summary.json``. So whenever a
    process dies or is stopped part-way, a ``trajectory.csv`` never stands without a summary that
    marks it incomplete, and ``"complete": true`` only appears once the trajectory is on disk.
    """
    header, data = trajectory_table(result, surface)
    comments = ["racesim forward simulation; SI units; x, y, z inertial with z down; fz negative in contact"]
    if not result.complete:
        comments.append("INCOMPLETE: the run was interrupted")
    units = {**getattr(result, "units", {}), "distance": "m", "x": "m", "y": "m", "z": "m"}
    comments.append("units: " + ", ".join(f"{name} [{units[name]}]" for name in header if name in units))
    summ = summary(result, **extra)
    pending = summ if not result.complete else {**summ, "complete": False, "stop_reason": "writing"}
    atomic_write_text(Path(out) / "summary.json", json.dumps(pending, indent=2) + "\n")
    atomic_write_text(Path(out) / "trajectory.csv", format_csv(header, data, comments))
    if result.complete:
        atomic_write_text(Path(out) / "summary.json", json.dumps(summ, indent=2) + "\n")
    return summ
