"""The simulator's compiled step: one model, driver, actuator and Newton-iteration count, built once.

:class:`CompiledStep` owns the CasADi Functions a run calls (the observation at a state, the RK4
chunk or the IDAS step with its control function) and the layout of the rows they record
(:attr:`CompiledStep.columns`). :class:`~racesim.sim.simulator.Simulator` holds one and swaps it
for a rebuilt one (:meth:`CompiledStep.with_newton_iterations`) when a fast transient needs more
load iterations; nothing else of the simulator changes.

One step of ``h`` seconds:

1. solve the implicit rows at the current state (loads, accelerations;
   :class:`~racesim.model.stepper.StageSolver`) and evaluate the model's named outputs;
2. the driver turns time, state and outputs into targets; the actuator
   (:mod:`racesim.model.actuator`) into the controls ``delta_acc``, ``kappa_rate_*``, held over the step;
3. advance: RK4 (the remaining three stages, loads solved at each) or IDAS over ``h``.

Each RK4 stage takes ``newton_iterations`` Newton iterations (default one) from a predictor of its
loads that is O(h^2) from them: stage 1 starts from the last step's stage-4 loads (solved at a state
O(h^2) from its own); stage 2 (half a step on) from the linear extrapolation ``2 w_1 - w_2'`` of this
step's stage-1 and the last step's stage-2 loads; stages 3 and 4 from the stage before plus the same
difference in the last step (``w_3 = w_2 + (w_3' - w_2')``, ``w_4 = w_3 + (w_4' - w_3')``). The last
step's stage-2 and stage-3 loads ride along in the compiled chunk's carry and, between chunks, in
:class:`CompiledStep` (a chunk started from other loads starts without them: each difference zero).
A stage from 2 to 4 still above :data:`STAGE_RETRY` after its iterations takes them once more, in a
conditional that runs only then (stage 1, as close as before, has no retry: its residual is recorded
and escalates the chunk like any other): a kink in the controls breaks the extrapolation (the replayed optimal Darlington
lap: the onset of braking at 2.0 s and t = 10.8 s, where one iteration left 5.8e-5 and 1.3e-3).
``bench/bench_sim.py`` at the default 5 ms (2026-12-22, A/B in one hour against two iterations at
stages 2-4 from the stage before and one at stage 1): path following 221-230x real time against
159-187x, the replay 192-207x against 174-181x, the laps the same to 5e-11 s, the largest residual
1.0e-8 against 1.2e-8. At 20 ms the replay retries more often: 272-451x over two runs.

A driver with ``symbolic = True`` is compiled into the step and ``chunk_time / h`` steps run in one
``mapaccum`` call; otherwise the driver is called from Python every step.
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.chassis import CORNERS
from racesim.core.errors import ConfigError
from racesim.model.actuator import Actuator
from racesim.model.stepper import StageSolver, idas_integrator, track_data
from racesim.sim.compile import compiled
from racesim.sim.options import SimulationOptions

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

#: Loads carried between steps: three accelerations and four vertical loads (N).
N_CARRIED_LOADS = 7
#: a stage whose scaled load residual is above this after its iterations takes them once more (far below
#: the failure limit, racesim.sim.events.RESIDUAL_LIMIT = 1e-4: a run's loads as tight as with two
#: iterations from the stage before)
STAGE_RETRY = 1e-8


class CompiledStep:
    """The Functions that observe and advance one model with one driver (``options.method``: rk4 or idas).

    ``columns`` names what a recorded row holds: time, the states, the controls, the driver's targets,
    the reference slips, :data:`RECORD_OUTPUTS`, :data:`RECORD_PATH` and the Newton residual.
    """

    def __init__(self, model: Any, driver: Any, actuator: Actuator, options: SimulationOptions) -> None:
        self.model = model
        self.surface = model.surface
        self.driver = driver
        self.actuator = actuator
        self.options = options
        self.newton_iterations = int(options.newton_iterations)
        #: the Newton solve of every RK4 stage, each started from its predictor (module docstring)
        self.stage = StageSolver(model, self.newton_iterations)
        self.state_names = list(model.sim_states.names)
        self.nx = len(self.state_names)
        self.columns = [
            "time",
            *self.state_names,
            *model.controls.names,
            *(f"target_{k}" for k in actuator.target_names),
            *(f"kappa_ref_{c}" for c in CORNERS),
            *RECORD_OUTPUTS,
            *RECORD_PATH,
            "newton_residual",
        ]
        #: units of the recorded columns the model declares (time, states, controls, slips, outputs)
        self.column_units = {
            "time": "s",
            **{v.name: v.units for v in (*model.sim_states, *model.controls)},
            **{f"kappa_ref_{c}": "-" for c in CORNERS},
            **{k: model.outputs[k].units for k in RECORD_OUTPUTS},
        }
        self._out_idx = [model.outputs.index[k] for k in RECORD_OUTPUTS]
        self._path_idx = [model.path_names.index(k) for k in RECORD_PATH]
        self.symbolic = bool(getattr(driver, "symbolic", False))
        self.step_fn: ca.Function | None = None
        self.control_fn: ca.Function | None = None
        self.idas: ca.Function | None = None
        #: the same step without the consistent initialisation: taken when that fails
        self.idas_retry: ca.Function | None = None
        self._fast: tuple[Any, Any, np.ndarray, list[np.ndarray]] | None = None
        #: the last step's stage-2 and stage-3 loads after a chunk, keyed by the stage-4 loads it returned
        #: (the last two chunks: a chunk taken again starts from the loads before the one that failed)
        self._history: dict[bytes, np.ndarray] = {}
        self._build()

    def with_newton_iterations(self, iterations: int) -> CompiledStep:
        """The same step rebuilt with ``iterations`` Newton iterations on the loads (sharing the load history)."""
        step = CompiledStep(
            self.model, self.driver, self.actuator, attrs.evolve(self.options, newton_iterations=int(iterations))
        )
        step._history = self._history
        return step

    # ------------------------------------------------------------------ numeric calls
    def observe(self, x: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Loads ``w`` solved at state ``x`` (warm-started from ``w``) and the model's outputs there."""
        w1, out = self.observe_fn(x, w)
        return np.asarray(w1).ravel(), np.asarray(out).ravel()

    def targets(self, t: float, x: np.ndarray, w: np.ndarray) -> np.ndarray:
        """The driver's targets at time ``t`` (s), called from Python (a driver that is not symbolic)."""
        _, out = self.observe(x, w)
        state = dict(zip(self.state_names, map(float, x)))
        outputs = dict(zip(self.model.outputs.names, map(float, out)))
        tg = self._complete(self.driver.targets(t, state, outputs))
        return np.array([float(tg[k]) for k in self.actuator.target_names])

    def chunk(self, x: np.ndarray, w: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Advance ``steps_per_call`` steps: rows (n x columns) and the new state, loads and time (s)."""
        h = float(self.options.step)
        nl = N_CARRIED_LOADS
        if self.options.method == "rk4":
            w = np.asarray(w, dtype=float)
            history = self._history.get(w.tobytes())
            carry0 = np.r_[x, w, np.tile(w, 2) if history is None else history, t]
            if self._fast is not None:
                _, call, arg, (carry_out, rec_out) = self._fast
                arg[:] = carry0
                call()
                carry = carry_out[-len(carry0) :].copy()  # column-major: the last step's carry
                rows = rec_out.reshape(-1, len(self.columns)).copy()
            else:
                if self.symbolic:
                    carry, rec = self.step_fn(carry0)
                    carry = carry.full()[:, -1]
                else:
                    carry, rec = self.step_fn(carry0, self.targets(t, x, w))
                    carry = carry.full().ravel()
                rows = rec.full().T.reshape(-1, len(self.columns))
            wn = carry[self.nx : self.nx + nl]
            self._remember(wn, carry[self.nx + nl : self.nx + 3 * nl])
            return rows, carry[: self.nx], wn, float(carry[-1])
        ins = [x, w, t] if self.symbolic else [x, w, t, self.targets(t, x, w)]
        u, w1, rec = self.control_fn(*ins)
        w1 = np.asarray(w1).ravel()
        xn, wn = np.full(self.nx, np.nan), w1  # both failed: the run stops on the NaN state
        for integrator in (self.idas, self.idas_retry):
            try:
                res = integrator(x0=x, z0=w1, p=u)
            except RuntimeError:
                continue
            xn, wn = np.asarray(res["xf"]).ravel(), np.asarray(res["zf"]).ravel()
            break
        return np.asarray(rec).T.reshape(1, -1), xn, wn, t + h

    def _remember(self, w: np.ndarray, history: np.ndarray) -> None:
        """Keep the stage-2 and stage-3 loads of the step that ended on ``w`` (the last two chunks')."""
        while len(self._history) >= 2:
            del self._history[next(iter(self._history))]
        self._history[w.tobytes()] = history.copy()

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
        k1free, w1, r1, out = self.stage.observe_fn(x, u0, q, qs, wg)
        return q, qs, k1free, w1, r1, out

    def _targets(self, t: Any, x: Any, out: Any) -> Any:
        state = {n: x[i] for i, n in enumerate(self.state_names)}
        outputs = self.model.outputs.unpack(out)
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
        index = self.model.outputs.index

        def pick(prefix: str) -> Any:
            return ca.vertcat(*[out[index[f"{prefix}_{c}"]] for c in CORNERS])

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

    def _advance(self, x: Any, u: Any, k1free: Any, w1: Any, last: Any, h: float) -> tuple[Any, Any, Any, Any]:
        """RK4 over ``h`` from ``x``; ``last`` holds the last step's stage-2, -3 and -4 loads (the predictors'
        differences, module docstring). Returns the new state, the stage-4 loads, this step's stage-2 and
        stage-3 loads and the largest residual of stages 2-4."""
        f = self.stage.fn
        S = ca.DM(self._select())
        k1 = k1free + ca.mtimes(S, u)
        nl = N_CARRIED_LOADS
        w2_last, w3_last, w4_last = last[:nl], last[nl : 2 * nl], last[2 * nl :]

        retry = self._retry()

        def ev(xi: Any, wg: Any) -> tuple[Any, Any, Any]:
            q, qs = track_data(self.surface, xi[0])
            k, w, r = f(xi, u, q, qs, wg)
            return tuple(retry(r > STAGE_RETRY, xi, u, q, qs, k, w, r))

        k2, w2, r2 = ev(x + 0.5 * h * k1, 2 * w1 - w2_last)
        k3, w3, r3 = ev(x + 0.5 * h * k2, w2 + (w3_last - w2_last))
        k4, w4, r4 = ev(x + h * k3, w3 + (w4_last - w3_last))
        xn = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        return xn, w4, ca.vertcat(w2, w3), ca.mmax(ca.vertcat(r2, r3, r4))

    def _retry(self) -> ca.Function:
        """``(c, x, u, q, q_s, xdot, w, res)``: the stage's iterations once more from ``w`` when ``c``, else
        ``(xdot, w, res)`` as they are; a conditional, so the iterations run only when ``c``."""
        f = self.stage.fn
        ins = [f.mx_in(i) for i in range(f.n_in() - 1)]
        k, w, r = ca.MX.sym("xdot", f.sparsity_out(0)), ca.MX.sym("w", f.sparsity_out(1)), ca.MX.sym("r")
        again = ca.Function("stage_again", [*ins, k, w, r], f(*ins, w))
        keep = ca.Function("stage_keep", [*ins, k, w, r], [k, w, r])
        return ca.Function.if_else("stage_retry", again, keep)

    def _build(self) -> None:
        opts = self.options
        h = float(opts.step)
        nt = len(self.actuator.target_names)
        X = ca.MX.sym("x", self.nx)
        WG = ca.MX.sym("wg", N_CARRIED_LOADS)
        Tm = ca.MX.sym("t")
        Text = ca.MX.sym("targets", nt)
        q, qs, k1free, w1, r1, out = self._observe(X, WG)
        self.observe_fn = ca.Function("sim_observe", [X, WG], [w1, out])
        symbolic = self.symbolic
        T = self._targets(Tm, X, out) if symbolic else Text
        u, kref = self._controls(X, out, T)
        ins = [X, WG, Tm] if symbolic else [X, WG, Tm, Text]
        if opts.method == "rk4":
            W23 = ca.MX.sym("w23", 2 * N_CARRIED_LOADS)  # the last step's stage-2 and stage-3 loads
            xn, w4, w23, r = self._advance(X, u, k1free, w1, ca.vertcat(W23, WG), h)
            rec = self._record(Tm, X, u, T, kref, out, q, qs, w1, ca.fmax(r1, r))
            carry = ca.vertcat(xn, w4, w23, Tm + h)
            step = ca.Function("sim_step", [ca.vertcat(X, WG, W23, Tm), *ins[3:]], [carry, rec])
            if symbolic:
                steps = max(1, round(opts.chunk_time / h))
                fn = step.mapaccum("sim_chunk", steps)
                self.steps_per_call = steps
            else:
                fn = step
                self.steps_per_call = 1
            self.step_fn = compiled(fn) if opts.jit else fn
            self._fast = _buffer(self.step_fn) if symbolic else None
        else:
            rec = self._record(Tm, X, u, T, kref, out, q, qs, w1, r1)
            ctrl = ca.Function("sim_control", ins, [u, w1, rec])
            self.control_fn = compiled(ctrl) if opts.jit else ctrl
            tol = float(opts.idas_tolerance)
            self.idas = idas_integrator(self.stage, self.surface, h, {"abstol": tol, "reltol": tol})
            # a step whose consistent initialisation fails (the replayed optimal Darlington lap at t = 2 s: IDAS's
            # line search stalls) is taken again from the last step's loads, which are consistent already
            self.idas_retry = idas_integrator(
                self.stage, self.surface, h, {"abstol": tol, "reltol": tol, "calc_ic": False}
            )
            self.steps_per_call = 1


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
