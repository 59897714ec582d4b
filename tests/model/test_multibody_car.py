"""The multibody car at rest against the paper's model (Appendix 5 and the fourth equation (A13)/(A14))."""

from __future__ import annotations

from pathlib import Path

import attrs
import casadi as ca
import numpy as np
import pytest
from scipy.optimize import fsolve

from racesim.car import car_from_mapping, load_car
from racesim.chassis import CORNERS
from racesim.core.codegen import compiler_found
from racesim.core.errors import ConfigError
from racesim.core.params import from_mapping
from racesim.io import yamlio
from racesim.model.multibody_car import build
from racesim.multibody.integrate import rk4_step
from racesim.multibody_data import MultibodyCarData

ROOT = Path(__file__).resolve().parents[2]

#: the long road runs (``drive_lap``: the laps and the banked ring) compile their step as ``racesim simulate
#: --model multibody`` does by default (cached by content hash; CasADi's virtual machine without a C compiler):
#: the two laps of the stiffening test took 16 s from an empty cache, the compiles included, against 177 s on
#: the virtual machine. The other runs stay on the virtual machine, so both paths are driven: compiling their
#: smaller steps took longer than running them (the straight: 39 s from an empty cache against 33 s).
JIT = compiler_found()


@pytest.fixture(scope="module")
def car():
    return load_car(ROOT / "cars" / "nascar_cup.yaml")


def _paper_static_loads(car) -> np.ndarray:
    """The paper model's loads at rest with the driver: vertical, roll and pitch balance and (A13)."""
    ch = car.chassis
    M, g = ch.mass, ch.g
    x_cg, y_cg = ch.mass_centre()
    pos = ch.corner_positions()
    xs = np.array([pos[c][0] for c in CORNERS])
    ys = np.array([pos[c][1] for c in CORNERS])

    def equations(F):
        fourth = float(car.suspension.fourth_equation([-f for f in F], ch))
        return [F.sum() - M * g, F @ ys - M * g * y_cg, F @ xs - M * g * x_cg, fourth * 1e6]

    F = fsolve(equations, np.array(ch.corner_masses) * g * M / ch.setup_mass, xtol=1e-12)
    assert np.abs(equations(F)).max() < 1e-6
    return F


def _loads(state) -> np.ndarray:
    return np.array([state["loads"][c] for c in CORNERS])


def test_the_driverless_set_up_stands_on_its_corner_weights_at_its_ride_heights(car) -> None:
    """Appendix 5: without the driver the car rests on M_ij g at the Table A2 ride heights (0.5 %)."""
    state = build(car, driver=False).static_equilibrium()
    assert state["residual"] < 1e-6
    weights = np.array(car.chassis.corner_masses) * car.chassis.g
    np.testing.assert_allclose(_loads(state), weights, rtol=5e-3)
    ch = car.chassis
    assert state["front_ride_height"] == pytest.approx(ch.p5[2], rel=5e-3)
    assert state["rear_ride_height"] == pytest.approx((ch.p3[2] + ch.p4[2]) / 2, rel=5e-3)


def test_with_the_driver_the_loads_approach_the_paper_models_as_the_tyres_stiffen(car) -> None:
    """The paper's rigid car on four springs (its fourth equation) against the multibody car, whose tyres
    add a radial compliance in series with each spring: within 1 % at the Cup tyre's stiffness, closer
    with stiffer tyres."""
    paper = _paper_static_loads(car)
    errors = []
    for stiffness in (3.5e5, 3.5e6):
        data = attrs.evolve(MultibodyCarData(), tyre_vertical_stiffness=stiffness)
        state = build(car, data, driver=True).static_equilibrium()
        errors.append(np.abs(_loads(state) / paper - 1).max())
    assert errors[0] < 1e-2
    assert errors[1] < 0.25 * errors[0]
    # the four loads carry the driver's weight on top of the set-up's
    driverless = np.array(car.chassis.corner_masses) * car.chassis.g
    assert (_loads(state) - driverless).sum() == pytest.approx(car.chassis.driver_mass * car.chassis.g, rel=1e-6)


def test_the_car_settles_from_a_drop_to_its_static_state(car) -> None:
    """Released 20 mm above its rest state, the damped car comes back to it (and loses energy doing so)."""
    mb = build(car, driver=False)
    tree = mb.tree
    rest = mb.static_equilibrium()
    q0 = np.asarray(mb.configuration(rest["z"] - 0.02, rest["roll"], rest["pitch"], list(rest["travel"].values())))
    q0 = q0.ravel()
    nq, nv = tree.nq, tree.nv
    step = rk4_step(tree, lambda x: ca.vertcat(tree.configuration_rate(x[:nq], x[nq:]),
                                               mb.accelerations(x[:nq], x[nq:], ca.DM.zeros(nv))), 5e-4)  # fmt: skip
    traj = np.asarray(step.mapaccum("run", 4000)(np.r_[q0, np.zeros(nv)])).T  # 2 s
    z = traj[:, 2]
    assert z.max() > rest["z"] + 0.005  # it fell and compressed the springs past the rest state
    assert abs(z[-1] - rest["z"]) < 2e-4 and np.abs(traj[-1, nq:]).max() < 0.05


