"""Issue [C]'s last acceptance: the lap on the fitted track is within 0.1 % of the lap on the generating track.

The synthetic Darlington survey (conftest: 1 m boundaries, 2 cm noise, 1 % outliers 1 m off) is fitted
at a 2 m step with the default options; the curved-surface minimum-lap-time problem of
``scenarios/darlington.yaml`` is solved on both tracks with identical solver settings (40 intervals
of degree 3, the quasi-steady guess at 50 m stations). The lap NLP has local optima a few tenths
of a percent apart at this mesh, so each track is also warm-started from the other's best solution,
back and forth, and the best converged laps are compared (:mod:`racesim.fitting.lapcheck`).
"""

from __future__ import annotations

from pathlib import Path

from racesim.fitting.lapcheck import compare_laps
from racesim.lap.options import SolverOptions
from racesim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def test_lap_on_fitted_track_within_0p1_percent(darlington_fit, tmp_path):
    _, rep, fitted = darlington_fit
    assert rep["ipopt"]["success"]
    opts = SolverOptions(intervals=40, degree=3, qss_step=50.0, output_step=5.0)
    res = compare_laps(load_scenario(ROOT / "scenarios" / "darlington.yaml"), fitted, tmp_path, opts)
    laps = res["laps"]
    assert laps["truth"][0][1] and laps["fitted"][0][1], laps  # both solves from the quasi-steady guess converge
    assert 20.0 < res["truth_s"] < 40.0  # a Cup car's Darlington lap (paper Table 1: 29.8-30.6 s)
    assert abs(res["gap"]) < 1e-3, f"fitted {res['fitted_s']:.4f} s vs generating {res['truth_s']:.4f} s: {laps}"
