"""The scenario's ``solver:`` section: bad values are ConfigErrors that name the key."""

from __future__ import annotations

from pathlib import Path

import pytest

from racesim.core.errors import ConfigError
from racesim.lap.options import SolverOptions, solver_options
from racesim.lap.solve import make_backend

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    ("data", "key"),
    [
        ({"jit": "yes"}, "solver.jit"),
        ({"refine": 1}, "solver.refine"),
        ({"refine_passes": 0}, "solver.refine_passes"),
        ({"coarse_intervals": -1}, "solver.coarse_intervals"),
        ({"coarse_intervals": 2}, "solver.coarse_intervals"),
        ({"coarse_intervals": 60.5}, "solver.coarse_intervals"),
        ({"coarse_intervals": [120, 60]}, "solver.coarse_intervals"),  # not increasing
        ({"coarse_intervals": [60, 60]}, "solver.coarse_intervals"),
        ({"coarse_intervals": [0, 60]}, "solver.coarse_intervals"),
        ({"coarse_intervals": [60, True]}, "solver.coarse_intervals"),
        ({"coarse_intervals": "60"}, "solver.coarse_intervals"),
        ({"coarse_intervals": {60: 1}}, "solver.coarse_intervals"),  # a mapping's keys are no levels
        ({"max_iter": 10**400}, "solver.max_iter"),  # too large for a float: no OverflowError escapes
        ({"ipopt": {"tol": 10**400}}, "solver.ipopt.tol"),
        ({"regularisation": {"kappa_rate": -1.0}}, "solver.regularisation.kappa_rate"),
        ({"slide_limit": 0.5}, "solver.slide_limit"),  # below 1 would flag tyres short of their peak
        ({"slide_limit": -1}, "solver.slide_limit"),
        ({"slide_limit": True}, "solver.slide_limit"),
        ({"slide_limit": "2"}, "solver.slide_limit"),
        ({"slide_limit": float("inf")}, "solver.slide_limit"),
        ({"slide_retry": "yes"}, "solver.slide_retry"),
    ],
)
def test_bad_solver_values_name_their_key(data, key):
    with pytest.raises(ConfigError) as err:
        solver_options(data, "scenario.yaml", "solver")
    assert err.value.key == key


def test_refinement_and_jit_options_reach_the_backend():
    from racesim.scenario import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    model = sc.model("flat")
    opts = solver_options({"intervals": 8, "refine": True, "refine_passes": 3, "mesh_tolerance": 1e-4, "jit": True},
                          "scenario.yaml", "solver")  # fmt: skip
    assert isinstance(opts, SolverOptions)
    backend = make_backend(model, opts, progress=lambda line: None)
    assert backend.jit is True
    assert backend.refinement.max_passes == 3 and backend.refinement.tol == 1e-4
    assert make_backend(model, SolverOptions(intervals=8), progress=lambda line: None).jit is False  # 24 points
    assert SolverOptions().coarse_intervals is None  # auto: no continuation (racesim.lap.track_defaults)
    assert backend.continuation_meshes() == []
    for value, levels in ((0, ()), (40, (40,)), ([40, 80], (40, 80))):
        opts = solver_options({"intervals": 100, "coarse_intervals": value}, "s.yaml", "solver")
        backend = make_backend(model, opts, progress=lambda line: None)
        assert backend.coarse_intervals == levels
        assert [m.intervals for m in backend.continuation_meshes()] == list(levels)


@pytest.mark.parametrize("value", [[60.5], [60, 30], [True], "60", [0, 60], {60: 1}, b"<x"])  # None is auto
def test_continuation_levels_in_python_are_checked_too(value):
    with pytest.raises(ValueError, match="coarse_intervals"):
        SolverOptions(coarse_intervals=value)


def test_continuation_levels_are_an_increasing_tuple():
    assert SolverOptions(coarse_intervals=0).coarse_intervals == ()
    assert SolverOptions(coarse_intervals=[]).coarse_intervals == ()
    assert SolverOptions(coarse_intervals=40).coarse_intervals == (40,)
    assert SolverOptions(coarse_intervals=[40, 80]).coarse_intervals == (40, 80)


@pytest.mark.parametrize("value", [0.5, -1.0, float("inf"), float("nan")])
def test_slide_limit_in_python_is_checked_too(value):
    with pytest.raises(ValueError, match="slide_limit"):
        SolverOptions(slide_limit=value)
    assert SolverOptions(slide_limit=0).slide_limit == 0.0 and SolverOptions().slide_limit == 2.0
