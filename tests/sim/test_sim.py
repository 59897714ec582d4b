"""Forward simulation checks that can fail: laps against speed profiles, events, integrator order,
fixed vs variable step, the distance-domain form, replay, actuator constraints, CLI."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from racesim.car import load_car
from racesim.core import registry
from racesim.drivers.base import Driver
from racesim.drivers.open_loop import OpenLoop
from racesim.drivers.path_following import PathFollowing, PathFollowingParams
from racesim.drivers.replay import Replay
from racesim.model import CarOnTrack
from racesim.qss.envelope import SteadyStates
from racesim.sim.options import SimulationOptions
from racesim.sim.output import write_run
from racesim.sim.simulator import Simulator

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "model"))
from test_car_on_track import ring  # noqa: E402

R, BANK = 250.0, math.radians(24.0)


@pytest.fixture(scope="module")
def model():
    return CarOnTrack(load_car(ROOT / "cars" / "nascar_cup.yaml"), ring(R, BANK))


def vm(**kw) -> SimulationOptions:
    return SimulationOptions(jit=False, progress_interval=0.0, **kw)


def profile(L: float) -> tuple[np.ndarray, np.ndarray]:
    s = np.linspace(0, L, 200, endpoint=False)
    return s, 44.0 + 3.0 * np.sin(4 * math.pi * s / L)


@pytest.fixture(scope="module")
def pf_run(model):
    L = model.surface.length
    s, v = profile(L)
    drv = PathFollowing(PathFollowingParams(), speed_profile=(s, v))
    res = Simulator(model, drv, vm(start_speed=float(v[0]), laps=1, max_time=60.0, output_interval=0.0)).run()
    return res, s, v


def test_path_following_lap_matches_speed_profile(pf_run, model):
    """Lap time = closed integral of ds / v(s) (the profile's own lap time) within 1 %, n near 0."""
    res, s, v = pf_run
    L = model.surface.length
    expected = np.trapezoid(1.0 / np.r_[v, v[0]], np.r_[s, L])
    assert res.stop_reason == "laps_complete"
    assert len(res.lap_times) == 1
    assert res.lap_times[0] == pytest.approx(expected, rel=0.01)
    assert np.max(np.abs(res.column("n"))) < 0.2
    u_err = res.column("u") - np.interp(np.mod(res.column("s"), L), np.r_[s, L], np.r_[v, v[0]])
    assert np.max(np.abs(u_err[len(u_err) // 10 :])) < 1.0
    assert res.column("newton_residual").max() < 1e-8
    # power limit held by the pedal map (u (F_rrx + F_rlx) <= P_max), within the tracker's lag
    assert res.column("power").min() > -0.02 * model.car.powertrain.params.p_max


def test_constant_speed_ring_lap_equals_length_over_speed(model):
    v = 46.0
    drv = PathFollowing(PathFollowingParams(speed=v))
    res = Simulator(model, drv, vm(start_speed=v, laps=1, max_time=60.0, step=0.01)).run()
    assert res.lap_times[0] == pytest.approx(model.surface.length / v, rel=0.01)
    assert np.max(np.abs(res.column("n"))) < 0.1


@pytest.fixture(scope="module")
def tight():
    """A tighter banked ring (150 m, 24 deg) and its steady cornering limit (QSS apex speed, m/s): on the
    250 m ring the car is power-limited (apex ~83 m/s) before it runs out of grip, here grip limits it."""
    m = CarOnTrack(load_car(ROOT / "cars" / "nascar_cup.yaml"), ring(150.0, BANK))
    apex = SteadyStates(m, np.array([0.0])).solve_station(0)
    assert apex["success"]
    return m, apex["y"]


def test_too_fast_reference_gives_an_event_not_a_crash(tight):
    """Start below the ring's cornering limit and chase 1.3 x that limit: the car lets go (off track or
    loss of control), past the limit speed, with no solver failure on the way."""
    model, apex = tight
    drv = PathFollowing(PathFollowingParams(speed=1.3 * apex))
    res = Simulator(model, drv, vm(start_speed=0.85 * apex, laps=1, max_time=20.0)).run()
    assert res.stop_reason in ("off_track", "loss_of_control")
    kinds = {e.kind for e in res.events}
    assert kinds & {"off_track", "loss_of_control"}
    assert "solver_failure" not in kinds
    assert res.sim_time < 20.0
    assert res.column("u").max() > 0.97 * apex  # it went over the limit, it did not spin at the start
    assert res.column("newton_residual").max() < 1e-4


def test_start_at_speed_in_a_banked_turn_is_steady(model):
    """A start at 80 m/s on the 250 m ring (below its ~83 m/s limit) begins in steady cornering (trim:
    dv/dt = domega_z/dt = 0, on the line) and holds it: no solver failure, no event, n stays small."""
    v0 = 80.0
    sim = Simulator(model, PathFollowing(PathFollowingParams(speed=v0)), vm(start_speed=v0, laps=0, max_time=2.0))
    x, w = sim.initial_state()
    idx = model.sim_states.index
    assert abs(w[1]) < 1e-6 and abs(w[2]) < 1e-6  # dv/dt, domega_z/dt of the start state
    assert x[idx["delta"]] != 0.0 and abs(math.atan2(x[idx["v"]], v0)) < 0.1
    res = sim.run()
    assert res.stop_reason == "max_time" and not res.events
    assert res.column("newton_residual").max() < 1e-6
    assert np.max(np.abs(res.column("n"))) < 0.5


def test_start_beyond_the_limit_is_a_slide_not_a_solver_failure(model):
    """At 85 m/s (above the 250 m ring's ~83 m/s limit) there is no trim: the car starts sliding, its loads
    move faster than two warm-started Newton iterations follow and the simulator re-runs the chunk with
    more (``escalated``). The run ends in a loss of control, with every load solve converged."""
    sim = Simulator(model, PathFollowing(PathFollowingParams(speed=85.0)), vm(start_speed=85.0, laps=0, max_time=4.0))
    res = sim.run()
    assert sim.escalated
    assert res.stop_reason == "loss_of_control"
    assert "solver_failure" not in {e.kind for e in res.events}
    assert res.column("newton_residual").max() < 1e-4


class Coast(Driver):
    """A user's driver written in plain Python (not compiled): fixed steer, slips held at zero."""

    longitudinal = "slips"

    def targets(self, t, state, outputs):
        return {"steer": -0.012, "kappa_fr": 0.0, "kappa_fl": 0.0, "kappa_rr": 0.0, "kappa_rl": 0.0}


def coast_x0(model) -> np.ndarray:
    x = np.zeros(len(model.sim_states))
    idx = model.sim_states.index
    x[idx["u"]], x[idx["v"]], x[idx["omega_z"]], x[idx["delta"]] = 40.0, 0.3, -0.12, -0.012
    return x


def test_user_subclass_registers_and_rk4_converges_at_fourth_order(model):
    """With the controls identically zero the step is pure RK4: halving h divides the error by ~16."""
    registry.register("drivers", "coast_test", Coast)
    cls = registry.resolve("drivers", "coast_test")
    finals = {}
    for h in (0.02, 0.01, 0.005):
        res = Simulator(model, cls(), vm(step=h, max_time=1.0, laps=0, stop_on=())).run(x0=coast_x0(model))
        assert res.column("delta_acc").max() == 0.0
        finals[h] = res.final_state
    e1 = np.linalg.norm(finals[0.02] - finals[0.005])
    e2 = np.linalg.norm(finals[0.01] - finals[0.005])
    ratio = (e1 - e2) / e2  # (e(h) - e(h/2)) / e(h/2) with e(h) = |x_h - x_ref|, ~ 2^4 - 1 ... 16 - 1
    assert 8.0 < ratio < 25.0


class SteerStep(Coast):
    """Coast with the steer target stepped at 0.5 s: a kink in the controls the actuator makes of it."""

    def targets(self, t, state, outputs):
        return {**super().targets(t, state, outputs), "steer": -0.012 if t < 0.5 else -0.016}


def test_a_kink_in_the_controls_takes_the_stages_iterations_again_not_the_run(model, monkeypatch):
    """One Newton iteration per RK4 stage from loads extrapolated from the last step's (racesim.sim.step):
    the steer step breaks the extrapolation; the stages it leaves above STAGE_RETRY iterate once more, so
    every load solve ends as tight as that, the run is not escalated, and it ends where a run with six
    iterations from the same predictors does. Without the retry the same kink leaves a larger residual."""
    import racesim.sim.step as step

    def run(iterations):
        sim = Simulator(model, SteerStep(), vm(max_time=1.0, laps=0, stop_on=(), newton_iterations=iterations))
        return sim, sim.run(x0=coast_x0(model))

    sim, res = run(1)
    _, tight = run(6)
    assert not sim.escalated
    assert res.column("newton_residual").max() <= step.STAGE_RETRY
    scale = np.maximum(np.abs(tight.final_state), 1e-2)
    assert np.max(np.abs(res.final_state - tight.final_state) / scale) < 1e-8
    limit = step.STAGE_RETRY
    monkeypatch.setattr(step, "STAGE_RETRY", math.inf)
    _, bare = run(1)
    assert bare.column("newton_residual").max() > 10 * limit


def test_the_load_history_carries_over_from_one_compiled_chunk_to_the_next(model):
    """The last step's stage loads ride in the compiled chunk's carry and, between chunks, in the step: ten
    times as many calls of a tenth of the length end on the same state (to rounding)."""
    L = model.surface.length
    s, v = profile(L)
    finals = []
    for chunk in (0.5, 0.05):
        drv = PathFollowing(PathFollowingParams(), speed_profile=(s, v))
        opts = vm(start_speed=float(v[0]), laps=0, max_time=1.0, chunk_time=chunk)
        finals.append(Simulator(model, drv, opts).run().final_state)
    scale = np.maximum(np.abs(finals[0]), 1e-2)
    assert np.max(np.abs(finals[0] - finals[1]) / scale) < 1e-12


def test_fixed_and_variable_step_agree(model):
    rk = Simulator(model, Coast(), vm(step=0.005, max_time=1.0, laps=0, stop_on=())).run(x0=coast_x0(model))
    ida = Simulator(model, Coast(), vm(step=0.05, max_time=1.0, laps=0, method="idas", stop_on=())).run(
        x0=coast_x0(model)
    )
    scale = np.maximum(np.abs(rk.final_state), 1e-2)
    assert np.max(np.abs(rk.final_state - ida.final_state) / scale) < 1e-5


def test_idas_goes_on_where_its_consistent_initialisation_fails():
    """Replaying the optimal curved Darlington lap with IDAS: at t = 2 s (s = 158 m) the step's consistent
    initialisation (``calc_ic``) fails its line search; the step is taken again from the last step's loads,
    which are consistent, and the run goes on (it stopped there with a NaN state before) on the RK4 run's
    track (the whole lap: 29.008551 s against 29.008553 s, ``bench/bench_sim.py --idas``)."""
    from racesim.scenario import load_scenario

    root = Path(__file__).resolve().parents[2]
    sc = load_scenario(root / "scenarios" / "darlington.yaml")
    model = sc.model()
    reference = root / "tests" / "sim" / "data" / "darlington_curved_refined.csv"
    runs = {}
    for method in ("idas", "rk4"):
        opts = vm(method=method, max_time=2.5, laps=1, output_interval=0.0)
        runs[method] = Simulator(model, sc.driver("replay", reference=reference), opts).run()
    ida, rk = runs["idas"], runs["rk4"]
    assert ida.stop_reason == "max_time" and np.all(np.isfinite(ida.data))
    assert ida.column("time")[-1] == pytest.approx(2.495)
    assert ida.column("s")[-1] == pytest.approx(rk.column("s")[-1], abs=0.01)


#: Times (s) where the distance-domain residual is compared: the same physical instants for every step,
#: so each one's difference-quotient error scales as h^2 d3x/dt3(t). (The worst row over all rows is the
#: first, t = h, inside the start transient where d3x/dt3 changes fast: that point moves with h and gives
#: a pre-asymptotic ratio, ~3.4 for h = 10 ms -> 5 ms, against 3.99 at fixed times.)
COMPARE_TIMES = np.arange(1, 25) * 0.02


def _distance_residual(model, h: float) -> float:
    res = Simulator(model, Coast(), vm(step=h, max_time=0.5, laps=0, output_interval=0.0, stop_on=())).run(
        x0=coast_x0(model)
    )
    names = model.states.names
    X = np.column_stack([res.column(n) if n != "t" else res.column("time") for n in names])
    s = res.column("s")
    Z = np.column_stack([res.column(f"fz_{c}") for c in ("fr", "fl", "rr", "rl")])
    U = np.column_stack([res.column(n) for n in model.controls.names])
    worst = 0.0
    for k in np.rint(COMPARE_TIMES / h).astype(int):
        assert res.column("time")[k] == pytest.approx(k * h)
        xp = (X[k + 1] - X[k - 1]) / (s[k + 1] - s[k - 1])
        q = model.local_data(np.array([s[k]]))
        r = np.asarray(model.dae_fn(X[k], xp, Z[k], U[k], q, model.parameters)).ravel()
        worst = max(worst, float(np.max(np.abs(r) / model.residual_nominal)))
    return worst


def test_time_and_distance_domain_forms_agree(model):
    """x'(s) by central differences of a time-domain run satisfies the distance-domain residual (dae_fn):
    what is left is the difference quotient's O(h^2) error, so halving h divides it by ~4 (compared at
    the same instants, :data:`COMPARE_TIMES`)."""
    coarse, fine = _distance_residual(model, 0.01), _distance_residual(model, 0.005)
    assert fine < 3e-3
    assert 3.5 < coarse / fine < 4.5


def test_replay_reproduces_a_path_following_lap(pf_run, model, tmp_path):
    res, _, _ = pf_run
    write_run(tmp_path, res, model.surface)
    drv = Replay.from_csv(tmp_path / "trajectory.csv")
    rep = Simulator(model, drv, vm(start_speed=float(res.column("u")[0]), laps=1, max_time=60.0)).run()
    assert rep.stop_reason == "laps_complete"
    assert rep.lap_times[0] == pytest.approx(res.lap_times[0], rel=0.01)
    assert np.max(np.abs(rep.column("n"))) < 0.5


def test_open_loop_braking_holds_brake_balance_and_differential(model):
    """Brake balance (55): the front carries 1 - B_bal of the braking torque; the locked differential
    keeps the rear wheel spins equal to within the differential's compliance."""
    drv = OpenLoop({"time": [0.0, 0.2, 2.0], "steer": [0.0, 0.0, 0.0], "brake": [0.0, 0.4, 0.4]})
    res = Simulator(model, drv, vm(start_speed=45.0, max_time=2.0, laps=0)).run()
    late = res.column("time") > 1.0
    tq = {c: res.column(f"torque_{c}")[late] for c in ("fr", "fl", "rr", "rl")}
    front, rear = tq["fr"] + tq["fl"], tq["rr"] + tq["rl"]
    bb = model.car.powertrain.params.brake_balance
    assert np.all(front < 0) and np.all(rear < 0)
    assert np.mean(front / (front + rear)) == pytest.approx(1 - bb, abs=0.02)
    diff = res.column("differential")[late]
    assert np.max(np.abs(diff)) < 0.05 * np.max(np.abs(rear))
    assert res.column("u")[-1] < 45.0 - 5.0  # it did brake


def _scenario(tmp_path: Path, sim: str) -> Path:
    p = tmp_path / "sc.yaml"
    p.write_text(
        f"schema_version: 1\ncar: {ROOT / 'cars/nascar_cup.yaml'}\ntrack: {ROOT / 'tracks/darlington.yaml'}\n"
        f"surface: flat\nsimulation: {sim}\ndriver: {{model: path_following, speed: 40}}\n"
    )
    return p


def test_cli_writes_summary_and_trajectory(tmp_path):
    sc = _scenario(tmp_path, "{max_time: 1.0, laps: 0, jit: false, start_speed: 40}")
    out = tmp_path / "out"
    r = subprocess.run(
        [sys.executable, "-m", "racesim.cli", "simulate", str(sc), "--out", str(out)], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    summ = json.loads((out / "summary.json").read_text())
    assert summ["complete"] is True and summ["simulated_time_s"] == pytest.approx(1.0, abs=0.01)
    head = next(ln for ln in (out / "trajectory.csv").read_text().splitlines() if not ln.startswith("#")).split(",")
    for col in ("time", "distance", "u", "n", "fz_fr", "fx_rr", "x", "y", "z"):
        assert col in head
    units_line = next(ln for ln in (out / "trajectory.csv").read_text().splitlines() if ln.startswith("# units: "))
    units = dict(item.rstrip("]").split(" [") for item in units_line[len("# units: ") :].split(", "))
    assert (units["time"], units["u"], units["fz_fr"], units["alpha_rl"], units["omega_z"]) == (
        "s",
        "m/s",
        "N",
        "rad",
        "rad/s",
    )


def test_cli_bad_simulation_section_exits_2(tmp_path):
    sc = _scenario(tmp_path, "{method: euler}")
    r = subprocess.run(
        [sys.executable, "-m", "racesim.cli", "simulate", str(sc), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert "simulation.method" in r.stderr


def test_cli_sigterm_writes_partial_trajectory(tmp_path):
    import signal
    import time

    sc = _scenario(tmp_path, "{max_time: 500.0, laps: 0, jit: false, start_speed: 40, progress_interval: 0.5}")
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "racesim.cli", "simulate", str(sc), "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    line = proc.stdout.readline()  # header printed once the model is built
    assert "simulate" in line
    proc.stdout.readline()  # first progress line: stepping
    time.sleep(0.3)
    t0 = time.time()
    proc.send_signal(signal.SIGTERM)
    rc = proc.wait(timeout=30)
    assert time.time() - t0 < 5.0
    assert rc == 130
    summ = json.loads((out / "summary.json").read_text())
    assert summ["complete"] is False
    assert "INCOMPLETE" in (out / "trajectory.csv").read_text().splitlines()[1]


def test_symbolic_and_python_driver_paths_agree(model):
    """The compiled (symbolic) driver and the same driver called from Python give the same run."""

    class PyPF(PathFollowing):
        symbolic = False

    a = Simulator(model, PathFollowing(PathFollowingParams(speed=44.0)), vm(start_speed=44.0, max_time=0.5, laps=0))
    b = Simulator(model, PyPF(PathFollowingParams(speed=44.0)), vm(start_speed=44.0, max_time=0.5, laps=0))
    xa, xb = a.run().final_state, b.run().final_state
    assert np.allclose(xa, xb, rtol=1e-9, atol=1e-9)