def test_the_shipped_multibody_file_holds_the_defaults_and_a_car_can_name_it(car) -> None:
    path = ROOT / "cars" / "nascar_cup_multibody.yaml"
    data = from_mapping(MultibodyCarData, yamlio.load(path), file=str(path), ignore=("schema_version",))
    assert data == MultibodyCarData()
    named = car_from_mapping({**car.to_mapping(), "multibody": "nascar_cup_multibody.yaml"}, file=str(path))
    assert named.multibody == data and named.parameters() == car.parameters()
    with pytest.raises(ConfigError, match=r"multibody\.wheel_mass"):
        car_from_mapping({**car.to_mapping(), "multibody": {"wheel_mass": -1.0}}, file=str(path))


def _top_speed(car, data) -> tuple[float, float]:
    """Full throttle on a flat straight from 85 m/s for 45 s: the final speed (m/s) and rear ride height (m)."""
    mb = build(car, data)
    from racesim.sim.multibody import straight_line_controls

    step = rk4_step(mb.tree, lambda x: mb.rates(x, straight_line_controls(mb, x, 1.0, 0.0)), 1e-3, n_extra=mb.n_slips)
    x = mb.rolling_state(85.0)  # from the rest posture: a start near top speed slams the car down
    chunk = step.mapaccum("chunk", 1000)
    speeds = []
    for _ in range(45):
        x = np.asarray(chunk(x)[:, -1]).ravel()
        speeds.append(float(mb.chassis_posture(x[: mb.tree.nq], x[mb.tree.nq : mb.tree.nq + mb.tree.nv])["u"]))
    assert np.all(np.isfinite(x)) and abs(x[1]) < 0.5  # on the line
    assert abs(speeds[-1] - speeds[-2]) < 0.05  # settled: under 0.05 m/s per second
    post = mb.chassis_posture(x[: mb.tree.nq], x[mb.tree.nq : mb.tree.nq + mb.tree.nv])
    return speeds[-1], float(post["rear_ride_height"])


def test_at_full_throttle_it_reaches_the_paper_models_top_speed(car) -> None:
    """On a flat straight the drag-limited top speed of the multibody car (dynamic ride heights into the aero
    map, slipping tyres, a compliant locked axle) tends to the paper model's steady top speed as its tyres
    stiffen toward the paper's rigid ones (1 %; 0.46 % measured at 100 times the Cup tyre's stiffness). On
    Cup tyres the car sits lower at the rear under its downforce, where the map gives less drag: faster."""
    from racesim.model import CarOnTrack
    from racesim.qss.envelope import SteadyStates
    from tests.model.test_car_on_track import ring

    paper = SteadyStates(CarOnTrack(car, ring(50_000.0, 0.0, n=16)), np.array([100.0])).apex_speed()["speed"][0]
    stiff, stiff_rear = _top_speed(car, attrs.evolve(MultibodyCarData(), tyre_vertical_stiffness=3.5e7))
    assert stiff == pytest.approx(paper, rel=1e-2)
    cup, cup_rear = _top_speed(car, MultibodyCarData())
    assert cup > stiff and cup_rear < stiff_rear - 5e-3


RING_RADIUS, RING_SPEED = 250.0, 45.0


def _paper_ring_trim(car) -> dict[str, float]:
    """The paper model driven round a flat 250 m ring at 45 m/s until steady (path-following driver)."""
    from racesim.drivers.path_following import PathFollowing, PathFollowingParams
    from racesim.model import CarOnTrack
    from racesim.sim.options import SimulationOptions
    from racesim.sim.simulator import Simulator
    from tests.model.test_car_on_track import ring

    model = CarOnTrack(car, ring(RING_RADIUS, 0.0))
    options = SimulationOptions(jit=False, progress_interval=0.0, start_speed=RING_SPEED, laps=0, max_time=12.0)
    res = Simulator(model, PathFollowing(PathFollowingParams(speed=RING_SPEED)), options).run()
    last = {c: float(res.column(c)[-1]) for c in ("u", "v", "delta", "omega_z", *(f"fz_{k}" for k in CORNERS))}
    assert np.ptp(res.column("delta")[-100:]) < 1e-3 * abs(res.column("delta")[-1])  # steady to 0.1 %
    return {"steer": last["delta"], "sideslip": np.arctan2(last["v"], last["u"]), "omega_z": last["omega_z"],
            **{c: -last[f"fz_{c}"] for c in CORNERS}}  # fmt: skip


