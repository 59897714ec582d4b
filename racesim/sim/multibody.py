"""The multibody car driven round a lap on a Surface, following an optimal solution (issue [L], in progress).

The driver is feed-forward from a reference lap (a ``solution.csv`` of the paper model: ``s``, ``u``,
``n``, ``chi``, ``delta``, ``omega_z`` against the centre-line distance ``s``) plus feedback:

* steering: the reference road-wheel angle less ``k_n (n - n_ref) + k_i int(n - n_ref) + k_chi (chi -
  chi_ref) + k_r (omega_z - omega_ref)``, all at the chassis' own ``s`` (rad; ``n`` in m, ``chi`` the
  heading from the road's tangent in the road plane, rad). The heading gain (0.8) and the line gain
  (0.04, so a 20 m look-ahead) are what keeps the loop steady at Darlington's speeds: with 0.3 and 0.02 it
  oscillated above about 70 m/s round the banked 250 m ring (the steer swinging +-40 % at 76 m/s);
* limit: brake and throttle eased off as the largest slip ratio passes :data:`SLIP_LIMIT` (what a
  driver feels through the pedal; without it the rear wheels locked under braking into Turn 1 at 95 %);
* speed: the reference speed times ``speed_scale`` by a PI loop on throttle and brake, over a
  feed-forward of the force the reference's acceleration needs: ``F = M a_ref + D(u_ref)`` (``a_ref =
  speed_scale^2 u_ref du_ref/ds``, ``D`` the aero map's drag at the map's mid ride heights) as a share of
  the drive's force at that speed (``min(T_max / R, P_max / u)``) or of the brakes' (``T_brake / R``).
  Without it the speed loop lags the braking into the turns: at 95 % of the optimal speeds the car
  reached Turn 3 2.6 m/s fast and slid off on its front tyres.

The closed loop is one MX step (the road contact, :func:`racesim.model.multibody_road.contact_function`,
shared by the car's rates and the driver), RK4 at ``h`` seconds (by default from the closed loop's
fastest mode at the start: :func:`automatic_step`), advanced ``steps_per_call`` steps per call; a run
stops after one lap, when the chassis leaves the track (``|n|`` beyond the half-width), when the state stops being finite (``diverged``: the time
and the entries that blew up are kept, and the rows before it) or at ``max_time``.
"""

from __future__ import annotations

import time
from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.chassis import CORNERS
from racesim.core.periodic import periodic_rate
from racesim.core.smooth import smooth_max
from racesim.model.multibody_road import SurfaceRoad, car_rate_function, contact_function, state_on_road
from racesim.multibody.integrate import rk4_step

#: feedback gains of the steering (rad per m, per m s, per rad, per rad/s) and speed (per m/s, per m) loops
GAINS = {"n": 0.04, "n_integral": 0.008, "chi": 0.8, "yaw_rate": 0.05, "speed": 0.5, "speed_integral": 0.2}
#: slip ratio from which the driver eases off the brakes and the throttle, and the band over which he lets go:
#: the paper's tyres peak at slip ratios of 0.038-0.051 (Table A3)
SLIP_LIMIT, SLIP_BAND = 0.04, 0.02
REFERENCE_COLUMNS = ("s", "u", "n", "chi", "delta", "omega_z")


#: the automatic step: ``h |lambda|_max`` of the closed loop at the start (:func:`automatic_step`). RK4 is stable
#: to about 2.8 along the tyres' lightly damped modes; on the curved Darlington their ``|lambda|`` rises from about
#: 320 1/s at the start to 450 in the turns (loads), so 0.75 keeps the run at under half the limit. The default
#: car gets 2.3 ms; at 2 and 2.5 ms its lap differs from a 0.5 ms run's by under a microsecond, its line by
#: 2e-6 and 5e-6 m
STEP_MODE_PRODUCT = 0.75
#: bounds of the automatic step, s (the upper one keeps the lap line's and the events' resolution)
STEP_BOUNDS = (1e-4, 5e-3)
#: sample interval of :attr:`LapResult.samples` with the automatic step, s
SAMPLE_INTERVAL = 0.1


#: the columns of :attr:`LapResult.samples` (``alpha_c`` the transient slip angles, ``travel_c`` the bump travels)
SAMPLE_COLUMNS = ("time", "s", "n", "u", "steer", *(f"alpha_{c}" for c in CORNERS), *(f"travel_{c}" for c in CORNERS))


