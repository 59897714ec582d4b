"""Solver settings derived from the track (``auto``): the graded mesh, the guess's stations, what is printed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from racesim.lap import track_defaults as td
from racesim.lap.options import SolverOptions, solver_options
from tests.model.test_car_on_track import ring


@pytest.mark.parametrize(("radius", "length"), [(16.0, 8.0), (30.0, 15.0), (300.0, td.H_MAX)])
def test_a_ring_gets_equal_intervals_of_half_its_radius_within_the_bounds(radius, length):
    surface = ring(radius, 0.0, n=64)
    mesh = td.TrackScales.of(surface).mesh(degree=3)
    L = 2 * math.pi * radius
    assert mesh.intervals == math.ceil(L / length - 1e-9)
    np.testing.assert_allclose(mesh.h, L / mesh.intervals, rtol=1e-9)
    assert mesh.breaks[0] == 0.0 and mesh.breaks[-1] == pytest.approx(L, rel=1e-12)


def test_the_guess_step_follows_the_tight_corners_within_its_bounds():
    assert td.TrackScales.of(ring(30.0, 0.0)).qss_step() == pytest.approx(td.STEP_FRACTION * 30.0, rel=1e-6)
    assert td.TrackScales.of(ring(10.0, 0.0)).qss_step() == td.STEP_MIN
    assert td.TrackScales.of(ring(500.0, 0.0)).qss_step() == td.STEP_MAX


def test_auto_settings_are_chosen_and_said_explicit_ones_pass_through():
    surface = ring(40.0, 0.0, n=64)
    chosen = td.choose(surface, intervals=None, degree=3, coarse=None, qss_step=None)
    assert chosen.mesh is not None and chosen.mesh.intervals == math.ceil(2 * math.pi * 40.0 / 20.0)
    assert chosen.continuation == [] and chosen.qss_step == pytest.approx(20.0)
    assert (
        "intervals" in chosen.note and "no continuation" in chosen.note and "guess stations every 20.0 m" in chosen.note
    )
    explicit = td.choose(surface, intervals=80, degree=3, coarse=(20, 40), qss_step=7.0)
    assert explicit.mesh is None and explicit.continuation is None and explicit.qss_step == 7.0
    assert explicit.note == ""


def test_the_solver_section_reads_auto_and_numbers():
    opts = solver_options({"intervals": "auto", "qss_step": "auto", "coarse_intervals": "auto"}, "s.yaml", "solver")
    assert opts == SolverOptions()
    assert opts.intervals is None and opts.qss_step is None and opts.coarse_intervals is None
    opts = solver_options({"intervals": 90, "qss_step": 12, "coarse_intervals": [30, 60]}, "s.yaml", "solver")
    assert (opts.intervals, opts.qss_step, opts.coarse_intervals) == (90, 12.0, (30, 60))
