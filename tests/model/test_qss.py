"""Quasi-steady-state solver: steady limits that must come out of the full model."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from racesim.car import load_car
from racesim.model import CarOnTrack
from racesim.qss.envelope import SteadyStates
from racesim.qss.profile import solve_qss
from tests.model.test_car_on_track import ring

CAR = Path(__file__).resolve().parents[2] / "cars" / "nascar_cup.yaml"


@pytest.fixture(scope="module")
def car():
    return load_car(CAR)


def test_top_speed_is_where_power_meets_drag(car):
    """On an (almost) straight level road the steady top speed solves P_max = F_drag(v) v."""
    model = CarOnTrack(car, ring(50_000.0, 0.0, n=16))
    ss = SteadyStates(model, np.array([100.0]))
    apex = ss.apex_speed()
    assert apex["success"]
    v = apex["speed"][0]
    w = apex["w"][:, 0]
    x = np.zeros(len(model.states))
    x[model.states.index["u"]] = v
    for k, name in enumerate(["v", "chi", "omega_z", "delta", "kappa_fr", "kappa_fl", "kappa_rr", "kappa_rl"]):
        x[model.states.index[name]] = w[k]
    out = dict(
        zip(
            model.output_names,
            np.array(model.outputs_fn(x, w[8:], np.zeros(5), *np.split(ss.q[:, 0], 2), model.parameters)).ravel(),
        )
    )
    p_max = car.powertrain.params.p_max
    assert out["engine_power"] == pytest.approx(p_max, rel=1e-4)
    assert p_max / v == pytest.approx(out["drag"], rel=5e-3)
    assert 80.0 < v < 110.0


def test_banked_ring_profile_is_steady_and_above_neutral_speed(car):
    """On a constant banked ring the QSS speed is constant, the apex limit everywhere, above sqrt(g R tan b)."""
    R, beta = 250.0, math.radians(24.0)
    model = CarOnTrack(car, ring(R, beta, n=32))
    res = solve_qss(model, step=2 * math.pi * R / 24)
    assert res.converged
    assert np.ptp(res.speed) < 1e-3 * res.speed.mean()
    assert res.speed == pytest.approx(res.apex_speed, rel=1e-6)
    neutral = math.sqrt(car.chassis.g * R * math.tan(beta))
    assert res.speed.mean() > 1.2 * neutral
    # lap time is the path integral of 1 / s_dot (s_dot = u cos(chi) - v sin(chi) on the centre line)
    assert res.lap_time_s == pytest.approx(2 * math.pi * R / res.speed.mean(), rel=2e-2)


def test_two_process_passes_give_the_sequential_profile(car, monkeypatch):
    """The backward pass in a forked process returns exactly what the same pass gives in-process."""
    from racesim.qss.profile import fork_context
    from racesim.track import load_track

    if fork_context() is None:
        pytest.skip("this process cannot fork a helper (platform, daemon, threads or one CPU)")
    surface = load_track(Path(__file__).resolve().parents[2] / "tracks" / "darlington.yaml").surface("flat")
    model = CarOnTrack(car, surface)
    calls = {"n": 0}  # station solves in this process (the child's own count stays in the child)
    solve_station = SteadyStates.solve_station

    def counted(self, *args, **kwargs):
        calls["n"] += 1
        return solve_station(self, *args, **kwargs)

    monkeypatch.setattr(SteadyStates, "solve_station", counted)
    both = solve_qss(model, step=70.0, parallel=True)
    here_with_child, calls["n"] = calls["n"], 0
    one = solve_qss(model, step=70.0, parallel=False)
    assert here_with_child < calls["n"] - 10  # the backward pass really ran in the child
    # both passes shape the profile: it leaves the apex limit under braking and under power
    assert (both.speed < both.apex_speed - 0.5).sum() > 4
    assert both.ax.min() < -5.0 and both.ax.max() > 0.5
    np.testing.assert_array_equal(both.speed, one.speed)
    np.testing.assert_array_equal(both.ax, one.ax)
    assert both.lap_time_s == one.lap_time_s
    assert both.failed_stations == one.failed_stations


def _clearance(model, ss, w, speed):
    """The splitter clearance row of the lap problem (m above its limit) at the station-0 state ``w``."""
    x = np.zeros(len(model.states))
    x[model.states.index["u"]] = speed
    for k, name in enumerate(["v", "chi", "omega_z", "delta", "kappa_fr", "kappa_fl", "kappa_rr", "kappa_rl"]):
        x[model.states.index[name]] = w[k]
    g = np.array(model.path_fn(x, w[8:], np.zeros(5), ss.q[:, 0], model.parameters)).ravel()
    return g[model.path_names.index("splitter_clearance")]


def test_hardest_braking_keeps_the_splitter_off_the_road(car, monkeypatch):
    """The largest steady deceleration at 55 m/s respects every path constraint of the lap problem but the
    track edges, the splitter clearance included: a guess that brakes harder than the splitter allows
    started road-course solves hundreds of iterations from a feasible point (Norisring, Melbourne)."""
    import racesim.qss.envelope as envelope

    model = CarOnTrack(car, ring(50_000.0, 0.0, n=16))
    assert "splitter_clearance" in envelope.station_constraints(model.path_names)
    assert not [k for k in envelope.station_constraints(model.path_names) if k.startswith("track_")]
    ss = SteadyStates(model, np.array([100.0]))
    # the apex solves impose the powertrain's rows only (APEX_CONSTRAINTS), the clearance is left free
    imposed = envelope.station_constraints(model.path_names)
    assert [k for k, free in zip(imposed, ss.apex_free) if free] == ["splitter_clearance"]
    braking = ss.solve_station(0, speed=55.0, maximise=False)
    assert braking["success"] and braking["y"] < -9.0
    assert _clearance(model, ss, braking["w"], 55.0) >= -1e-6
    # the control: without the row, the same solve pitches the splitter through its limit
    keep = envelope.station_constraints
    monkeypatch.setattr(envelope, "station_constraints", lambda names: [k for k in keep(names) if "splitter" not in k])
    free = SteadyStates(model, np.array([100.0]))
    harder = free.solve_station(0, speed=55.0, maximise=False)
    assert harder["success"] and harder["y"] < braking["y"]
    assert _clearance(model, free, harder["w"], 55.0) < -1e-3


def test_braking_from_top_speed_holds_the_clearance_all_the_way_down(car):
    """The braking envelope at falling speeds on a straight, as the backward pass asks for it: every state
    holds the splitter clearance (none solved without it). A strict solve that fails from one start is
    tried from the others, the neighbour's strict state and a relaxed state among them: on Shanghai's back
    straight the solve under the clearance failed from the kinematic guess at 60-70 m/s, and every
    station after the first relaxed one was relaxed too (-14 to -20 m/s^2, the splitter through its limit),
    which stalled the lap problem's cold start there."""
    from racesim.qss.profile import _Envelope

    model = CarOnTrack(car, ring(50_000.0, 0.0, n=16))
    ss = SteadyStates(model, np.array([100.0]))
    env = _Envelope(ss, ss.apex_speed())
    for speed in (90.0, 80.0, 75.0, 70.0, 65.0, 60.0, 55.0):
        decel, w = env(0, speed, False)
        assert 0 not in ss.relaxed, speed
        assert -11.0 < decel < -9.0, speed
        assert _clearance(model, ss, w, speed) >= -1e-6, speed