def _multibody_ring_trim(car, data) -> dict[str, float]:
    """The multibody car driven round the same circle (centre at y = -R: a left turn) by a steering loop on the
    radius error, its integral, the heading and the yaw rate, and a speed loop; means over the last 4 of 20 s."""
    mb = build(car, data)
    nq, nv = mb.tree.nq, mb.tree.nv
    R, V = RING_RADIUS, RING_SPEED

    def rate(x):
        q, v = x[:nq], x[nq : nq + nv]
        psi, px, py = mb.heading(q)
        radius_error = ca.sqrt(px * px + (py + R) ** 2) - R
        heading_error = ca.atan2(ca.sin(psi - ca.atan2(-px, py + R)), ca.cos(psi - ca.atan2(-px, py + R)))
        u = mb.chassis_posture(q, v)["u"]
        steer = -(0.02 * radius_error + 0.004 * x[-2] + 0.3 * heading_error + 0.05 * (v[5] + V / R))
        pedal = 0.5 * (V - u) + 0.2 * x[-1]
        controls = ca.vertcat(
            steer * mb.params.rack_ratio, ca.fmin(ca.fmax(pedal, 0), 1), ca.fmin(ca.fmax(-pedal, 0), 1)
        )
        return ca.vertcat(mb.rates(x[: nq + nv + mb.n_slips], controls), radius_error, V - u)

    step = rk4_step(mb.tree, rate, 1e-3, n_extra=mb.n_slips + 2)
    chunk = step.mapaccum("chunk", 100)
    x = np.r_[mb.rolling_state(V), 0.0, 0.0]
    knuckle = mb.tree.links[mb.tree.index("knuckle_fr")].q_index.start
    samples = []
    for k in range(200):
        x = np.asarray(chunk(x)[:, -1]).ravel()
        if k >= 160:
            q, v = x[:nq], x[nq : nq + nv]
            post = mb.chassis_posture(q, v)
            loads = mb.tyre_normal_forces(q, v)
            beta = np.arctan2(float(post["v"]) + v[5] * mb.mass_centre[0], float(post["u"]))  # at the mass centre
            samples.append([q[knuckle], beta, v[5], *(float(loads[c]) for c in CORNERS)])
    mean = np.mean(samples, axis=0)
    spins = {c: float(mb.tyre_contacts(x[:nq], x[nq : nq + nv])[c]["spin"]) for c in CORNERS}
    return {"steer": mean[0], "sideslip": mean[1], "omega_z": mean[2], **dict(zip(CORNERS, mean[3:])), "spins": spins}


def _transfers(trim, car) -> tuple[float, float, float]:
    """Front and rear lateral load transfer (N, right minus left) and their roll moment (N m)."""
    front, rear = trim["fr"] - trim["fl"], trim["rr"] - trim["rl"]
    return front, rear, front * car.chassis.w_f + rear * car.chassis.w_r


#: the reduced data of the flat-ring test: tyres ten times stiffer, wheels of almost no inertia, no kinematics
REDUCED = {"tyre_vertical_stiffness": 3.5e6, "wheel_spin_inertia": 0.05, "drivetrain_inertia": 0.0,
           "track_change_front": 0.0, "track_change_rear": 0.0, "camber_gain_front": 0.0, "camber_gain_rear": 0.0}  # fmt: skip


def _rigid_ring_agrees_with_the_paper_model(car) -> tuple[MultibodyCarData, dict]:
    """The multibody car with tyres ten times stiffer, wheels of almost no inertia and no kinematic track
    change or camber gain, and the paper model, round the flat ring: steer, side-slip and the axle load
    transfers within 3 %. Returns that reduced data and the multibody trim."""
    paper = _paper_ring_trim(car)
    rigid = attrs.evolve(MultibodyCarData(), **REDUCED)
    close = _multibody_ring_trim(car, rigid)
    assert close["steer"] == pytest.approx(paper["steer"], rel=3e-2)
    assert close["sideslip"] == pytest.approx(paper["sideslip"], rel=3e-2)
    for ours, theirs in zip(_transfers(close, car), _transfers(paper, car)):
        assert ours == pytest.approx(theirs, rel=3e-2)
    return rigid, close


def test_steady_cornering_agrees_with_the_paper_model_where_their_physics_do(car) -> None:
    """On a flat 250 m ring at 45 m/s (0.83 g): with tyres ten times stiffer, wheels of almost no inertia and no
    kinematic track change or camber gain, the multibody car's steer, side-slip and axle load transfers are the
    paper model's trim within 3 %. Given the Cup wheels' spin inertia, the spinning wheels' gyroscopic moment
    ``sum I Omega |omega_z|`` (the paper neglects wheel inertia) adds roll moment: the transfer moment grows
    by that gyroscopic moment within 15 %."""
    rigid, close = _rigid_ring_agrees_with_the_paper_model(car)
    spinning = _multibody_ring_trim(car, attrs.evolve(rigid, wheel_spin_inertia=2.1))
    gyroscopic = 2.1 * sum(abs(w) for w in spinning["spins"].values()) * abs(spinning["omega_z"])
    extra = _transfers(spinning, car)[2] - _transfers(close, car)[2]
    assert extra == pytest.approx(gyroscopic, rel=0.15)


