"""Rerun recordings of several runs (solutions and simulations) with an optional telemetry overlay.

Each run is logged as ``/runs/<label>`` with the car pose following the road
(:func:`racesim.lap.record.body_rotations` from ``s, n, chi``) and the series of
:func:`racesim.lap.record.series_of`; a measured lap is logged with
:meth:`racesim.io.recording.Recording.log_telemetry` (speed, lateral, and the delta to the reference).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from racesim.io.telemetry import MeasuredLap
from racesim.lap.record import body_rotations, series_of
from racesim.report.discover import RunData
from racesim.report.overlay import compare

#: Inertial z-down axes to the mesh's z-up plotting frame (as racesim.lap.record.record_runs).
FLIP = np.diag([1.0, -1.0, -1.0])


def record_results(
    path: str | Path,
    surface: Any,
    runs: list[RunData],
    *,
    telemetry: MeasuredLap | None = None,
    reference: RunData | None = None,
    name: str = "racesim",
) -> Path:
    """Write ``path`` (.rrd): the track mesh, every run, and the telemetry lap with its delta to
    ``reference`` (default the first run)."""
    from racesim.io.recording import Recording
    from racesim.surfaces.mesh import track_mesh

    with Recording(path, recording_name=name, world_z_down=False) as rec:
        rec.log_track(track_mesh(surface), colour_by="camber")
        for run in runs:
            _log_run(rec, surface, run)
        if telemetry is not None:
            ref = reference or runs[0]
            rec.log_telemetry("measured", telemetry, compare("measured", telemetry, ref).delta)
    return Path(path)


def _log_run(rec: Any, surface: Any, run: RunData) -> None:
    t = run.table
    R = body_rotations(surface, t["s"], t["n"], t["chi"])
    pos = np.column_stack([t["x"], t["y"], t["z"]]) @ FLIP.T
    rot = np.einsum("ij,tjk->tik", FLIP, R)
    rec.log_run(run.label, t=run.time(), s=t["s"], position=pos, rotation=rot, series=series_of(t))


def _delta_or_none(telemetry: MeasuredLap, reference: RunData) -> Any:
    from racesim.core.errors import ConfigError

    try:
        return compare("measured", telemetry, reference).delta
    except ConfigError:  # e.g. an interrupted simulation that shares no distance with the lap
        return None


def record_simulation(
    path: str | Path,
    folder: Path,
    surface: Any,
    *,
    reference: str | Path | None = None,
    telemetry: MeasuredLap | None = None,
    name: str = "racesim",
) -> Path:
    """``racesim simulate --rrd``: the simulation written to ``folder`` beside its reference solution
    (``solution.csv``, when given) and the telemetry lap (delta to the solution, else to the simulation)."""
    from racesim.report.discover import SOLVE_COLUMNS, _table, load_folder

    sim = load_folder(folder, label="simulation")
    runs = [sim]
    ref = None
    if reference is not None:
        ref = RunData("solve", "solution", Path(reference).parent, {}, _table(Path(reference), SOLVE_COLUMNS))
        runs.insert(0, ref)
    return _record(path, surface, runs, telemetry, ref or sim, name)


def record_solve(
    path: str | Path, surface: Any, runs: list[RunData], telemetry: MeasuredLap, reference: RunData, name: str
) -> Path:
    """``racesim solve --rrd --telemetry``: the solve runs and the telemetry lap with its delta."""
    return _record(path, surface, runs, telemetry, reference, name)


def _record(path: Any, surface: Any, runs: list[RunData], telemetry: Any, reference: RunData, name: str) -> Path:
    from racesim.io.recording import Recording
    from racesim.surfaces.mesh import track_mesh

    if telemetry is None or _delta_or_none(telemetry, reference) is not None:
        return record_results(path, surface, runs, telemetry=telemetry, reference=reference, name=name)
    with Recording(path, recording_name=name, world_z_down=False) as rec:  # telemetry without a delta
        rec.log_track(track_mesh(surface), colour_by="camber")
        for run in runs:
            _log_run(rec, surface, run)
        rec.log_telemetry("measured", telemetry)
    return Path(path)
