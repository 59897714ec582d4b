"""Built-in optimal-control backend ``casadi_lgr``: LGR collocation, CasADi, IPOPT + MUMPS.

Usage::

    backend = CasadiLGR(problem, transcription=Radau(degree=3, intervals=500),
                        refinement=MeshRefinement(tol=1e-4), options={"ipopt.max_iter": 500},
                        progress=print)
    sol = backend.solve(InitialGuess(s_grid, {"v": v_qss, ...}))
    sol2 = backend.solve(warm_start=sol, parameters=p_new)   # same NLP, new car data

Constructor switches: ``expand`` (interval function to SX, default True), ``derivatives``
(``"interval"``: explicit per-interval Jacobian/Hessian scattered into the NLP, default; ``"casadi"``:
CasADi AD of the mapped graph), ``jit`` (compile the interval functions with gcc, cached by content
hash in ``$RACESIM_CACHE_DIR/ocp``; about 2.5x faster derivative evaluation, off by default),
``warm_duals`` (reuse the multipliers of a warm start: as they are on the same mesh, moved by
``racesim.ocp.duals`` to another), ``mesh`` (explicit Mesh, e.g. non-uniform or mixed degree,
instead of the transcription's uniform one), ``coarse_intervals`` (continuation of a cold start: a
number or an increasing list of numbers of uniform intervals; the first is solved from the guess, each
next one from the one before, and the mesh from the last; levels not below the mesh's intervals are
skipped; 0 or an empty list, the default here, turns it off), ``continuation`` (explicit continuation
meshes instead, e.g. graded like the mesh). A continuation level is capped at
:data:`CONTINUATION_MAX_ITER` iterations; one that does not converge hands on its last iterate when that
is less infeasible than its start (without multipliers), else its own start. Each pass is announced on
``progress`` with its mesh and NLP size (``-- continuation 1 of 2: 60 intervals (180 points): ...``).

Options are CasADi ``nlpsol`` options (IPOPT ones prefixed ``ipopt.``) merged over
:data:`IPOPT_DEFAULTS`; a cold start adds :data:`COLD_START_OPTIONS`, warm starts :data:`WARM_START_OPTIONS` (with duals, on the same mesh
or moved to a new one) or :data:`PRIMAL_START_OPTIONS` (primal only, when the earlier solution has
no multipliers), both overridable by the caller.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np

from racesim.core import interrupts
from racesim.ocp.backend import OCPBackend
from racesim.ocp.duals import transfer_duals
from racesim.ocp.guess import InitialGuess, guess_on_mesh
from racesim.ocp.mesh import Mesh, Radau, continuation_levels
from racesim.ocp.problem import LapProblem
from racesim.ocp.refine import MeshRefinement, interval_errors, refine_mesh
from racesim.ocp.run import STALLED, run_nlpsol
from racesim.ocp.solution import OCPSolution, interpolate
from racesim.ocp.transcription import LGRTranscription

#: IPOPT defaults: MUMPS, exact Hessian; pivot order 6 (QAMD) was 15-25 % faster than the automatic
#: choice at >= 1000 intervals in the feasibility probe; on the lap problem at 500 intervals METIS (5)
#: and PORD (4) took 119 iterations from the same start, AMD (0), QAMD and automatic 86-89
IPOPT_DEFAULTS: dict[str, Any] = {
    "ipopt.linear_solver": "mumps",
    "ipopt.hessian_approximation": "exact",
    "ipopt.mumps_pivot_order": 6,
    "ipopt.tol": 1e-8,
    "ipopt.acceptable_tol": 1e-6,
    "ipopt.acceptable_iter": 10,
    "ipopt.max_iter": 3000,
    "ipopt.print_level": 5,
    "ipopt.sb": "yes",
    "print_time": False,
}

#: warm start with primal and dual values: the same mesh after a set-up change, or another mesh with
#: the multipliers moved to it (racesim.ocp.duals). Start the adaptive barrier at the given iterate
#: and keep it there. k_rl +5 % at 500 intervals: 17 iterations (93 with ``mu_init = 1e-3`` and the
#: monotone barrier); 60 -> 500 intervals: 86 (154 from the primal values alone).
WARM_START_OPTIONS: dict[str, Any] = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.mu_strategy": "adaptive",
    "ipopt.mu_init": 1e-3,
    "ipopt.warm_start_bound_push": 1e-6,
    "ipopt.warm_start_slack_bound_push": 1e-6,
    "ipopt.warm_start_mult_bound_push": 1e-6,
}

#: primal-only start from an earlier solution on another mesh (one without multipliers): the adaptive
#: barrier (Nocedal-Waechter-Waltz quality function) from ``mu_init = 1e-3``. The monotone barrier
#: crawled from such a start with the Hessian regularised at nearly every iteration: 60 -> 150
#: intervals took 385 iterations monotone and 81 adaptive; 60 -> 500, 154.
PRIMAL_START_OPTIONS: dict[str, Any] = {"ipopt.mu_strategy": "adaptive", "ipopt.mu_init": 1e-3}

#: cold start (from a guess): IPOPT's adaptive barrier (Nocedal-Waechter-Waltz quality function) from the
#: default mu_init. On road courses the monotone barrier spent 140-170 iterations at mu = 0.1, the Hessian
#: regularised by up to 1e8, before the iterate became feasible; the adaptive one took 40-60 (Spielberg,
#: 237 and 300 intervals, from the quasi-steady guess on the least-curvature line). Its barrier is capped at
#: the initial 0.1: uncapped (1e5) it rose to 6e4 on Austin and the Hessian needed 1e8 of regularisation,
#: the iterate crawling; capped, the same start was feasible after 120 iterations
COLD_START_OPTIONS: dict[str, Any] = {"ipopt.mu_strategy": "adaptive", "ipopt.mu_max": 0.1}
#: cold start on the first level of a continuation ladder (a coarse mesh, solved only to start the next):
#: IPOPT's own monotone barrier. On Darlington (60 then 120 intervals, then 500, curved) the adaptive barrier
#: took 225 + 59 + 187 iterations, 90.6 s in all, to J 29.3802; the monotone one 199 + 75 + 23, 18.9 s, to
#: J 29.3214: its coarse optimum is one from which the fine mesh converges in a few iterations. On the flat
#: surface it is slower (66.6 s against 36.2 s: 375 iterations on the 60-interval level against 309)
COARSE_COLD_START_OPTIONS: dict[str, Any] = {"ipopt.mu_strategy": "monotone"}
#: ``cold_barrier`` values: ``auto`` is monotone on a continuation level, adaptive on the full mesh
COLD_BARRIERS = ("auto", "adaptive", "monotone")

#: iteration limit of a continuation level: it only makes a start for the next mesh, so a level that has
#: not converged by then hands its best iterate on instead of spending the solve's whole limit (a
#: 60-interval level on a 4.3 km road course ran 1500 iterations at a constraint violation near 1)
CONTINUATION_MAX_ITER = 400

#: constraint violation (scaled, order-one units: :meth:`LGRTranscription.violation`) at which an iterate
#: counts as feasible, a start for the restart after a breakdown
FEASIBLE_VIOLATION = 1e-4
#: a solve that breaks down (:data:`BREAKDOWNS`) after passing through feasible iterates is started again, with
#: their multipliers, from the one of lowest cost, for at most this many iterations (a breakdown with no
#: feasible iterate is solved again from the guess with :data:`RESTART_OPTIONS`). On Silverstone
#: (5.9 km, 310 intervals) the cold start had settled to J 136.34 by iteration 413, its iterates
#: feasible one step and 0.6 off the next around a fast S-bend; from the best of them the warm
#: start converged in 181 iterations (J 136.306); an earlier run of the same solve wandered at
#: mu = 1e-3 to ``Infeasible_Problem_Detected`` after 1089 iterations.
RESTART_MAX_ITER = 1000
#: IPOPT options of a restart from the guess after a breakdown with no feasible iterate: the adaptive barrier
#: never falls back to its monotone mode. The breakdowns came after that fallback (the barrier parameter
#: raised from 1e-5 back to 1e-3 and held there, where IPOPT wandered with huge steps and watchdog
#: iterations until it declared the problem infeasible): Sakhir (5.4 km) broke down after 1068
#: iterations, and in the free mode the same cold start converged in 547 (J 131.738, lap 131.59 s).
RESTART_OPTIONS: dict[str, Any] = {"ipopt.adaptive_mu_globalization": "never-monotone-mode"}
#: the solver statuses that count as a breakdown, after which :data:`RESTART_MAX_ITER` applies (an iteration
#: or time limit is the user's budget, not a breakdown: no restart after it)
BREAKDOWNS = ("Infeasible_Problem_Detected", "Restoration_Failed", "Search_Direction_Becomes_Too_Small",
              "Diverging_Iterates", "Error_In_Step_Computation", "Invalid_Number_Detected", STALLED)  # fmt: skip


class CasadiLGR(OCPBackend):
    """LGR collocation of the lap problem solved by a CasADi ``nlpsol`` plug-in (IPOPT by default)."""

    key: ClassVar[str] = "casadi_lgr"
    #: the nlpsol plug-in; subclasses may use another solver shipped with CasADi
    nlp_solver: ClassVar[str] = "ipopt"

    def __init__(
        self,
        problem: LapProblem,
        *,
        transcription: Radau | None = None,
        refinement: MeshRefinement | None = None,
        options: Mapping[str, Any] | None = None,
        progress: Callable[[str], None] | None = None,
        expand: bool = True,
        warm_duals: bool = True,
        mesh: Mesh | None = None,
        jit: bool = False,
        derivatives: str = "interval",
        coarse_intervals: int | Sequence[int] = 0,
        continuation: Sequence[Mesh] | None = None,
        cold_barrier: str = "auto",
    ) -> None:
        super().__init__(problem, transcription=transcription, refinement=refinement, options=options,
                         progress=progress)  # fmt: skip
        self.expand = expand
        self.warm_duals = warm_duals
        self.jit = jit
        if derivatives not in ("interval", "casadi"):
            raise ValueError(f"derivatives must be 'interval' or 'casadi', not {derivatives!r}")
        self.derivatives = derivatives
        if cold_barrier not in COLD_BARRIERS:
            raise ValueError(f"cold_barrier must be one of {', '.join(COLD_BARRIERS)}, not {cold_barrier!r}")
        #: IPOPT barrier of a cold start (:data:`COLD_BARRIERS`)
        self.cold_barrier = cold_barrier
        #: continuation of a cold start: uniform interval counts solved in turn before the mesh (empty: off)
        self.coarse_intervals = continuation_levels(coarse_intervals)
        #: explicit continuation meshes (e.g. graded like the mesh), used instead of ``coarse_intervals``
        self.continuation = list(continuation) if continuation is not None else None
        self.mesh = mesh or self.transcription.mesh(problem.length)
        self._nlp: LGRTranscription | None = None
        #: the current transcription's IPOPT instance (``run_nlpsol``'s cache of one), dropped with a change of
        #: mesh: it holds its linear solver's factors until it goes, and builds again in milliseconds
        self._solvers: dict[str, Any] = {}
        #: transcriptions of meshes used before the current one, latest first: the continuation meshes and the
        #: mesh itself, so a second cold solve assembles no NLP
        self._kept: list[LGRTranscription] = []
        #: interval Functions and derivatives by degree, shared by all transcriptions (they do not depend
        #: on the mesh): a new mesh, e.g. a continuation level or a refinement pass, only assembles its NLP
        self._interval_code: dict[str, dict[int, Any]] = {}
        #: build seconds of transcriptions no solve has reported yet (a kept one is not built again)
        self._unreported_build = 0.0
        self._best: dict[str, Any] = {}

    # ----------------------------------------------------------------- options
    def default_options(self) -> dict[str, Any]:
        return dict(IPOPT_DEFAULTS) if self.nlp_solver == "ipopt" else {"print_time": False}

    def cold_options(self, level: bool = False) -> dict[str, Any]:
        """IPOPT options of a cold start: :data:`COARSE_COLD_START_OPTIONS` on a continuation ``level`` unless
        ``cold_barrier`` says otherwise, else :data:`COLD_START_OPTIONS`."""
        if self.nlp_solver != "ipopt":
            return {}
        monotone = self.cold_barrier == "monotone" or (self.cold_barrier == "auto" and level)
        return dict(COARSE_COLD_START_OPTIONS if monotone else COLD_START_OPTIONS)

    def warm_options(self, with_duals: bool) -> dict[str, Any]:
        if self.nlp_solver != "ipopt":
            return {}
        return dict(WARM_START_OPTIONS if with_duals else PRIMAL_START_OPTIONS)

    # ----------------------------------------------------------------- build
    def transcribe(self, mesh: Mesh) -> LGRTranscription:
        """The NLP on ``mesh``: the current one, a kept one (e.g. a continuation mesh's), or a new one."""
        if self._nlp is None or not self._nlp.mesh.same_as(mesh):
            if self._nlp is not None:
                self._kept.insert(0, self._nlp)
            self._solvers = {}
            found = next((i for i, nlp in enumerate(self._kept) if nlp.mesh.same_as(mesh)), None)
            if found is not None:
                self._nlp = self._kept.pop(found)
            else:
                compiled = self.jit and self.derivatives == "interval" and self.nlp_solver in ("ipopt", "sqpmethod")
                self._nlp = LGRTranscription(self.problem, mesh, expand=self.expand, compiled=compiled,
                                             shared=self._interval_code)  # fmt: skip
                self._unreported_build += self._nlp.build_time
            levels = len(self.continuation) if self.continuation is not None else len(self.coarse_intervals)
            del self._kept[max(1, levels) :]
            self.mesh = mesh
        return self._nlp

    def build(self) -> float:
        return self.transcribe(self.mesh).build_time

    def _report_build(self) -> float:
        """Seconds spent building transcriptions since the last solve reported them (0 when all were kept)."""
        seconds, self._unreported_build = self._unreported_build, 0.0
        return seconds

    # ----------------------------------------------------------------- solve
    def solve(
        self,
        guess: InitialGuess | None = None,
        *,
        warm_start: OCPSolution | None = None,
        parameters: np.ndarray | None = None,
    ) -> OCPSolution:
        """Solve from ``guess`` or ``warm_start``; with ``coarse_intervals`` a cold start goes through coarser meshes.

        The returned solution's ``iterations``, ``build_time`` and ``solve_time`` add up every pass
        (continuation, solve, refinement); ``history`` lists the passes one by one.
        """
        p = np.asarray(self.problem.parameters if parameters is None else parameters, dtype=float).reshape(-1)
        history: list[dict[str, Any]] = []
        done: list[OCPSolution] = []  # every pass that ended, the latest last
        try:
            return self._solve_passes(guess, warm_start, p, history, done)
        except KeyboardInterrupt:
            # a signal between IPOPT runs (building the next level's transcription, estimating mesh errors):
            # the latest finished pass is the result, marked interrupted; with none, nothing was computed
            if not done:
                raise
            interrupts.acknowledge()
            self._say("interrupted between passes: the last finished pass is kept")
            last = attrs.evolve(done[-1], status="interrupted", converged=False, incomplete=True)
            return _with_history(last, history)

    def _solve_passes(
        self,
        guess: InitialGuess | None,
        warm_start: OCPSolution | None,
        p: np.ndarray,
        history: list[dict[str, Any]],
        done: list[OCPSolution],
    ) -> OCPSolution:
        """The continuation levels, the solve and the refinement passes of :meth:`solve`; each pass that
        ends is appended to ``done``."""
        ref = self.refinement
        mesh = warm_start.mesh if warm_start is not None and ref is not None else self.mesh
        levels = self.continuation_meshes() if warm_start is None else []
        for number, coarse in enumerate(levels, start=1):
            self._say(f"continuation {number} of {len(levels)}: {self._describe(coarse)}")
            start = self._solve_on(coarse, guess if warm_start is None else None, warm_start, p,
                                   max_iter=CONTINUATION_MAX_ITER, level=True)  # fmt: skip
            history.append(_pass_record(start))
            done.append(start)
            if start.incomplete:
                return _with_history(start, history)
            if not start.converged:
                warm_start = self._after_failed_level(start, warm_start)
                continue
            warm_start = start
        sol: OCPSolution | None = None
        for number in range(ref.max_passes if ref is not None else 1):
            label = "solve" if ref is None else f"refinement pass {number + 1}"
            self._say(f"{label}: {self._describe(mesh)}")
            if sol is None:
                sol = self._solve_on(mesh, guess if warm_start is None else None, warm_start, p)
            else:
                sol = self._solve_on(mesh, None, sol, p)
            history.append(_pass_record(sol))
            done.append(sol)
            if _broke_down(sol):
                if self._best:
                    sol = self._restart_from_best(sol, p, history)
                elif number == 0 and warm_start is None:  # a cold start
                    sol = self._restart_cold(sol, guess, p, history)
                    if _broke_down(sol) and self._best:
                        sol = self._restart_from_best(sol, p, history)  # the free-mode run got feasible first
                done.append(sol)
            if ref is None or sol.incomplete or not sol.converged:
                break
            new = refine_mesh(mesh, sol.interval_errors, ref)
            if new is mesh:
                break
            mesh = new
        assert sol is not None
        return _with_history(sol, history)

    def _restart_from_best(self, failed: OCPSolution, p: np.ndarray, history: list[dict[str, Any]]) -> OCPSolution:
        """The solve of ``failed``'s mesh again, warm from the best feasible iterate its solver passed (with its
        multipliers), for at most :data:`RESTART_MAX_ITER` iterations; ``failed`` if that one did not converge
        either and ended no better."""
        best = self._best
        self._say(
            f"the solve did not converge ({failed.status} after {failed.iterations} iterations): starting again "
            f"from its best feasible iterate (iteration {best['iteration']}, cost {best['f']:.6g}, constraint "
            f"violation {best['violation']:.1e}) with its multipliers"
        )
        start = attrs.evolve(failed, w=best["x"], lam_x=best["lam_x"], lam_g=best["lam_g"])
        again = self._solve_on(failed.mesh, None, start, p, max_iter=RESTART_MAX_ITER)
        return self._better(failed, again, history)

    def _restart_cold(
        self, failed: OCPSolution, guess: InitialGuess | None, p: np.ndarray, history: list[dict[str, Any]]
    ) -> OCPSolution:
        """The cold solve of ``failed``'s mesh again from ``guess`` with IPOPT's barrier kept in its free mode
        (:data:`RESTART_OPTIONS`), for at most :data:`RESTART_MAX_ITER` iterations: after a breakdown that
        never passed a feasible iterate. ``failed`` if that one did not converge either and ended no better."""
        self._say(
            f"the solve did not converge ({failed.status} after {failed.iterations} iterations) and no iterate "
            "was feasible: starting again from the guess, the barrier parameter kept in its free mode"
        )
        again = self._solve_on(failed.mesh, guess, None, p, max_iter=RESTART_MAX_ITER, extra=RESTART_OPTIONS)
        return self._better(failed, again, history)

    def _better(self, failed: OCPSolution, again: OCPSolution, history: list[dict[str, Any]]) -> OCPSolution:
        """The restart ``again`` (recorded in ``history``) unless it ended less feasible than ``failed``."""
        history.append({**_pass_record(again), "restart": True})
        if again.converged or again.incomplete or again.max_violation <= failed.max_violation:
            return again
        self._say("the restart did not converge either; keeping the first solve's last iterate")
        return failed

    def _say(self, line: str) -> None:
        if self.progress is not None:
            self.progress(f"-- {line}")

    def _describe(self, mesh: Mesh) -> str:
        """``N intervals (P points): V variables, C constraints`` of the NLP on ``mesh``."""
        nlp = self.transcribe(mesh)
        return (f"{mesh.intervals} intervals ({mesh.n_collocation} points): {nlp.nw} variables, "
                f"{nlp.ng_total} constraints")  # fmt: skip

    def _after_failed_level(self, failed: OCPSolution, previous: OCPSolution | None) -> OCPSolution | None:
        """The start for the next mesh after a continuation level that did not converge: the best iterate so far.

        That is the failed level's last iterate when it is finite and less infeasible than the point the
        level started from (its multipliers are dropped: they are not those of a solution), else the
        start the level had (the previous level's solution, or None for the guess).
        """
        better = bool(np.all(np.isfinite(failed.w)) and failed.max_violation < failed.start_violation)
        self._say(
            f"continuation on {failed.mesh.intervals} intervals did not converge ({failed.status}, constraint "
            f"violation {failed.max_violation:.2e}, {failed.start_violation:.2e} at its start): the next mesh "
            + ("starts from its last iterate" if better else "starts from where this one started")
        )
        if not better:
            return previous
        failed.lam_x = failed.lam_g = None
        return failed

    def continuation_meshes(self) -> list[Mesh]:
        """The meshes a cold start solves before its mesh: ``continuation``, else uniform ones of
        ``coarse_intervals``, with fewer intervals than the mesh."""
        levels = self.continuation
        if levels is None:
            levels = [Mesh.uniform(self.problem.length, n, self.transcription.degree) for n in self.coarse_intervals]
        return [m for m in levels if m.intervals < self.mesh.intervals]

    def solve_on_mesh(
        self,
        mesh: Mesh,
        *,
        guess: InitialGuess | None = None,
        warm_start: OCPSolution | None = None,
        parameters: np.ndarray | None = None,
    ) -> OCPSolution:
        """One solve on an explicit ``mesh`` (no refinement), from ``guess`` or an earlier solution on any mesh."""
        p = np.asarray(self.problem.parameters if parameters is None else parameters, dtype=float).reshape(-1)
        return self._solve_on(mesh, guess, warm_start, p)

    def _start(
        self, nlp: LGRTranscription, guess: InitialGuess | None, warm: OCPSolution | None, level: bool = False
    ) -> dict[str, Any]:
        if warm is None:
            X, U, Z = guess_on_mesh(self.problem, nlp.mesh, guess)
            return {"x0": nlp.pack(X, U, Z), "options": self.cold_options(level)}
        duals = self.warm_duals and warm.lam_x is not None and warm.lam_g is not None
        if warm.mesh.same_as(nlp.mesh) and warm.w is not None:
            start: dict[str, Any] = {"x0": warm.w}
            if duals:
                start.update(lam_x0=warm.lam_x, lam_g0=warm.lam_g)
        else:
            X = interpolate(warm.mesh, warm.x, nlp.s_nodes, on_nodes=True)
            U = (
                interpolate(warm.mesh, warm.u, nlp.s_col, on_nodes=False)
                if self.problem.nu
                else np.zeros((0, nlp.n_col))
            )
            Z = (
                interpolate(warm.mesh, warm.z, nlp.s_col, on_nodes=False)
                if self.problem.nz
                else np.zeros((0, nlp.n_col))
            )
            for name, value in self.problem.non_periodic.items():
                X[self.problem.states.index[name], 0] = value
            start = {"x0": nlp.pack(X, U, Z)}
            if duals:  # moved to this mesh
                start["lam_x0"], start["lam_g0"] = transfer_duals(
                    warm.mesh, nlp.mesh, warm.lam_x, warm.lam_g, nx=nlp.nx, nu=nlp.nu, nz=nlp.nz, n_path=nlp.ng
                )
        start["options"] = self.warm_options(duals)
        return start

    def _solve_on(
        self,
        mesh: Mesh,
        guess: InitialGuess | None,
        warm: OCPSolution | None,
        p: np.ndarray,
        *,
        max_iter: int | None = None,
        extra: Mapping[str, Any] | None = None,
        level: bool = False,
    ) -> OCPSolution:
        """One NLP solve on ``mesh``; ``max_iter`` caps the iterations below the backend's own limit, ``extra``
        options go over the start's (for a restart: :data:`RESTART_OPTIONS`); ``level``: a continuation level."""
        nlp = self.transcribe(mesh)
        start = self._start(nlp, guess, warm, level)
        options = {**self.default_options(), **start.pop("options"), **self.options}
        if extra and self.nlp_solver == "ipopt":
            options.update(extra)
        if max_iter is not None and self.nlp_solver == "ipopt":
            options["ipopt.max_iter"] = min(int(options.get("ipopt.max_iter", max_iter)), max_iter)
        if self.derivatives == "interval":
            options.update(nlp.derivative_options(self.nlp_solver))
        args = {"lbx": nlp.lbx, "ubx": nlp.ubx, "lbg": nlp.lbg, "ubg": nlp.ubg, "p": nlp.parameter_values(p), **start}
        out = run_nlpsol(self.nlp_solver, nlp.nlp, options, args, violation=nlp.violation, progress=self.progress,
                         solver_cache=self._solvers, feasible=FEASIBLE_VIOLATION, stall=True)  # fmt: skip
        best = out.get("best") or {}
        #: the best feasible iterate of this solve, when it is not the start (for :meth:`_restart_from_best`)
        self._best = best if best and best["iteration"] > 0 else {}
        w = out["x"]
        X, U, Z = nlp.unpack(w)
        g = out.get("g")
        viol = nlp.violation(w, g) if g is not None else float("nan")
        x0 = np.asarray(args["x0"], dtype=float)
        start_viol = nlp.violation(x0, np.asarray(nlp.jac_g(x0, args["p"])[0], dtype=float))
        errors = None
        if np.all(np.isfinite(w)):
            errors = interval_errors(self.problem, mesh, X, U, Z, p,
                                     newton_iterations=(self.refinement or MeshRefinement()).newton_iterations)  # fmt: skip
        return OCPSolution(
            problem=self.problem,
            mesh=mesh,
            x=X,
            u=U,
            z=Z,
            J=out["f"] * nlp.cost_nominal,
            status=out["status"],
            converged=out["success"],
            iterations=out["iterations"],
            # IPOPT's set-up is built for each mesh the solve is on (about 2 ms from the assembled derivatives;
            # CasADi's own AD of the NLP with derivatives="casadi"), so it counts as solve time
            build_time=self._report_build(),
            solve_time=out["build_time"] + out["solve_time"],
            max_violation=viol,
            start_violation=start_viol,
            parameters=p,
            incomplete=out["interrupted"],
            mesh_error=None if errors is None else float(errors.max()),
            interval_errors=errors,
            w=w,
            lam_x=out.get("lam_x"),
            lam_g=out.get("lam_g"),
            backend=self.key,
            stats={**out["stats"], "log": out["log"]},
        )


def _broke_down(sol: OCPSolution) -> bool:
    """Whether ``sol`` ended in a breakdown (:data:`BREAKDOWNS`), not converged, not interrupted."""
    return not sol.converged and not sol.incomplete and sol.status in BREAKDOWNS


def _pass_record(sol: OCPSolution) -> dict[str, Any]:
    """One ``history`` entry: the mesh, cost, effort and outcome of one solve."""
    return {"intervals": sol.mesh.intervals, "points": sol.mesh.n_collocation, "J": sol.J,
            "iterations": sol.iterations, "build_s": sol.build_time, "solve_s": sol.solve_time,
            "mesh_error": sol.mesh_error, "status": sol.status}  # fmt: skip


def _with_history(sol: OCPSolution, history: list[dict[str, Any]]) -> OCPSolution:
    """``sol`` carrying ``history``, with iterations and wall times summed over the passes."""
    sol.history = history
    sol.iterations = sum(int(h["iterations"]) for h in history)
    sol.build_time = sum(float(h["build_s"]) for h in history)
    sol.solve_time = sum(float(h["solve_s"]) for h in history)
    return sol