BANK_SPEED, BANK_ANGLE_DEG = 60.0, 24.0


def _bank():
    import math

    from tests.model.test_car_on_track import ring

    return ring(RING_RADIUS, math.radians(BANK_ANGLE_DEG))


def _paper_on_bank(car, h: float | None = None) -> dict[str, float]:
    """The paper model (Table A2's mass-centre height, or ``h``) round the 250 m ring banked 24 deg at 60 m/s:
    its final outputs (the path-following driver)."""
    from racesim.drivers.path_following import PathFollowing, PathFollowingParams
    from racesim.model import CarOnTrack
    from racesim.sim.options import SimulationOptions
    from racesim.sim.simulator import Simulator

    paper_car = car if h is None else car.replace("chassis.h", h)
    options = SimulationOptions(jit=False, progress_interval=0.0, start_speed=BANK_SPEED, laps=0, max_time=12.0)
    res = Simulator(CarOnTrack(paper_car, _bank()), PathFollowing(PathFollowingParams(speed=BANK_SPEED)), options).run()
    return {c: float(res.column(c)[-1]) for c in ("u", "v", "delta", "omega_z", *(f"fz_{k}" for k in CORNERS))}


def _multibody_on_bank(car, data, omega_z: float) -> tuple[dict[str, float], float, np.ndarray, object]:
    """The multibody car round the same ring: its tyre loads (N, positive), its mass-centre height above the
    road (m), its last state and the car. The lap driver on a constant reference: the centre line at 60 m/s,
    no steer feed-forward; the yaw rate ``omega_z`` is fed forward, the steady state itself is free (the
    line's integral sets the steer)."""
    from racesim.model.multibody_road import SurfaceRoad, tyre_loads
    from racesim.sim.multibody import drive_lap

    surface = _bank()
    mb = build(car, data)
    road = SurfaceRoad(surface)
    n_state = mb.tree.nq + mb.tree.nv + mb.n_slips
    s = np.linspace(0.0, surface.length, 64, endpoint=False)
    reference = {"s": s, "u": np.full_like(s, BANK_SPEED), "n": 0 * s, "chi": 0 * s, "delta": 0 * s,
                 "omega_z": np.full_like(s, omega_z)}  # fmt: skip
    result = drive_lap(mb, surface, reference, max_time=10.0, jit=JIT)
    assert result.stop_reason == "max_time"
    x = result.states[-1]
    assert abs(float(ca.DM(road.under(ca.DM(x[:3]), x[n_state])["n"]))) < 0.1  # on the line
    loads = {c: float(f) for c, f in tyre_loads(mb, road, x[: n_state + 1]).items()}
    _, centre = mb.tree.centre_of_mass(x[: mb.tree.nq])
    below = road.under(centre, x[n_state])
    height = float(ca.dot(below["point"] - centre, below["normal"]))  # the normal points down
    return loads, height, x, mb


def test_on_a_banked_ring_the_road_contact_finds_the_paper_models_steady_corner(car) -> None:
    """The car on the 3D road (each wheel's own ``s``, ``n`` and normal on a Surface): round the 250 m ring
    banked 24 deg (Darlington's turns) at 60 m/s, with the reduced data of the flat-ring test, its steer,
    side-slip, yaw rate, front load transfer and total load are the paper model's within 3 % (about 2 %
    measured). The rear transfer is 9.5 % below the paper's: the next test shows why."""
    paper = _paper_on_bank(car)
    loads, _, x, mb = _multibody_on_bank(car, attrs.evolve(MultibodyCarData(), **REDUCED), paper["omega_z"])
    nq = mb.tree.nq
    q, v = x[:nq], x[nq : nq + mb.tree.nv]
    knuckle = mb.tree.links[mb.tree.index("knuckle_fr")].q_index.start
    assert q[knuckle] == pytest.approx(paper["delta"], rel=3e-2)
    beta = np.arctan2(v[1] + v[5] * mb.mass_centre[0], v[0])
    assert beta == pytest.approx(np.arctan2(paper["v"], paper["u"]), rel=3e-2)
    assert v[5] == pytest.approx(paper["omega_z"], rel=3e-2)
    paper_loads = {c: -paper[f"fz_{c}"] for c in CORNERS}
    assert sum(loads.values()) == pytest.approx(sum(paper_loads.values()), rel=3e-2)
    assert loads["fr"] - loads["fl"] == pytest.approx(paper_loads["fr"] - paper_loads["fl"], rel=3e-2)


