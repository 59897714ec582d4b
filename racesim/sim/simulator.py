"""The forward simulator: driver -> actuator -> model step, events, laps (issue [G]).

A :class:`Simulator` holds one :class:`~racesim.sim.step.CompiledStep` (the Functions that observe
and advance the model with the driver, and the layout of the recorded rows), starts the car in a
steady state (:mod:`racesim.sim.trim`), advances chunk by chunk, finds events on the recorded rows
(:mod:`racesim.sim.events`) and swaps its step for one with more Newton iterations when the loads
stop following a fast transient.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable
from typing import Any

import attrs
import numpy as np

from racesim.core.errors import ConfigError
from racesim.model.actuator import Actuator, ActuatorParams
from racesim.sim import events as _events
from racesim.sim.options import SimulationOptions
from racesim.sim.step import N_CARRIED_LOADS, RECORD_OUTPUTS, RECORD_PATH, CompiledStep
from racesim.sim.trim import TRIMMED, Trim

__all__ = ["RECORD_OUTPUTS", "RECORD_PATH", "SimResult", "Simulator"]

#: Most Newton iterations an escalated step uses.
MAX_NEWTON_ITERATIONS = 20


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
    #: units of the columns the model declares (column name -> units)
    units: dict[str, str] = attrs.field(factory=dict)

    def column(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]

    @property
    def real_time_factor(self) -> float:
        return self.sim_time / self.wall_s if self.wall_s > 0 else float("inf")


class Simulator:
    """Builds the compiled step for one model, driver and options; :meth:`run` simulates."""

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
        self.actuator = Actuator(model, actuator, mode=driver.longitudinal)
        driver.actuator = self.actuator.params  # the pedal map drivers may invert
        driver.reset(model, model.surface)
        self.step = CompiledStep(model, driver, self.actuator, self.options)
        self.state_names = self.step.state_names
        self.nx = self.step.nx
        self.columns = self.step.columns

    @property
    def stage(self) -> Any:
        """The stage solver of the current step (loads and accelerations at a state)."""
        return self.step.stage

    @property
    def escalated(self) -> bool:
        """Whether the run switched to a step with more Newton iterations (see :meth:`_escalate`)."""
        return self.step.newton_iterations > int(self.options.newton_iterations)

    def _settle(self, x: np.ndarray, w: np.ndarray, passes: int) -> np.ndarray:
        """Loads at ``x`` after ``passes`` warm-started observations."""
        for _ in range(passes):
            w = self.step.observe(x, w)[0]
        return w

    def _static_loads(self) -> np.ndarray:
        """Zero accelerations and a quarter of the weight on each wheel (N, negative: the road pushes up)."""
        m_g = self.model.car.chassis.mass * self.model.car.chassis.g
        return np.r_[np.zeros(N_CARRIED_LOADS - 4), -np.full(4, m_g / 4)]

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
        w = self._settle(x, self._static_loads(), 6)
        if not any(name in given for name in TRIMMED):
            # otherwise steady cornering: v, delta, chi, omega_z of the trim (racesim.sim.trim)
            trimmed = Trim(self.stage, self.surface).solve(x, w)
            if trimmed is not None:
                x = trimmed[0]
                w = self._settle(x, w, 3)
        return x, w

    def _unconverged(self, rows: np.ndarray) -> bool:
        """Finite rows whose load solve did not converge within the Newton iterations."""
        r = rows[:, self.columns.index("newton_residual")]
        return bool(np.all(np.isfinite(rows)) and np.max(r) > _events.RESIDUAL_LIMIT)

    def _escalate(self) -> bool:
        """Swap in, for the rest of the run, a step with 3x the Newton iterations (built when first needed):
        a fast transient (a hard start, a spin) moves the loads further per step than the warm-started
        iterations follow. ``False`` when already escalated (a failure then is a real one)."""
        n = int(self.options.newton_iterations)
        if self.escalated or n >= MAX_NEWTON_ITERATIONS:
            return False
        self.step = self.step.with_newton_iterations(min(MAX_NEWTON_ITERATIONS, 3 * n))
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
            w = self._settle(x, self._static_loads(), 6)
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
            rows, xn, wn, tn = self.step.chunk(x, w, t)
            if self._unconverged(rows) and self._escalate():
                rows, xn, wn, tn = self.step.chunk(x, w, t)  # the same chunk with more Newton iterations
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
            units=dict(self.step.column_units),
            data=data,
            events=detector.events,
            lap_times=detector.lap_times(),
            complete=complete,
            stop_reason=reason,
            wall_s=wall,
            sim_time=t,
            final_state=np.asarray(x, float),
        )