@attrs.frozen
class LapResult:
    """A run: :data:`SAMPLE_COLUMNS` (one row per call: s, m, m/s, rad, rad, m), the lap time if a lap was
    completed (s), and how it ended (``lap``, ``off_track``, ``max_time``, ``diverged``)."""

    samples: np.ndarray
    lap_time: float | None
    stop_reason: str
    #: the car's state (q, v, slips) and ``s_car`` at each sample
    states: np.ndarray = attrs.field(factory=lambda: np.zeros((0, 0)))
    #: when the run diverged (``stop_reason == "diverged"``): the simulated time (s) of the first non-finite
    #: state and the names of its non-finite entries (:func:`state_names`)
    diverged_at: float | None = None
    blown: tuple[str, ...] = ()
    #: wall time of the stepping (s), without the build and the compile
    wall_s: float = 0.0
    #: the RK4 step (s)
    step_s: float = 0.0


def state_names(car: Any) -> list[str]:
    """Names of the entries of the multibody car's state followed by ``s_car``: ``q[body:k]``, ``v[body:k]``
    (the k-th coordinate of the body's joint), ``kappa_c``, ``alpha_c``, ``s_car``."""
    names = [""] * (car.tree.nq + car.tree.nv)
    for link in car.tree.links:
        for k, i in enumerate(range(link.q_index.start, link.q_index.stop)):
            names[i] = f"q[{link.body.name}:{k}]"
        for k, i in enumerate(range(link.v_index.start, link.v_index.stop)):
            names[car.tree.nq + i] = f"v[{link.body.name}:{k}]"
    return [*names, *(f"kappa_{c}" for c in CORNERS), *(f"alpha_{c}" for c in CORNERS), "s_car"]


def straight_line_controls(car: Any, x: Any, throttle: Any, brake: Any) -> Any:
    """Controls that hold the car on the world x axis of a flat road (the asymmetric car turns left with the
    wheel straight): steering on its yaw angle, lateral position and yaw rate; ``throttle``, ``brake`` as given."""
    nq = car.tree.nq
    psi, _, y = car.heading(x[:nq])
    steer = -(0.5 * psi + 0.01 * y + 0.05 * x[nq + 5])
    return ca.vertcat(steer * car.params.rack_ratio, throttle, brake)


def _periodic(name: str, s: np.ndarray, values: np.ndarray, length: float) -> ca.Function:
    grid = np.r_[s, length]
    return ca.interpolant(name, "linear", [grid], np.r_[values, values[0]])


