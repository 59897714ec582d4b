"""The multibody car driven round a lap on a Surface, following an optimal solution (issue [L], in progress).

The driver is feed-forward from a reference lap (a ``solution.csv`` of the paper model: ``s``, ``u``,
``n``, ``chi``, ``delta``, ``omega_z`` against the centre-line distance ``s``) plus feedback:

* steering: the reference road-wheel angle less ``k_n (n - n_ref) + k_i int(n - n_ref) + k_chi (chi -
  chi_ref) + k_r (omega_z - omega_ref)``, all at the chassis' own ``s`` (rad; ``n`` in m, ``chi`` the
  heading from the road's tangent in the road plane, rad);
* speed: the reference speed times ``speed_scale`` by a PI loop on throttle and brake.

The closed loop is one MX step (:func:`racesim.model.multibody_road.rate_function` and the driver), RK4
at ``h`` seconds, advanced ``steps_per_call`` steps per call; a run stops after one lap, when the chassis
leaves the track (``|n|`` beyond the half-width) or at ``max_time``.
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.model.multibody_road import SurfaceRoad, rate_function, state_on_road

#: feedback gains of the steering (rad per m, per m s, per rad, per rad/s) and speed (per m/s, per m) loops
GAINS = {"n": 0.02, "n_integral": 0.004, "chi": 0.3, "yaw_rate": 0.05, "speed": 0.5, "speed_integral": 0.2}
REFERENCE_COLUMNS = ("s", "u", "n", "chi", "delta", "omega_z")


@attrs.frozen
class LapResult:
    """A run: samples ``time, s, n, u, steer`` (one row per call), the lap time if a lap was completed (s),
    and how it ended (``lap``, ``off_track``, ``max_time``)."""

    samples: np.ndarray
    lap_time: float | None
    stop_reason: str


def _periodic(name: str, s: np.ndarray, values: np.ndarray, length: float) -> ca.Function:
    grid = np.r_[s, length]
    return ca.interpolant(name, "linear", [grid], np.r_[values, values[0]])


def drive_lap(car: Any, surface: Any, reference: dict[str, np.ndarray], *, speed_scale: float = 1.0,
              h: float = 1e-3, steps_per_call: int = 100, max_time: float = 120.0) -> LapResult:  # fmt: skip
    """Drive ``car`` (:class:`racesim.model.multibody_car.MultibodyCar`) one lap of ``surface`` from the
    reference's start (module docstring); ``reference`` maps :data:`REFERENCE_COLUMNS` to arrays over ``s``."""
    road = SurfaceRoad(surface)
    length = road.length
    refs = {k: _periodic(f"ref_{k}", reference["s"], np.asarray(reference[k], float), length)
            for k in REFERENCE_COLUMNS[1:]}  # fmt: skip
    tree = car.tree
    nq, nv = tree.nq, tree.nv
    n_state = nq + nv + car.n_slips
    f = rate_function(car, road)
    X = ca.MX.sym("x", n_state + 3)  # the car, s_car, the two integrators of the driver
    q_sx = ca.SX.sym("q", nq)
    chassis = tree.placements(q_sx)[0]
    frame = ca.Function("chassis_frame", [q_sx], [chassis.rotation, chassis.r])
    R, origin = frame(X[:nq])
    s_car = X[n_state]
    under = road.under(origin, s_car)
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
    pedal = g["speed"] * speed_error + g["speed_integral"] * X[-1]
    U = ca.vertcat(steer * car.params.rack_ratio, ca.fmin(ca.fmax(pedal, 0), 1), ca.fmin(ca.fmax(-pedal, 0), 1))
    closed = ca.Function("closed_loop", [X], [ca.vertcat(f(X[: n_state + 1], U), n_error, speed_error)])
    k1 = closed(X)
    k2 = closed(X + h / 2 * k1)
    k3 = closed(X + h / 2 * k2)
    k4 = closed(X + h * k3)
    xn = X + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    normalise = ca.Function("normalise", [q_sx], [tree.normalise(q_sx)])
    step = ca.Function("mb_lap_step", [X], [ca.vertcat(normalise(xn[:nq]), xn[nq:])])
    chunk = step.mapaccum("mb_lap_chunk", steps_per_call)
    observe = ca.Function("observe", [X], [under["n"], steer, surface.half_width_left(s_wrapped),
                                            surface.half_width_right(s_wrapped)])  # fmt: skip

    s0 = float(reference["s"][0])
    start = state_on_road(car, road, s0, float(reference["n"][0]), speed_scale * float(reference["u"][0]),
                          float(reference["omega_z"][0]))  # fmt: skip
    x = np.r_[start, 0.0, 0.0]
    t, rows, reason, lap_time = 0.0, [], "max_time", None
    while t < max_time:
        x_next = np.asarray(chunk(x)[:, -1]).ravel()
        t_next = t + steps_per_call * h
        n, steer_now, hw_left, hw_right = (float(v) for v in observe(x_next))
        rows.append([t_next, x_next[n_state], n, x_next[nq], steer_now])
        if not np.all(np.isfinite(x_next)) or n < -float(hw_left) or n > float(hw_right):
            reason = "off_track"
            break
        if x_next[n_state] >= s0 + length:  # the lap line, interpolated within the call
            frac = (s0 + length - x[n_state]) / (x_next[n_state] - x[n_state])
            lap_time, reason = t + frac * (t_next - t), "lap"
            x = x_next
            break
        x, t = x_next, t_next
    return LapResult(np.asarray(rows), lap_time, reason)


def reference_from_csv(path: Any) -> dict[str, np.ndarray]:
    """The reference columns of a ``solution.csv`` (:data:`REFERENCE_COLUMNS`)."""
    from racesim.io.csvio import read_csv

    table = read_csv(path, required=REFERENCE_COLUMNS)
    return {k: table.column(k) for k in REFERENCE_COLUMNS}
