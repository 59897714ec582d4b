"""The quasi-steady initial guess on road courses: plausible station solves, a racing line, the rates."""

from __future__ import annotations

import math

import numpy as np
import pytest

from racesim.lap.guess import rates_along
from racesim.qss.profile import PLAUSIBLE_TOL, _Envelope, _interpolate_failed
from racesim.qss.racing_line import minimum_curvature_line
from tests.model.test_car_on_track import ring


class _Stations:
    """A stand-in for SteadyStates whose station solves answer from a script, per call."""

    #: no station rows beyond the powertrain's: one tier of solves (see test_qss for the two tiers)
    apex_free = np.zeros(1, dtype=bool)

    def __init__(self, answers):
        self.answers = list(answers)
        self.calls = []
        self.relaxed = set()

    def solve_station(self, i, *, speed, maximise, guess=None, relax=None):
        self.calls.append(guess)
        y, ok = self.answers.pop(0)
        return {"w": np.full(3, float(len(self.calls))), "y": y, "success": ok}


def _envelope(answers, u_max=20.0):
    apex = {"w": np.zeros((3, 4)), "speed": np.full(4, u_max)}
    ss = _Stations(answers)
    return _Envelope(ss, apex), ss


def test_a_negative_largest_acceleration_below_the_apex_speed_is_rejected():
    """Below the apex speed a steady state with a_x = 0 exists, so a_max < 0 is a spurious optimum."""
    env, ss = _envelope([(-10.0, True), (2.5, True)])
    a, w = env(1, 15.0, maximise=True)
    assert a == 2.5 and len(ss.calls) == 2 and not env.failed
    # the next station starts from the state just accepted
    env.ss.answers = [(1.0, True)]
    env(2, 15.0, maximise=True)
    np.testing.assert_array_equal(ss.calls[-1], w)


def test_a_positive_largest_deceleration_below_the_apex_speed_is_rejected():
    env, ss = _envelope([(0.5, True), (-8.0, True)])
    a, _ = env(1, 15.0, maximise=False)
    assert a == -8.0 and len(ss.calls) == 2


def test_a_station_with_no_plausible_answer_holds_the_speed_and_is_named():
    env, ss = _envelope([(-10.0, True), (-3.0, False)])  # no state of this pass yet: two starts
    a, w = env(3, 15.0, maximise=True)
    assert a == 0.0 and env.failed == {3} and len(ss.calls) == 2
    np.testing.assert_array_equal(w, np.zeros(3))  # the apex state, not the spurious one


def test_solver_tolerance_is_not_a_failure():
    env, _ = _envelope([(-0.5 * PLAUSIBLE_TOL, True)])
    assert env(0, 10.0, maximise=True)[0] == pytest.approx(-0.5 * PLAUSIBLE_TOL)


def test_failed_stations_take_their_neighbours_states():
    W = np.arange(12, dtype=float).reshape(2, 6) ** 2
    expected = W.copy()
    expected[:, 2] = 0.5 * (W[:, 1] + W[:, 3])
    expected[:, 5] = 0.5 * (W[:, 4] + W[:, 0])  # periodic: the last station's neighbours are 4 and 0
    _interpolate_failed(W, [2, 5])
    np.testing.assert_allclose(W, expected)


def test_minimum_curvature_line_on_a_ring_runs_along_the_outside_edge():
    """The least-curvature line around a circle is the largest circle inside the track: the outer edge
    (right of an anticlockwise ring) less the margin."""
    surface = ring(60.0, 0.0, n=64)
    s = np.linspace(0.0, surface.length, 120, endpoint=False)
    n = minimum_curvature_line(surface, s, margin=1.3)
    np.testing.assert_allclose(n, 7.5 - 1.3, atol=1e-6)


def test_minimum_curvature_line_keeps_to_the_middle_of_a_track_narrower_than_the_margins():
    surface = ring(60.0, 0.0, n=64)
    s = np.linspace(0.0, surface.length, 40, endpoint=False)
    np.testing.assert_allclose(minimum_curvature_line(surface, s, margin=8.0), 0.0, atol=1e-9)


def test_rates_are_the_time_derivatives_of_the_profile():
    T = 40.0
    t = np.sort(np.random.default_rng(1).uniform(0.0, T, 400))
    t[0] = 0.0
    delta = 0.1 * np.sin(2 * math.pi * t / T)
    kappa = 0.02 * np.cos(4 * math.pi * t / T)
    out = rates_along(t, T, {"delta": delta, "kappa_rr": kappa})
    w = 2 * math.pi / T
    np.testing.assert_allclose(out["delta_rate"], 0.1 * w * np.cos(w * t), atol=2e-4)
    np.testing.assert_allclose(out["delta_acc"], -0.1 * w * w * np.sin(w * t), atol=2e-4)
    np.testing.assert_allclose(out["kappa_rate_rr"], -0.02 * 2 * w * np.sin(2 * w * t), atol=2e-4)