def drive_lap(car: Any, surface: Any, reference: dict[str, np.ndarray], *, speed_scale: float = 1.0,
              h: float | None = None, steps_per_call: int | None = None, max_time: float = 120.0,
              progress: Any = None, jit: bool = False) -> LapResult:  # fmt: skip
    """Drive ``car`` (:class:`racesim.model.multibody_car.MultibodyCar`) one lap of ``surface`` from the
    reference's start (module docstring); ``reference`` maps :data:`REFERENCE_COLUMNS` to arrays over ``s``;
    ``h`` is the RK4 step (s; None: :func:`automatic_step`, a whole number of steps per
    :data:`SAMPLE_INTERVAL`), ``steps_per_call`` the steps per sample (None: one sample every
    :data:`SAMPLE_INTERVAL`); ``progress(t, s)`` is called every simulated second; ``jit`` compiles the step
    to C (cached by content hash, :func:`racesim.sim.compile.compiled`)."""
    road = SurfaceRoad(surface)
    length = road.length
    refs = {k: _periodic(f"ref_{k}", reference["s"], np.asarray(reference[k], float), length)
            for k in REFERENCE_COLUMNS[1:]}  # fmt: skip
    s_ref = np.asarray(reference["s"], float)
    refs["du_ds"] = _periodic("ref_du_ds", s_ref, periodic_rate(reference["u"], s_ref, length), length)
    tree = car.tree
    nq, nv = tree.nq, tree.nv
    n_state = nq + nv + car.n_slips
    rates = car_rate_function(car)
    X = ca.MX.sym("x", n_state + 3)  # the car, s_car, the two integrators of the driver
    q_sx = ca.SX.sym("q", nq)
    frame = ca.Function("chassis_rotation", [q_sx], [tree.placements(q_sx)[0].rotation])
    R = frame(X[:nq])
    s_car = X[n_state]
    under = contact_function(car, road)(x=X[: n_state + 1])  # the wheels' road and the chassis' s, n, frame
    s_wrapped = s_car - length * ca.floor(s_car / length)
    ref = {k: fn(s_wrapped) for k, fn in refs.items()}
    lateral = ca.cross(under["normal"], under["tangent"])
    chi = ca.atan2(ca.dot(R[:, 0], lateral), ca.dot(R[:, 0], under["tangent"]))
    g = GAINS
    n_error = under["n"] - ref["n"]
    steer = ref["delta"] - (
        g["n"] * n_error + g["n_integral"] * X[-2] + g["chi"] * (chi - ref["chi"])
        + g["yaw_rate"] * (X[nq + 5] - ref["omega_z"])
    )  # fmt: skip
    speed_error = speed_scale * ref["u"] - X[nq]
    pedal = (
        _pedal_feed_forward(car, refs, s_wrapped, speed_scale) + g["speed"] * speed_error + g["speed_integral"] * X[-1]
    )
    # the driver's feel for the tyres' limit: brake and throttle are eased off as the largest slip ratio passes
    # SLIP_LIMIT (braking: any wheel; driving: the rear ones), to nothing SLIP_BAND beyond it
    kappa = X[nq + tree.nv : nq + tree.nv + 4]
    braking = ca.fmax(ca.fmax(-kappa[0], -kappa[1]), ca.fmax(-kappa[2], -kappa[3]))
    driving = ca.fmax(kappa[2], kappa[3])
    ease_brake = ca.fmin(ca.fmax(1 - (braking - SLIP_LIMIT) / SLIP_BAND, 0), 1)
    ease_throttle = ca.fmin(ca.fmax(1 - (driving - SLIP_LIMIT) / SLIP_BAND, 0), 1)
    throttle = ease_throttle * ca.fmin(ca.fmax(pedal, 0), 1)
    U = ca.vertcat(steer * car.params.rack_ratio, throttle, ease_brake * ca.fmin(ca.fmax(-pedal, 0), 1))
    dx = rates(X[:n_state], U, under["points"], under["normals"])
    closed = ca.Function("closed_loop", [X], [ca.vertcat(dx, under["ds"], n_error, speed_error)])
    s0 = float(reference["s"][0])
    start = state_on_road(car, road, s0, float(reference["n"][0]), speed_scale * float(reference["u"][0]),
                          float(reference["omega_z"][0]))  # fmt: skip
    x = np.r_[start, 0.0, 0.0]
    if h is None:
        steps = int(np.ceil(SAMPLE_INTERVAL / automatic_step(closed, x)))
        h = SAMPLE_INTERVAL / steps
        steps_per_call = steps_per_call or steps
    steps_per_call = steps_per_call or max(round(SAMPLE_INTERVAL / h), 1)
    step = rk4_step(tree, closed, h, n_extra=car.n_slips + 3, name="mb_lap_step", symbol=ca.MX)
    chunk = step.mapaccum("mb_lap_chunk", steps_per_call)
    if jit:
        from racesim.sim.compile import compiled

        chunk = compiled(chunk)
    observe = ca.Function("observe", [X], [under["n"], steer, surface.half_width_left(s_wrapped),
                                            surface.half_width_right(s_wrapped)])  # fmt: skip

    t, rows, states, reason, lap_time = 0.0, [], [], "max_time", None
    names = state_names(car)
    started = time.perf_counter()
    for call in range(round(max_time / (steps_per_call * h))):
        x_next = np.asarray(chunk(x)[:, -1]).ravel()
        t_next = (call + 1) * steps_per_call * h
        bad = ~np.isfinite(x_next[: n_state + 1])
        if bad.any():  # the rows so far stay; the state that blew up is named
            blown = tuple(name for name, b in zip(names, bad) if b)
            return LapResult(np.asarray(rows), None, "diverged", np.asarray(states), t_next, blown,
                             time.perf_counter() - started)  # fmt: skip
        n, steer_now, hw_left, hw_right = (float(v) for v in observe(x_next))
        alphas = x_next[nq + nv + 4 : nq + nv + 8]
        travels = [x_next[tree.links[car.carriers[c]].q_index.start] for c in CORNERS]
        rows.append([t_next, x_next[n_state], n, x_next[nq], steer_now, *alphas, *travels])
        states.append(x_next[: n_state + 1])
        if progress is not None and int(t_next) > int(t):
            progress(t_next, float(x_next[n_state]))
        if not np.isfinite(n) or n < -float(hw_left) or n > float(hw_right):
            reason = "off_track"
            break
        if x_next[n_state] >= s0 + length:  # the lap line, interpolated within the call
            frac = (s0 + length - x[n_state]) / (x_next[n_state] - x[n_state])
            lap_time, reason = t + frac * (t_next - t), "lap"
            x = x_next
            break
        x, t = x_next, t_next
    return LapResult(np.asarray(rows), lap_time, reason, np.asarray(states), wall_s=time.perf_counter() - started,
                     step_s=h)  # fmt: skip


