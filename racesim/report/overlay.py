"""Lap-time deltas of measured and simulated laps against a reference run (the paper's Fig. 6 comparison).

``delta(s) = t(s) - t_ref(s)`` with both laps aligned at their first common distance
(:func:`racesim.io.telemetry.delta_trace`); positive: behind the reference.

Symbols
-------
=====  ====  ======================================
s      m     centre-line distance
t      s     time
v      m/s   speed
=====  ====  ======================================
"""

from __future__ import annotations

import attrs
import numpy as np

from racesim.io.telemetry import DeltaTrace, MeasuredLap, delta_trace, lap_from_arrays
from racesim.report.discover import RunData


@attrs.frozen(eq=False)
class Comparison:
    """One lap beside the reference: the lap (as a measured lap) and its delta trace."""

    label: str
    lap: MeasuredLap
    delta: DeltaTrace


def run_lap(run: RunData) -> MeasuredLap:
    """The run as a lap: distance ``s``, time and speed, cut where ``s`` stops increasing (a spin, a restart)."""
    s = np.asarray(run.table["s"], dtype=float)
    t = np.asarray(run.time(), dtype=float)
    v = np.asarray(run.speed(), dtype=float)
    ok = (np.diff(s) > 0) & (np.diff(t) > 0)
    stop = len(s) if ok.all() else int(np.argmin(ok)) + 1
    lateral = run.table.get("n")
    return lap_from_arrays(
        v[:stop],
        distance=s[:stop],
        time=t[:stop],
        lateral=None if lateral is None else lateral[:stop],
        file=str(run.folder),
    )


def compare(label: str, lap: MeasuredLap, reference: RunData) -> Comparison:
    """``lap`` against ``reference`` (ConfigError when they share fewer than two distances)."""
    ref = run_lap(reference)
    return Comparison(label, lap, delta_trace(lap, ref.distance, t_ref=ref.time))


def comparisons(reference: RunData, others: list[RunData], telemetry: MeasuredLap | None = None) -> list[Comparison]:
    """The telemetry lap (first) and every other run against the reference; runs sharing no distance are skipped."""
    from racesim.core.errors import ConfigError

    out = []
    if telemetry is not None:
        out.append(compare("measured (telemetry)", telemetry, reference))
    for run in others:
        if run is reference:
            continue
        try:
            out.append(compare(run.label, run_lap(run), reference))
        except ConfigError:
            continue
    return out
