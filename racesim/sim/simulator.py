"""The forward simulator: driver -> actuator -> model step, events, laps (issue [G]).

One step of ``h`` seconds (default 5 ms):

1. solve the implicit rows at the current state (loads, accelerations; :class:`~racesim.model.stepper.StageSolver`)
   and evaluate the model's named outputs;
2. the driver turns time, state and outputs into targets; the actuator
   (:mod:`racesim.model.actuator`) into the controls ``delta_acc``, ``kappa_rate_*``, held over the step;
3. advance: RK4 (the remaining three stages, loads solved at each) or IDAS over ``h``.

A driver with ``symbolic = True`` is compiled into the step and ``chunk_time / h`` steps run in one
``mapaccum`` call; otherwise the driver is called from Python every step. Events are found on the
recorded rows (:mod:`racesim.sim.events`).
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable
from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.chassis import CORNERS
from racesim.core.errors import ConfigError
from racesim.model.actuator import Actuator, ActuatorParams
from racesim.model.stepper import StageSolver, idas_integrator, track_data
from racesim.sim import events as _events
from racesim.sim.compile import compiled
from racesim.sim.options import SimulationOptions
from racesim.sim.trim import TRIMMED, Trim

#: Model outputs stored in every trajectory row.
RECORD_OUTPUTS: tuple[str, ...] = (
    *(
        f"{k}_{c}"
        for k in ("fz", "fx", "fy", "alpha", "wheel_n", "contact_vx", "omega_wheel", "torque")
        for c in CORNERS
    ),
    "half_width_left",
    "half_width_right",
    "sideslip",
    "s_dot",
    "n_dot",
    "omega_x",
    "omega_y",
    "speed",
    "engine_power",
    "drag",
    "downforce",
    "aero_fx",
    "aero_fy",
    "aero_fz",
    "aero_mx",
    "aero_my",
    "aero_mz",
    "G_x",
    "G_y",
    "G_z",
    "F_x",
    "F_y",
    "F_z",
    "M_z",
    "roll",
    "pitch",
    "heave",
)
#: Powertrain path-constraint rows recorded (how well the actuator holds them).
RECORD_PATH = ("power", "differential", "brake_balance")


@attrs.define
class SimResult:
    """A run: trajectory rows (``columns``), events, lap times and how it ended."""

    columns: list[str]
    data: np.ndarray
    events: list[_events.Event]
    lap_times: list[float]
    complete: bool
    stop_reason: str
    wall_s: float
    sim_time: float
    final_state: np.ndarray | None = None

    def column(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]

    @property
    def real_time_factor(self) -> float:
        return self.sim_time / self.wall_s if self.wall_s > 0 else float("inf")


class Simulator:
    """Builds the step Functions for one model, driver and options; :meth:`run` simulates."""

    def __init__(
        self,
        model: Any,
        driver: Any,
        options: SimulationOptions | None = None,
        actuator: ActuatorParams | None = None,
    ) -> None:
        self.model = model
        self.surface = model.surface
        self.driver = driver
        self.options = options or SimulationOptions()
        if driver.longitudinal not in ("pedals", "slips"):
            raise ConfigError("driver.longitudinal must be 'pedals' or 'slips'", found=driver.longitudinal)
        self.stage = StageSolver(model, int(self.options.newton_iterations))
        self.actuator = Actuator(model, actuator, mode=driver.longitudinal)
        self.state_names = list(model.sim_states.names)
        self.nx = len(self.state_names)
        driver.actuator = self.actuator.params  # the pedal map drivers may invert
        driver.reset(model, model.surface)
        self.columns = [
            "time",
            *self.state_names,
            *model.controls.names,
            *(f"target_{k}" for k in self.actuator.target_names),
            *(f"kappa_ref_{c}" for c in CORNERS),
            *RECORD_OUTPUTS,
            *RECORD_PATH,
            "newton_residual",
        ]
        self.escalated = False  # switched to more Newton iterations (see _escalate)
        self._out_idx = [model.output_names.index(k) for k in RECORD_OUTPUTS]
        self._path_idx = [model.path_names.index(k) for k in RECORD_PATH]
        self._build()

    # ------------------------------------------------------------------ symbolic pieces
    def _select(self) -> np.ndarray:
        S = np.zeros((self.nx, len(self.model.controls)))
        idx = self.model.sim_states.index
        S[idx["delta_rate"], 0] = 1.0
        for i, c in enumerate(CORNERS):
            S[idx[f"kappa_{c}"], 1 + i] = 1.0
        return S

    def _observe(self, x: Any, wg: Any) -> tuple[Any, ...]:
        model = self.model
        q, qs = track_data(self.surface, x[0])
        u0 = ca.DM.zeros(len(model.controls))
        k1free, w1, r1 = self.stage.fn(x, u0, q, qs, wg)
        out = model.outputs_fn(self.stage.ocp_x(x), w1[3:], u0, q, qs, model.parameters)
        return q, qs, k1free, w1, r1, out

    def _targets(self, t: Any, x: Any, out: Any) -> Any:
        state = {n: x[i] for i, n in enumerate(self.state_names)}
        outputs = {n: out[i] for i, n in enumerate(self.model.output_names)}
        tg = self._complete(self.driver.targets(t, state, outputs))
        return ca.vertcat(*[tg[k] for k in self.actuator.target_names])

    def _complete(self, tg: dict[str, Any]) -> dict[str, Any]:
        """The driver's targets with the optional feed-forward ones set to zero when absent."""
        missing = [k for k in self.actuator.required if k not in tg]
        if missing:
            raise ConfigError(
                f"driver {type(self.driver).__name__} returned no '{missing[0]}'",
                expected="targets " + ", ".join(self.actuator.required),
            )
        return {**dict.fromkeys(self.actuator.optional, 0.0), **tg}

    def _controls(self, x: Any, out: Any, T: Any) -> tuple[Any, Any]:
        names = self.model.output_names

        def pick(prefix: str) -> Any:
            return ca.vertcat(*[out[names.index(f"{prefix}_{c}")] for c in CORNERS])

        u, kref = self.actuator.fn(x, pick("fz"), pick("fx"), pick("contact_vx"), T)
        return u, kref

    def _record(self, t: Any, x: Any, u: Any, T: Any, kref: Any, out: Any, q: Any, qs: Any, w1: Any, res: Any) -> Any:
        model = self.model
        path = model.path_fn(self.stage.ocp_x(x), w1[3:], u, ca.vertcat(q, qs), model.parameters)
        return ca.vertcat(
            t,
            x,
            u,
            T,
            kref,
            *[out[i] for i in self._out_idx],
            *[path[i] for i in self._path_idx],
            res,
        )

    def _advance(self, x: Any, u: Any, k1free: Any, w1: Any, h: float) -> tuple[Any, Any, Any]:
        f = self.stage.fn
        S = ca.DM(self._select())
        k1 = k1free + ca.mtimes(S, u)

        def ev(xi: Any, wg: Any) -> tuple[Any, Any, Any]:
            q, qs = track_data(self.surface, xi[0])
            return f(xi, u, q, qs, wg)

        k2, w2, r2 = ev(x + 0.5 * h * k1, w1)
        k3, w3, r3 = ev(x + 0.5 * h * k2, w2)
        k4, w4, r4 = ev(x + h * k3, w3)
        return x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4), w4, ca.mmax(ca.vertcat(r2, r3, r4))

    def _build(self) -> None:
        opts = self.options
        h = float(opts.step)
        nt = len(self.actuator.target_names)
        X = ca.MX.sym("x", self.nx)
        WG = ca.MX.sym("wg", 7)
        Tm = ca.MX.sym("t")
        Text = ca.MX.sym("targets", nt)
        q, qs, k1free, w1, r1, out = self._observe(X, WG)
        self.observe_fn = ca.Function("sim_observe", [X, WG], [w1, out])
        symbolic = bool(getattr(self.driver, "symbolic", False))
        T = self._targets(Tm, X, out) if symbolic else Text
        u, kref = self._controls(X, out, T)
        self.symbolic = symbolic
        ins = [X, WG, Tm] if symbolic else [X, WG, Tm, Text]
        if opts.method == "rk4":
            xn, w4, r = self._advance(X, u, k1free, w1, h)
            rec = self._record(Tm, X, u, T, kref, out, q, qs, w1, ca.fmax(r1, r))
            carry = ca.vertcat(xn, w4, Tm + h)
            step = ca.Function("sim_step", [ca.vertcat(X, WG, Tm), *ins[3:]], [carry, rec])
            if symbolic:
                steps = max(1, round(opts.chunk_time / h))
                fn = step.mapaccum("sim_chunk", steps)
                self.steps_per_call = steps
            else:
                fn = step
                self.steps_per_call = 1
            self.step_fn = compiled(fn) if opts.jit else fn
            self._fast = self._buffer(self.step_fn) if symbolic else None
        else:
            rec = self._record(Tm, X, u, T, kref, out, q, qs, w1, r1)
            ctrl = ca.Function("sim_control", ins, [u, w1, rec])
            self.control_fn = compiled(ctrl) if opts.jit else ctrl
            tol = float(opts.idas_tolerance)
            self.idas = idas_integrator(self.stage, self.surface, h, {"abstol": tol, "reltol": tol})
            self.steps_per_call = 1

    @staticmethod
    def _buffer(fn: ca.Function) -> tuple[Any, Any, np.ndarray, list[np.ndarray]] | None:
        """Zero-copy numeric calls of a one-input Function (``Function.buffer``): inputs and outputs are
        numpy arrays, no DM conversion per chunk. ``None`` when an output is sparse."""
        if fn.n_in() != 1 or not all(fn.sparsity_out(i).is_dense() for i in range(fn.n_out())):
            return None
        try:
            buf, call = fn.buffer()
        except (AttributeError, RuntimeError):
            return None
        arg = np.zeros(fn.nnz_in(0))
        res = [np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())]
        buf.set_arg(0, memoryview(arg))
        for i, r in enumerate(res):
            buf.set_res(i, memoryview(r))
        return buf, call, arg, res

    # ------------------------------------------------------------------ running
    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """State at the start (``start_s``, ``start_n``, ``start_speed``; side speed, steer, heading and yaw
        rate of steady cornering there, :mod:`racesim.sim.trim`, or the driver's own start state) and
        consistent loads."""
        opts = self.options
        idx = self.model.sim_states.index
        x = np.zeros(self.nx)
        x[idx["s"]] = opts.start_s
        x[idx["u"]] = opts.start_speed
        x[idx["n"]] = opts.start_n
        q = np.asarray(self.surface.local_data(opts.start_s)).ravel()
        oz = q[self.model.local_names.index("Omega_z")]
        x[idx["omega_z"]] = oz * opts.start_speed / (1 - opts.start_n * oz)
        # a driver that follows a recorded lap (Replay) starts on it: its state at start_s
        start = getattr(self.driver, "initial_state", None)
        given = dict(start(float(opts.start_s)) or {}) if callable(start) else {}
        for name, value in given.items():
            if name in idx and name != "s":
                x[idx[name]] = value
        m_g = self.model.car.chassis.mass * self.model.car.chassis.g
        w = np.r_[0.0, 0.0, 0.0, -np.full(4, m_g / 4)]
        for _ in range(6):
            w = np.asarray(self.observe_fn(x, w)[0]).ravel()
        if not any(name in given for name in TRIMMED):
            # otherwise steady cornering: v, delta, chi, omega_z of the trim (racesim.sim.trim)
            trimmed = Trim(self.stage, self.surface).solve(x, w)
            if trimmed is not None:
                x = trimmed[0]
                for _ in range(3):
                    w = np.asarray(self.observe_fn(x, w)[0]).ravel()
        return x, w

    def _python_targets(self, t: float, x: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        w1, out = self.observe_fn(x, w)
        out = np.asarray(out).ravel()
        state = dict(zip(self.state_names, map(float, x)))
        outputs = dict(zip(self.model.output_names, map(float, out)))
        tg = self._complete(self.driver.targets(t, state, outputs))
        return np.array([float(tg[k]) for k in self.actuator.target_names]), np.asarray(w1).ravel()

    def _chunk(self, x: np.ndarray, w: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Advance ``steps_per_call`` steps: rows (n x columns) and the new state, loads, time."""
        h = float(self.options.step)
        if self.options.method == "rk4":
            carry0 = np.r_[x, w, t]
            if self._fast is not None:
                _, call, arg, (carry_out, rec_out) = self._fast
                arg[:] = carry0
                call()
                carry = carry_out[-len(carry0) :].copy()  # column-major: the last step's carry
                rows = rec_out.reshape(-1, len(self.columns)).copy()
                return rows, carry[: self.nx], carry[self.nx : self.nx + 7], float(carry[-1])
            if self.symbolic:
                carry, rec = self.step_fn(carry0)
                carry = carry.full()[:, -1]
            else:
                T, _ = self._python_targets(t, x, w)
                carry, rec = self.step_fn(carry0, T)
                carry = carry.full().ravel()
            rows = rec.full().T.reshape(-1, len(self.columns))
            return rows, carry[: self.nx], carry[self.nx : self.nx + 7], float(carry[-1])
        ins = [x, w, t] if self.symbolic else [x, w, t, self._python_targets(t, x, w)[0]]
        u, w1, rec = self.control_fn(*ins)
        w1 = np.asarray(w1).ravel()
        try:
            res = self.idas(x0=x, z0=w1, p=u)
            xn = np.asarray(res["xf"]).ravel()
            wn = np.asarray(res["zf"]).ravel()
        except RuntimeError:
            xn = np.full(self.nx, np.nan)
            wn = w1
        return np.asarray(rec).T.reshape(1, -1), xn, wn, t + h

    def _unconverged(self, rows: np.ndarray) -> bool:
        """Finite rows whose load solve did not converge within the Newton iterations."""
        r = rows[:, self.columns.index("newton_residual")]
        return bool(np.all(np.isfinite(rows)) and np.max(r) > _events.RESIDUAL_LIMIT)

    def _escalate(self) -> bool:
        """Switch, for the rest of the run, to steps with 3x the Newton iterations (built when first needed):
        a fast transient (a hard start, a spin) moves the loads further per step than the warm-started
        iterations follow. ``False`` when already escalated (a failure then is a real one)."""
        n = int(self.options.newton_iterations)
        if self.escalated or n >= 20:
            return False
        other = Simulator(
            self.model, self.driver, attrs.evolve(self.options, newton_iterations=min(20, 3 * n)), self.actuator.params
        )
        for name in ("stage", "observe_fn", "step_fn", "_fast", "control_fn", "idas", "steps_per_call"):
            if hasattr(other, name):
                setattr(self, name, getattr(other, name))
        self.escalated = True
        return True

    def run(
        self,
        *,
        should_stop: Callable[[], bool] | None = None,
        progress: Callable[[float, float, int], None] | None = None,
        x0: np.ndarray | None = None,
    ) -> SimResult:
        """Simulate ``laps`` laps (or ``max_time``); stop on the configured events or when ``should_stop()``."""
        opts = self.options
        h = float(opts.step)
        if x0 is None:
            x, w = self.initial_state()
        else:
            x = np.asarray(x0, float)
            w = np.r_[0.0, 0.0, 0.0, -np.full(4, self.model.car.chassis.mass * self.model.car.chassis.g / 4)]
            for _ in range(6):
                w = np.asarray(self.observe_fn(x, w)[0]).ravel()
        detector = _events.EventDetector(self, x[0])
        keep_every = max(1, round(opts.output_interval / h)) if opts.output_interval > 0 else 1
        kept: list[np.ndarray] = []
        t = 0.0
        count = 0
        wall0 = _time.perf_counter()
        next_progress = opts.progress_interval
        complete, reason = True, "max_time"
        last_row = None
        while True:
            if should_stop is not None and should_stop():
                complete, reason = False, "interrupted"
                break
            if t >= opts.max_time - 1e-12:
                break
            rows, xn, wn, tn = self._chunk(x, w, t)
            if self._unconverged(rows) and self._escalate():
                rows, xn, wn, tn = self._chunk(x, w, t)  # the same chunk with more Newton iterations
            stop_at, why = detector.scan(rows, xn)
            if stop_at is not None:
                rows = rows[: stop_at + 1]
            idx = np.arange(count, count + len(rows))
            sel = rows[idx % keep_every == 0]
            if len(sel):
                kept.append(sel)
            last_row = rows[-1]
            count += len(rows)
            if stop_at is not None:
                reason = why
                t = float(rows[-1, 0])
                break
            x, w, t = xn, wn, tn
            if progress is not None and opts.progress_interval > 0 and t >= next_progress:
                progress(t, float(x[0]), len(detector.crossings))
                next_progress += opts.progress_interval
        wall = _time.perf_counter() - wall0
        if last_row is not None and (not kept or kept[-1][-1, 0] != last_row[0]):
            kept.append(last_row[None, :])
        data = np.vstack(kept) if kept else np.zeros((0, len(self.columns)))
        return SimResult(
            columns=list(self.columns),
            data=data,
            events=detector.events,
            lap_times=detector.lap_times(),
            complete=complete,
            stop_reason=reason,
            wall_s=wall,
            sim_time=t,
            final_state=np.asarray(x, float),
        )