def automatic_step(closed_loop: ca.Function, x: np.ndarray) -> float:
    """The RK4 step (s) for the closed loop ``closed_loop`` (``x -> dx/dt``) from the state ``x``:
    :data:`STEP_MODE_PRODUCT` over the largest eigenvalue modulus of its Jacobian there, within
    :data:`STEP_BOUNDS` (a stiffer car, tyres or springs, gets a shorter step)."""
    X = ca.MX.sym("x", closed_loop.size1_in(0))
    jacobian = ca.Function("closed_loop_jacobian", [X], [ca.jacobian(closed_loop(X), X)])
    A = np.asarray(jacobian(x), dtype=float)
    fastest = float(np.max(np.abs(np.linalg.eigvals(A)))) if np.all(np.isfinite(A)) else 0.0
    if fastest <= 0.0:
        return STEP_BOUNDS[1]
    return float(np.clip(STEP_MODE_PRODUCT / fastest, *STEP_BOUNDS))


def _pedal_feed_forward(car: Any, refs: dict[str, ca.Function], s: Any, speed_scale: float) -> Any:
    """The pedal (throttle positive, brake negative, as a share of full) whose force drives the reference's
    acceleration at ``s`` against the aero drag (module docstring)."""
    u = speed_scale * refs["u"](s)
    du_ds = speed_scale * refs["du_ds"](s)
    paper = car.car
    mass = paper.chassis.mass  # with the driver, as the multibody car carries him
    drag = 0.0
    if paper.aero is not None:
        offsets = paper.aero.params.input_offset
        drag = -paper.aero.loads(u, offsets[0], offsets[1], 0.0, 0.0).f_ax  # f_ax < 0 is drag
    need = mass * u * du_ds + drag
    radius = float(np.mean([float(paper.tyres[c].radius) for c in CORNERS]))
    drive = ca.fmin(car.params.max_drive_torque / radius, paper.powertrain.params.p_max / smooth_max(u, 1.0, 0.1))
    brake = car.params.brake_torque_max / radius
    return ca.if_else(need >= 0, need / drive, need / brake)


def reference_from_csv(path: Any) -> dict[str, np.ndarray]:
    """The reference columns of a ``solution.csv`` (:data:`REFERENCE_COLUMNS`, and ``t``, ``s_dot`` when present)."""
    from racesim.io.csvio import read_csv

    table = read_csv(path, required=REFERENCE_COLUMNS)
    extra = [k for k in ("t", "s_dot") if k in table.header]
    return {k: table.column(k) for k in (*REFERENCE_COLUMNS, *extra)}


#: station step (m) of the reference made from a path-following driver's line and speeds
PATH_STEP = 2.0


