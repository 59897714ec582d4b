"""The paper's Figure 7 effect: on the curved surface the optimal line uses the extra camber at the
outside of Turns 1-2, while the flat-surface line keeps to the inside (the maximum-radius line).

On the synthetic Darlington the lateral slope grows toward the outside by 10 degrees in Turn 2
(600-800 m) and Turn 4 (1600-1800 m), about the centre-line bank (the flat road is the mean plane:
the inside half of the curved road is flatter, the outside half steeper). A coarse (40-interval)
optimal lap on each surface is enough to see the line move: through Turns 1-2 (200-820 m) the curved
line runs further outside (n larger: right of the centre line) than the flat one, which stays on the
inside (n < 0). (At 150 intervals, `make demo`, the means are -2.1 m curved and -5.0 m flat over the
turn, -2.8 m and -3.8 m in the cambered Turn 2; a 40-interval mesh is too coarse for Turn 2 alone.)
"""

from __future__ import annotations

from pathlib import Path

import attrs
import numpy as np
import pytest

from racesim.lap.options import SolverOptions
from racesim.lap.solve import solve_scenario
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


def test_curved_surface_draws_the_line_outside_in_turns_1_2(lines):
    curved, flat = _mean_n(lines["curved"], 200, 820), _mean_n(lines["flat"], 200, 820)
    assert flat < -2.0  # the flat line keeps to the inside of Turns 1-2
    assert curved > flat + 0.5  # the curved one is drawn outward
