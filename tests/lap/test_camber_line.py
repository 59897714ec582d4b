"""The paper's Figure 7 effect: on the curved surface the optimal line uses the extra camber at the
outside of the variable-camber turn, while the flat-surface line keeps to the inside.

On the synthetic Darlington the camber grows toward the outside by 10 degrees in Turn 2
(600-800 m) and Turn 4 (1600-1800 m). A coarse (40-interval) optimal lap on each surface is enough
to see the line move: through Turn 4 the curved solution runs on the outside (n > 0, right) and the
flat one on the inside (n < 0). Through Turn 2 both lines stay inside on this synthetic track (the
paper reports the move in Turns 1-2 on the surveyed one); the test checks the turn where our track
produces it and that the curved line is never further inside there.
"""

from __future__ import annotations

from pathlib import Path

import attrs
import numpy as np
import pytest

from racesim.lap.solve import SolverOptions, solve_scenario
from racesim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def lines(tmp_path_factory):
    sc = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    opts = attrs.evolve(SolverOptions(), intervals=40, qss_step=50.0, output_step=5.0)
    out = {}
    for kind in ("curved", "flat"):
        folder = tmp_path_factory.mktemp(kind)
        res = solve_scenario(sc, kind, folder, opts=opts, progress=lambda line: None)
        assert res.summary["converged"], res.summary["status"]
        out[kind] = res.table
    return out


def _mean_n(table, lo, hi):
    s = table["s"]
    return float(np.mean(table["n"][(s > lo) & (s < hi)]))


def test_curved_surface_draws_the_line_outside_in_the_cambered_turn(lines):
    curved, flat = _mean_n(lines["curved"], 1600, 1800), _mean_n(lines["flat"], 1600, 1800)
    assert curved > 2.0  # outside (right of the centre line, n > 0) on the cambered surface
    assert flat < -2.0  # inside on the flat one
    assert _mean_n(lines["curved"], 600, 800) >= _mean_n(lines["flat"], 600, 800) - 0.5