def reference_from_path(surface: Any, chassis: Any, line: tuple[Any, Any] | None, speed: tuple[Any, Any] | float,
                        step: float = PATH_STEP) -> dict[str, np.ndarray]:  # fmt: skip
    """A reference lap (:data:`REFERENCE_COLUMNS`) from a path-following driver's line ``(s, n)`` (m; None: the
    centre line) and speed (m/s, or a profile ``(s, v)``), at stations ``step`` m apart.

    The line's heading ``chi = atan(n' / (1 - n Omega_z))`` and the yaw rate that follows it, ``omega_z =
    s_dot (Omega_z + chi')`` with ``s_dot = u cos(chi) / (1 - n Omega_z)`` (eqs. 15, 23 on the ribbon's
    centre-line curvature ``Omega_z``, rad/m), and the kinematic steer ``delta = (a + b) omega_z / u``: the
    lap driver's feedback makes up for the car's under- or oversteer and for the banking."""
    length = float(surface.length)
    s = np.linspace(0.0, length, max(round(length / step), 8), endpoint=False)
    n = np.zeros(s.size) if line is None else np.interp(s, np.asarray(line[0], float), np.asarray(line[1], float),
                                                         period=length)  # fmt: skip
    if isinstance(speed, (int, float)):
        u = np.full(s.size, float(speed))
    else:
        u = np.interp(s, np.asarray(speed[0], float), np.asarray(speed[1], float), period=length)
    names = list(surface.local_data_names)
    omega = np.asarray(surface.local_data_grid(s), dtype=float)[names.index("Omega_z")]
    chi = np.arctan2(periodic_rate(n, s, length), 1.0 - n * omega)  # within +-pi/2: 1 - n Omega_z > 0
    s_dot = u * np.cos(chi) / (1.0 - n * omega)
    omega_z = s_dot * (omega + periodic_rate(chi, s, length))
    delta = (chassis.a + chassis.b) * omega_z / u
    return {"s": s, "u": u, "n": n, "chi": chi, "delta": delta, "omega_z": omega_z}


def reference_lap_time(reference: dict[str, np.ndarray], length: float) -> float:
    """The reference's lap time (s): from its ``t`` column (the last time plus the rest of the lap at the last
    ``s_dot``), else the trapezoid of ``1 / u`` over the centre-line distance."""
    if "t" in reference and "s_dot" in reference:
        return float(reference["t"][-1] + (length - reference["s"][-1]) / reference["s_dot"][-1])
    s = np.r_[reference["s"], length]
    inverse = 1.0 / np.r_[reference["u"], reference["u"][0]]
    return float(np.sum(np.diff(s) * (inverse[1:] + inverse[:-1]) / 2))


def path_reference(scenario: Any, driver: Any) -> tuple[dict[str, np.ndarray], str]:
    """The reference lap of a path-following ``driver`` (:func:`reference_from_path`) and a line describing it."""
    line = driver.line
    speed = driver.speed_profile if driver.speed_profile is not None else float(driver.params.speed)
    said = "the speed profile" if driver.speed_profile is not None else f"{float(driver.params.speed):g} m/s"
    ref = reference_from_path(scenario.surface_model(), scenario.car().chassis, line, speed)
    return ref, f"path_following driver: {said} on {'its line' if line is not None else 'the centre line'}"


def run_multibody(scenario: Any, reference_path: Any, out: Any, *, speed_scale: float = 0.9, max_time: float = 120.0,
                  say: Any = print, rrd: Any = None, driver: Any = None) -> dict[str, Any]:  # fmt: skip
    """``racesim simulate --model multibody``: the scenario's car as the multibody car on its surface, one lap
    following ``reference_path`` (a ``solution.csv``) or, when that is None, the line and speeds of the
    path-following ``driver`` (:func:`path_reference`); the step is compiled when the scenario's
    ``simulation.jit`` is true, the default. Writes ``summary.json`` and ``trajectory.csv`` (atomic) into
    ``out``, and with ``rrd`` a rerun recording of every body (:func:`record_lap`)."""
    import json
    from pathlib import Path

    from racesim.io.atomic import atomic_write_text
    from racesim.io.csvio import format_csv
    from racesim.model.multibody_car import build
    from racesim.sim.options import SimulationOptions

    car = scenario.car()
    surface = scenario.surface_model()
    if reference_path is not None:
        reference, described = reference_from_csv(reference_path), str(reference_path)
    else:
        reference, described = path_reference(scenario, driver)
    mb = build(car, car.multibody)
    jit = (scenario.section("simulation") or SimulationOptions()).jit
    say(f"multibody car: {len(mb.tree.links)} bodies, {mb.tree.nq} + {mb.tree.nv} coordinates and "
        f"{mb.n_slips} slips; {scenario.surface} surface; {speed_scale:.0%} of the speeds of {described}")  # fmt: skip
    result = drive_lap(mb, surface, reference, speed_scale=speed_scale, max_time=max_time, jit=jit,
                       progress=lambda t, s: say(f"  t = {t:6.1f} s  s = {s:8.1f} m"))  # fmt: skip
    S = result.samples
    column = {name: S[:, i] for i, name in enumerate(SAMPLE_COLUMNS)} if len(S) else {}
    reference_time = reference_lap_time(reference, surface.length)
    summary = {
        "model": "multibody",
        "complete": result.stop_reason == "lap",
        "stop_reason": result.stop_reason,
        "lap_time_s": [result.lap_time] if result.lap_time is not None else [],
        "reference_lap_time_s": reference_time,
        "speed_scale": speed_scale,
        "difference_from_scaled_reference_s": (result.lap_time - reference_time / speed_scale)
        if result.lap_time is not None else None,
        "simulated_time_s": float(S[-1, 0]) if len(S) else 0.0,
        "step_s": result.step_s,
        "stepping_wall_s": result.wall_s,
        "peak_slip_angle_rad": {c: float(np.abs(column[f"alpha_{c}"]).max()) for c in CORNERS} if len(S) else {},
        "travel_range_m": {c: [float(column[f"travel_{c}"].min()), float(column[f"travel_{c}"].max())]
                           for c in CORNERS} if len(S) else {},
        "scenario": str(scenario.source),
        "reference": described,
    }  # fmt: skip
    if result.stop_reason == "diverged":
        summary["diverged"] = {"time_s": result.diverged_at, "states": list(result.blown)}
        shown = ", ".join(result.blown[:6]) + (f" and {len(result.blown) - 6} more" if len(result.blown) > 6 else "")
        say(f"the simulation diverged at t = {result.diverged_at:.1f} s: {shown} not finite; the rows up to then "
            "are written")  # fmt: skip
    out = Path(out)
    atomic_write_text(out / "trajectory.csv", format_csv(list(SAMPLE_COLUMNS), S, [
        "racesim multibody simulation; one row per 0.1 s; SI units (rad, m, m/s)"]))  # fmt: skip
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    if rrd is not None and len(result.states):
        record_lap(rrd, mb, surface, result, name=scenario.name)
        say(f"wrote {rrd}")
    return summary


