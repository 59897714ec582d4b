"""Set-up sweeps: hundreds of minimum-lap-time solves over car parameters, on Dask distributed.

Each point changes car parameters by path (``car.suspension.k_rl``), re-uses the NLP built for
the nominal car with the new parameter vector, and warm-starts from the nominal solution. Results
stream into ``parts/`` (one file per point) and merge into ``results.parquet``; an interrupted
sweep resumes where it stopped. See :mod:`racesim.sweep.config` for the file format,
:mod:`racesim.sweep.runner` for the Dask side and :mod:`racesim.sweep.worker` for the worker cache.
"""

from __future__ import annotations

from racesim.sweep.config import SWEEP_KEYS, SweepConfig, load_sweep, sweep_section
from racesim.sweep.spec import Dimension, parse_set, parse_values, point_id, points

__all__ = [
    "SWEEP_KEYS",
    "Dimension",
    "SweepConfig",
    "load_sweep",
    "parse_set",
    "parse_values",
    "point_id",
    "points",
    "sweep_section",
]