def test_on_the_banked_ring_the_rear_transfer_differs_by_the_paper_models_two_simplifications(car) -> None:
    """Why the rear transfer differs on the banked ring (and not on the flat one): the turn's normal load is
    about 1.8 g (1.5 g of banked cornering plus the downforce), against the 1 g both models are set up for.
    (1) The paper's model keeps its mass centre at Table A2's ``h`` while the multibody car's sinks on its
    compressed springs (about 20 mm here); (2) the paper's quasi-static springs carry the whole car's weight,
    so the unsprung masses' extra weight goes through its asymmetric corner springs, whose warp moves load
    along a diagonal; the multibody car's unsprung weight rests on its tyres. With the unsprung masses small
    (6 kg a corner) and the paper model's mass centre at the multibody car's own height, both axles' transfers
    and every corner load agree within 3 %."""
    light = attrs.evolve(MultibodyCarData(), **REDUCED, unsprung_mass_front=6.0, unsprung_mass_rear=6.0,
                         wheel_mass=1.5, carrier_inertia=0.01)  # fmt: skip
    loads, height, _, _ = _multibody_on_bank(car, light, _paper_on_bank(car)["omega_z"])
    assert 0.005 < car.chassis.h - height < 0.04  # it sinks (about 20 mm)
    paper = _paper_on_bank(car, h=height)
    paper_loads = {c: -paper[f"fz_{c}"] for c in CORNERS}
    for c in CORNERS:
        assert loads[c] == pytest.approx(paper_loads[c], rel=3e-2)
    for a, b in (("fr", "fl"), ("rr", "rl")):
        assert loads[a] - loads[b] == pytest.approx(paper_loads[a] - paper_loads[b], rel=3e-2)


def test_it_drives_a_lap_of_the_curved_darlington_following_the_optimal_lap(tmp_path) -> None:
    """``racesim simulate --model multibody``'s pipeline: the multibody car on the 3D variable-camber
    Darlington, driven by feed-forward from the paper model's optimal lap (tests/sim/data) plus feedback, at
    90 % of its speeds: a whole lap on the track, within 2 m of the optimal line, in the time the scaled speeds
    give (1 %; 0.002 % measured); the summary carries the peak slip angles and travels. (At 97 % it still
    completes the lap; at 99 % its front tyres slide off in Turn 2: docs/model.md §7.2.)"""
    import json

    from racesim.io.csvio import read_csv
    from racesim.scenario import load_scenario
    from racesim.sim.multibody import reference_from_csv, run_multibody

    scenario = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    path = ROOT / "tests" / "sim" / "data" / "darlington_curved_refined.csv"
    optimal = next(float(line.split()[2]) for line in path.read_text().splitlines() if line.startswith("# lap_time_s"))
    summary = run_multibody(scenario, path, tmp_path, speed_scale=0.9, max_time=40.0, say=lambda line: None)
    assert summary == json.loads((tmp_path / "summary.json").read_text())
    assert summary["complete"] and summary["stop_reason"] == "lap"
    assert summary["reference_lap_time_s"] == pytest.approx(optimal, rel=1e-4)
    assert summary["lap_time_s"][0] == pytest.approx(optimal / 0.9, rel=1e-2)
    assert 0.01 < min(summary["peak_slip_angle_rad"].values()) and max(summary["peak_slip_angle_rad"].values()) < 0.2
    trajectory = read_csv(tmp_path / "trajectory.csv")
    reference = reference_from_csv(path)
    s, n = trajectory.column("s"), trajectory.column("n")
    length = scenario.surface_model().length
    assert np.abs(n - np.interp(s % length, reference["s"], reference["n"])).max() < 2.0


def test_the_multibody_command_refuses_a_run_without_a_reference(capsys) -> None:
    """Without ``--reference`` the multibody car needs the path-following driver's line and speeds."""
    from racesim.cli import main

    rc = main(["simulate", str(ROOT / "scenarios" / "darlington.yaml"), "--model", "multibody", "--driver", "replay"])
    err = capsys.readouterr().err
    assert rc == 2 and "--reference" in err and "path_following" in err and err.count("\n") == 1