#: half sizes of the boxes drawn for the bodies in a recording, m (the chassis: a Cup car's body)
BODY_BOXES = {"chassis": (2.5, 0.97, 0.45), "carrier": (0.08, 0.05, 0.12), "knuckle": (0.05, 0.05, 0.08),
              "wheel": (0.33, 0.14, 0.33)}  # fmt: skip


def record_lap(path: Any, car: Any, surface: Any, result: LapResult, name: str = "racesim") -> Any:
    """Write ``path`` (.rrd): the track mesh, every body of the multibody car as its own animated entity,
    and the travels, slip angles, speed and steer as series (run ``multibody``)."""
    from racesim.io.recording import Recording
    from racesim.surfaces.mesh import track_mesh

    tree = car.tree
    q = ca.SX.sym("q", tree.nq)
    poses = tree.placements(q)
    pose_fn = ca.Function(
        "poses", [q], [ca.horzcat(*[X.r for X in poses]), ca.horzcat(*[ca.vec(X.rotation) for X in poses])]
    )
    flip = np.diag([1.0, -1.0, -1.0])  # inertial z down -> the mesh's z-up plotting frame
    T = len(result.states)
    positions = np.zeros((len(poses), T, 3))
    rotations = np.zeros((len(poses), T, 3, 3))
    for k, x in enumerate(result.states):
        r, R = (np.asarray(v) for v in pose_fn(x[: tree.nq]))
        for i in range(len(poses)):
            positions[i, k] = flip @ r[:, i]
            rotations[i, k] = flip @ R[:, i].reshape(3, 3, order="F")
    bodies = {}
    for i, link in enumerate(tree.links):
        kind = link.body.name.split("_")[0]
        bodies[link.body.name] = (positions[i], rotations[i], BODY_BOXES.get(kind, (0.05, 0.05, 0.05)))
    column = {c: result.samples[:, i] for i, c in enumerate(SAMPLE_COLUMNS)}
    series = {"speed": column["u"], "steer": column["steer"]}
    for c in CORNERS:
        series[f"travel/{c}"] = column[f"travel_{c}"]
        series[f"slip_angle/{c}"] = column[f"alpha_{c}"]
    with Recording(path, recording_name=name, world_z_down=False) as rec:
        rec.log_track(track_mesh(surface), colour_by="camber")
        rec.log_bodies("multibody", t=column["time"], s=column["s"], bodies=bodies)
        rec.log_series("multibody", t=column["time"], s=column["s"], series=series)
    return path