def test_with_the_path_following_driver_it_laps_as_the_paper_model_does(tmp_path) -> None:
    """``racesim simulate --model multibody --driver path_following``: the multibody car on the curved Darlington
    follows the driver's line (here 1.5 m inside the centre line) at its 50 m/s, its reference made from
    the line (heading, yaw rate and kinematic steer: ``reference_from_path``); the paper model's simulator
    with the same driver laps in the same time (0.05 %; 0.01 % measured at 40 m/s on the centre line)."""
    from racesim.drivers.path_following import PathFollowing, PathFollowingParams
    from racesim.scenario import load_scenario
    from racesim.sim.multibody import run_multibody
    from racesim.sim.options import SimulationOptions
    from racesim.sim.simulator import Simulator

    scenario = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    length = scenario.surface_model().length
    line = (np.array([0.0, length / 2]), np.array([-1.5, -1.5]))

    def driver() -> PathFollowing:
        return PathFollowing(PathFollowingParams(speed=50.0), line=line)

    summary = run_multibody(scenario, None, tmp_path, speed_scale=1.0, max_time=60.0, say=lambda x: None,
                            driver=driver())  # fmt: skip
    assert summary["complete"] and summary["reference"] == "path_following driver: 50 m/s on its line"
    opts = SimulationOptions(start_speed=50.0, start_n=-1.5, laps=1, max_time=60.0, progress_interval=0.0)
    paper = Simulator(scenario.model(), driver(), opts).run()
    assert paper.complete and len(paper.lap_times) == 1
    assert summary["lap_time_s"][0] == pytest.approx(paper.lap_times[0], rel=5e-4)
    from racesim.io.csvio import read_csv

    n = read_csv(tmp_path / "trajectory.csv").column("n")
    assert np.abs(n[len(n) // 10 :] + 1.5).max() < 0.5  # on the line once the start's transient has passed


def test_the_recording_holds_every_body_as_its_own_entity(tmp_path, car) -> None:
    """A short multibody run recorded: each of the 11 bodies animated on the time timeline, with the series."""
    from racesim.io import recording
    from racesim.scenario import load_scenario
    from racesim.sim.multibody import SAMPLE_COLUMNS, drive_lap, record_lap, reference_from_csv

    surface = load_scenario(ROOT / "scenarios" / "darlington.yaml").surface_model("curved")
    reference = reference_from_csv(ROOT / "tests" / "sim" / "data" / "darlington_curved_refined.csv")
    mb = build(car)
    result = drive_lap(mb, surface, reference, speed_scale=0.9, max_time=1.0)
    assert result.stop_reason == "max_time" and result.states.shape[0] == result.samples.shape[0] == 10
    assert result.samples.shape[1] == len(SAMPLE_COLUMNS)
    path = record_lap(tmp_path / "mb.rrd", mb, surface, result)
    summary = recording.summarize(path)
    for link in mb.tree.links:
        entity = summary[f"/runs/multibody/bodies/{link.body.name}"]
        assert entity["rows"] == 10 and {"Transform3D:translation", "Transform3D:quaternion"} <= set(
            entity["components"]
        )
        assert summary[f"/runs/multibody/bodies/{link.body.name}/shape"]["static_rows"] == 1
    for name in ("speed", "steer", "travel/fr", "slip_angle/rl"):
        assert summary[f"/runs/multibody/series/{name}"]["rows"] == 10


def test_with_mf61_tyres_from_tir_files_both_car_models_find_the_same_steady_corner() -> None:
    """The same Tyre component in both car models: with the MF 6.1 tyres of cars/nascar_cup_mf61.yaml (read
    from .tir files), the multibody car with the reduced data of the flat-ring test and the paper model
    round the flat 250 m ring at 45 m/s agree on steer, side-slip and the axle load transfers within 3 %, as
    they do with the paper's tyres."""
    car = load_car(ROOT / "cars" / "nascar_cup_mf61.yaml")
    assert all(car.tyres[c].key == "mf61" for c in CORNERS)
    _rigid_ring_agrees_with_the_paper_model(car)


def _carrier_force(mb, corner: str, travel: float, speed: float = 0.0) -> float:
    """The force elements' generalised force on one carrier's travel (N, bump positive) at a travel (m) and
    travel speed (m/s), the rest of the car at its neutral configuration."""
    link = mb.tree.links[mb.tree.index(f"carrier_{corner}")]
    q = np.asarray(mb.tree.neutral(), dtype=float)
    v = np.zeros(mb.tree.nv)
    q[link.q_index.start], v[link.v_index.start] = travel, speed
    tau, _ = mb.tree.element_forces(ca.DM(q), ca.DM(v))
    return float(tau[link.v_index.start])


def test_the_bump_and_rebound_stops_add_their_rate_beyond_their_gaps(car) -> None:
    """Each travel meets a stop of ``bump_stop_stiffness`` at ``bump_stop_gap_*`` in bump and ``rebound_gap`` in
    droop: across a gap the force's slope rises from the corner spring's rate by the stop's rate; inside the
    gaps the stops add nothing (the set-up's static state is unchanged)."""
    data = MultibodyCarData()
    mb = build(car, data)
    k = {"fr": car.suspension.params.k_fr, "rr": car.suspension.params.k_rr}
    d = 0.005
    for corner, gap in (("fr", data.bump_stop_gap_front), ("rr", data.bump_stop_gap_rear)):

        def slope(x: float, corner: str = corner) -> float:
            return -(_carrier_force(mb, corner, x + d) - _carrier_force(mb, corner, x - d)) / (2 * d)

        assert slope(gap + 2 * d) == pytest.approx(k[corner] + data.bump_stop_stiffness, rel=1e-3)
        assert slope(-data.rebound_gap - 2 * d) == pytest.approx(k[corner] + data.bump_stop_stiffness, rel=1e-3)
        assert slope(0.0) == pytest.approx(k[corner], rel=1e-5)  # the stops' smoothing tails add about 1 N/m
    free = build(car, attrs.evolve(data, bump_stop_stiffness=0.0))
    assert _carrier_force(mb, "fr", 0.02) == pytest.approx(_carrier_force(free, "fr", 0.02), abs=0.1)  # smoothing tails


def test_a_damper_curve_replaces_the_linear_rate(car) -> None:
    """``damper_curve_front``: a curve through the linear rate gives the linear damper's force; a digressive
    curve (bump and rebound different) gives its tabulated forces at its points."""
    data = attrs.evolve(MultibodyCarData(), bump_stop_stiffness=0.0)
    linear = build(car, data)
    rate = data.damper_front
    same = build(car, attrs.evolve(data, damper_curve_front=((-1.0, -rate), (0.0, 0.0), (1.0, rate))))
    for speed in (-0.3, 0.05, 0.4):
        damping = _carrier_force(linear, "fr", 0.0, speed) - _carrier_force(linear, "fr", 0.0)
        assert damping == pytest.approx(-rate * speed, rel=1e-9)
        assert _carrier_force(same, "fr", 0.0, speed) == pytest.approx(
            _carrier_force(linear, "fr", 0.0, speed), rel=1e-9
        )
    table = ((-0.5, -4000.0), (-0.05, -900.0), (0.0, 0.0), (0.05, 450.0), (0.5, 1800.0))
    digressive = build(car, attrs.evolve(data, damper_curve_front=table))
    for speed, force in table:
        damping = _carrier_force(digressive, "fr", 0.0, speed) - _carrier_force(digressive, "fr", 0.0)
        assert damping == pytest.approx(-force, abs=1e-6)
    rear = _carrier_force(digressive, "rr", 0.0, 0.1) - _carrier_force(digressive, "rr", 0.0)
    assert rear == pytest.approx(-data.damper_rear * 0.1, rel=1e-9)  # the rear keeps its rate


def test_stiffening_the_tyres_and_lightening_the_wheels_moves_the_lap_toward_the_paper_models() -> None:
    """At 97 % of the optimal lap's speeds on the curved Darlington (the lap driver of racesim.sim.multibody),
    the default car laps about 0.1 % over the scaled optimum (its front tyres past their peak in Turns 1-2).
    Toward the paper model's rigid car (the reduced data of the ring tests: tyres ten times stiffer radially,
    wheels of almost no inertia, no driveline inertia, no track change or camber gain) the excess falls to
    less than half, within 0.05 % of the scaled optimum. The relaxation lengths are kept: a tenth of them
    would make the tyres faster than the 1 ms step."""
    from racesim.scenario import load_scenario
    from racesim.sim.multibody import drive_lap, reference_from_csv, reference_lap_time

    scenario = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    car, surface = scenario.car(), scenario.surface_model()
    reference = reference_from_csv(ROOT / "tests" / "sim" / "data" / "darlington_curved_refined.csv")
    scale = 0.97
    target = reference_lap_time(reference, surface.length) / scale
    excess = {}
    for name, data in (("default", MultibodyCarData()), ("rigid", attrs.evolve(MultibodyCarData(), **REDUCED))):
        result = drive_lap(build(car, data), surface, reference, speed_scale=scale, max_time=1.05 * target, jit=JIT)
        assert result.stop_reason == "lap", name
        excess[name] = result.lap_time - target
    assert excess["default"] > 0.0
    assert abs(excess["rigid"]) < 0.5 * excess["default"]
    assert abs(excess["rigid"]) < 5e-4 * target


def test_a_spring_progression_adds_its_force_to_the_corner_springs(car) -> None:
    """``spring_progression_rear``: the tabulated force is added to the paper's linear rear springs (the force
    across the travel is ``k x + P(x)``, nothing added at the set-up's zero travel) and the front springs stay
    linear."""
    data = attrs.evolve(MultibodyCarData(), bump_stop_stiffness=0.0)
    table = ((-0.05, -500.0), (0.0, 0.0), (0.03, 600.0), (0.06, 3000.0))
    linear, progressive = build(car, data), build(car, attrs.evolve(data, spring_progression_rear=table))
    for travel, added in table:
        change = _carrier_force(progressive, "rr", travel) - _carrier_force(linear, "rr", travel)
        assert change == pytest.approx(-added, abs=1e-6)
    assert _carrier_force(progressive, "fr", 0.04) == pytest.approx(_carrier_force(linear, "fr", 0.04), rel=1e-12)


def test_a_diverging_run_stops_naming_the_time_and_the_state_that_blew_up(tmp_path, monkeypatch) -> None:
    """RK4 at a 40 ms step cannot hold the tyres' radial stiffness: the run stops as ``diverged`` at the time
    of the first non-finite state, names the entries that blew up, and keeps only finite rows before it;
    ``racesim simulate --model multibody`` writes them, says so and exits 3."""
    import json

    import racesim.sim.multibody as sim
    from racesim.cli import main
    from racesim.scenario import load_scenario

    scenario = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    car = scenario.car()
    reference = sim.reference_from_csv(ROOT / "tests" / "sim" / "data" / "darlington_curved_refined.csv")
    result = sim.drive_lap(build(car, car.multibody), scenario.surface_model(), reference, speed_scale=0.9, h=0.04,
                           steps_per_call=2, max_time=20.0)  # fmt: skip
    assert result.stop_reason == "diverged" and result.lap_time is None
    assert 0.0 < result.diverged_at < 20.0 and result.blown
    assert set(result.blown) <= set(sim.state_names(build(car, car.multibody)))
    assert len(result.samples) == 0 or np.all(np.isfinite(result.samples))
    monkeypatch.setattr(sim, "drive_lap", lambda *args, **kwargs: result)
    rc = main(["simulate", str(ROOT / "scenarios" / "darlington.yaml"), "--model", "multibody", "--reference",
               str(ROOT / "tests" / "sim" / "data" / "darlington_curved_refined.csv"), "--out", str(tmp_path / "mb")])  # fmt: skip
    assert rc == 3
    summary = json.loads((tmp_path / "mb" / "summary.json").read_text())
    assert summary["stop_reason"] == "diverged" and summary["diverged"]["states"] == list(result.blown)
    assert summary["diverged"]["time_s"] == pytest.approx(result.diverged_at)


def test_it_drives_a_lap_of_the_flat_darlington_too() -> None:
    """The laterally flat Darlington (no camber across the width): following the flat surface's optimal lap
    (make demo's, tests/sim/data/darlington_flat_150.csv) at 95 % of its speeds, the lap is complete and
    within 0.1 % of the scaled optimum (30.451 s against 30.443 s measured)."""
    from racesim.scenario import load_scenario
    from racesim.sim.multibody import drive_lap, reference_from_csv, reference_lap_time

    scenario = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    car = scenario.car()
    surface = scenario.track().surface("flat")
    path = ROOT / "tests" / "sim" / "data" / "darlington_flat_150.csv"
    optimal = next(float(line.split()[2]) for line in path.read_text().splitlines() if line.startswith("# lap_time_s"))
    reference = reference_from_csv(path)
    assert reference_lap_time(reference, surface.length) == pytest.approx(optimal, rel=1e-4)
    result = drive_lap(
        build(car, car.multibody), surface, reference, speed_scale=0.95, max_time=1.1 * optimal / 0.95, jit=JIT
    )
    assert result.stop_reason == "lap"
    assert result.lap_time == pytest.approx(optimal / 0.95, rel=1e-3)


def test_the_automatic_step_follows_the_cars_stiffness_and_keeps_the_run_accurate() -> None:
    """``drive_lap`` without ``h``: the step comes from the closed loop's fastest mode (``automatic_step``).
    The default car on the curved Darlington gets 1.5-3.5 ms; the reduced data of the ring tests (tyres
    ten times stiffer radially, nearly massless wheels) under a third of it. Over the first 2 s at 90 % of
    the optimal lap's speeds the default car's samples at the automatic step agree with a run at a quarter
    of it: the line and the speed to 1e-6 (m, m/s), the travels to 1e-7 m (3e-8, 3e-8 and 9e-9 measured;
    a 5 ms step misses the speed by 1.3e-6 m/s, a 10 ms one the line by 2 cm)."""
    from racesim.scenario import load_scenario
    from racesim.sim.multibody import SAMPLE_COLUMNS, drive_lap, reference_from_csv

    scenario = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    car, surface = scenario.car(), scenario.surface_model()
    reference = reference_from_csv(ROOT / "tests" / "sim" / "data" / "darlington_curved_refined.csv")
    default = drive_lap(build(car, MultibodyCarData()), surface, reference, speed_scale=0.9, max_time=2.0)
    assert 1.5e-3 <= default.step_s <= 3.5e-3
    rigid = drive_lap(build(car, attrs.evolve(MultibodyCarData(), **REDUCED)), surface, reference,
                      speed_scale=0.9, max_time=0.1)  # fmt: skip
    assert rigid.step_s < default.step_s / 3
    fine = drive_lap(build(car, MultibodyCarData()), surface, reference, speed_scale=0.9, max_time=2.0,
                     h=default.step_s / 4)  # fmt: skip
    assert default.samples.shape == fine.samples.shape
    column = {name: i for i, name in enumerate(SAMPLE_COLUMNS)}
    difference = np.abs(default.samples - fine.samples)
    assert difference[:, column["n"]].max() < 1e-6
    assert difference[:, column["u"]].max() < 1e-6
    assert max(difference[:, column[f"travel_{c}"]].max() for c in CORNERS) < 1e-7
