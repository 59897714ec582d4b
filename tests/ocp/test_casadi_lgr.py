"""The casadi_lgr backend on lap problems with analytic solutions (see tests/ocp/problems.py)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from racesim.core import registry
from racesim.ocp.backend import OCPBackend
from racesim.ocp.casadi_lgr import CasadiLGR
from racesim.ocp.guess import InitialGuess
from racesim.ocp.mesh import Mesh, Radau

sys.path.insert(0, str(Path(__file__).parent))
from problems import analytic_lq, lq_problem

L, A, R = 10.0, 1.0, 0.5


def _check_lq(sol, a: float = A, r: float = R, tol: float = 1e-8) -> None:
    an = analytic_lq(L, a, r)
    assert sol.converged, sol.status
    assert sol.J == pytest.approx(an["J"], rel=tol)
    s = np.linspace(0.0, L, 201)
    d = sol.sample(s)
    om, c = an["omega"], an["c"]
    np.testing.assert_allclose(d["x"], c * np.sin(om * s), atol=1e-8)
    np.testing.assert_allclose(d["u"], c * (om * np.cos(om * s) + a * np.sin(om * s)), atol=1e-6)
    np.testing.assert_allclose(d["error"], c * np.sin(om * s) - np.sin(om * s), atol=1e-8)  # problem output


@pytest.mark.parametrize("dae", [False, True])
def test_periodic_lq_tracking_matches_frequency_response(dae: bool) -> None:
    sol = CasadiLGR(lq_problem(L, A, R, dae=dae), transcription=Radau(degree=6, intervals=16)).solve()
    _check_lq(sol)
    assert sol.max_violation < 1e-8
    assert sol.mesh_error < 1e-8
    assert sol.x.shape == (1, 6 * 16 + 1) and sol.u.shape == (1, 96) and sol.z.shape == ((1 if dae else 0), 96)
    if dae:
        np.testing.assert_allclose(sol.z[0], sol.x[0, :-1] ** 2, atol=1e-10)


def test_non_periodic_time_state_reported() -> None:
    sol = CasadiLGR(lq_problem(L, A, R, dae=True, time_state=True), transcription=Radau(6, 16)).solve()
    _check_lq(sol)
    c = analytic_lq(L, A, R)["c"]
    t = sol.state("t")
    assert t[0] == 0.0
    assert sol.final("t") == pytest.approx(L * (1.0 + c**2 / 2.0), rel=1e-9)  # t' = 1 + x^2
    assert np.all(np.diff(t) > 0)


def test_convergence_with_degree_and_coarse_error() -> None:
    an = analytic_lq(L, A, R)
    coarse = CasadiLGR(lq_problem(L, A, R), transcription=Radau(3, 20)).solve()
    fine = CasadiLGR(lq_problem(L, A, R), transcription=Radau(5, 20)).solve()
    e_coarse, e_fine = abs(coarse.J - an["J"]), abs(fine.J - an["J"])
    assert 1e-9 < e_coarse < 1e-5 and e_fine < e_coarse / 100
    assert fine.mesh_error < coarse.mesh_error / 10


def test_mixed_degree_mesh_non_uniform() -> None:
    breaks = L * np.linspace(0.0, 1.0, 13) ** 1.3
    mesh = Mesh(breaks, [6, 7, 8, 6, 7, 8, 6, 7, 8, 6, 7, 8])
    backend = CasadiLGR(lq_problem(L, A, R, time_state=True), mesh=mesh)
    sol = backend.solve()
    _check_lq(sol)
    assert set(backend._nlp.groups) == {6, 7, 8}


def test_initial_guess_from_arrays_on_any_grid() -> None:
    pb = lq_problem(L, A, R, time_state=True)
    grid = np.linspace(0.0, L, 37)
    an = analytic_lq(L, A, R)
    guess = InitialGuess(grid, {"x": an["c"] * np.sin(an["omega"] * grid), "t": grid * 1.1})
    backend = CasadiLGR(pb, transcription=Radau(6, 16))
    sol_guess, sol_cold = backend.solve(guess), backend.solve()
    _check_lq(sol_guess)
    assert sol_guess.J == pytest.approx(sol_cold.J, rel=1e-10)


def test_warm_start_after_parameter_change_takes_fewer_iterations() -> None:
    pb = lq_problem(L, A, R, dae=True, u_max=0.3, time_state=True)  # active control bound
    backend = CasadiLGR(pb, transcription=Radau(4, 30))
    first = backend.solve()
    assert first.converged and np.isclose(first.u.max(), 0.3, atol=1e-6)
    p_new = np.array([A, 1.1 * R])
    cold = backend.solve(parameters=p_new)
    warm = backend.solve(warm_start=first, parameters=p_new)
    assert warm.converged and cold.converged
    assert warm.iterations < cold.iterations
    assert warm.J == pytest.approx(cold.J, rel=1e-6)
    assert np.array_equal(warm.parameters, p_new)
    # interpolated onto a finer mesh (primal only)
    fine = CasadiLGR(pb, transcription=Radau(4, 60)).solve(warm_start=warm, parameters=p_new)
    assert fine.converged and fine.J == pytest.approx(cold.J, rel=1e-4)


def test_one_ipopt_instance_is_kept_and_a_change_of_options_or_mesh_frees_the_last() -> None:
    # an IPOPT instance holds its linear solver's factors until it goes (hundreds of MiB at 2000 intervals)
    pb = lq_problem(L, A, R, dae=True, u_max=0.3, time_state=True)
    backend = CasadiLGR(pb, transcription=Radau(4, 30))
    first = backend.solve()
    (cold,) = backend._solvers.values()
    warm = backend.solve(warm_start=first, parameters=np.array([A, 1.1 * R]))  # other IPOPT options
    (kept,) = backend._solvers.values()
    assert kept is not cold
    again = backend.solve(warm_start=warm, parameters=np.array([A, 1.2 * R]))  # the same options: reused
    assert again.converged and next(iter(backend._solvers.values())) is kept
    backend.transcribe(Mesh.uniform(L, 12, 4))  # another mesh: its NLP is kept, its solver is not
    assert backend._solvers == {}


def test_max_iter_returns_last_iterate_not_converged() -> None:
    pb = lq_problem(L, A, R, dae=True, u_max=0.3)
    lines: list[str] = []
    sol = CasadiLGR(pb, transcription=Radau(4, 30), options={"ipopt.max_iter": 3}, progress=lines.append).solve()
    assert not sol.converged and not sol.incomplete
    assert sol.status == "Maximum_Iterations_Exceeded"
    assert sol.iterations == 3
    assert np.all(np.isfinite(sol.x)) and np.abs(sol.x).max() > 0.01  # moved away from the zero guess
    iters = [ln for ln in lines if ln.split()[0].isdigit()]
    assert [int(ln.split()[0]) for ln in iters] == [0, 1, 2, 3]
    assert len(iters[0].split()) >= 4  # iter objective inf_pr inf_du ...


def test_keyboard_interrupt_from_progress_stops_and_returns_iterate() -> None:
    pb = lq_problem(L, A, R, dae=True, u_max=0.3)

    def progress(line: str) -> None:
        if line.split()[0] == "2":
            raise KeyboardInterrupt

    sol = CasadiLGR(pb, transcription=Radau(4, 30), progress=progress).solve()
    assert sol.incomplete and not sol.converged and sol.status == "interrupted"
    assert sol.iterations <= 3
    assert np.all(np.isfinite(sol.x)) and np.abs(sol.x).max() > 0.01


CHILD = """
import sys, time
sys.path.insert(0, {here!r})
from problems import lq_problem
from racesim.ocp.casadi_lgr import CasadiLGR
from racesim.ocp.mesh import Radau
def progress(line):
    print(line, flush=True)
    time.sleep(0.3)
sol = CasadiLGR(lq_problem(10.0, 1.0, 0.5, dae=True, u_max=0.3), transcription=Radau(4, 30), progress=progress).solve()
print("RESULT", sol.status, sol.incomplete, sol.iterations, flush=True)
"""


def test_sigint_in_subprocess_returns_incomplete() -> None:
    code = CHILD.format(here=str(Path(__file__).parent))
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    t_sent = None
    for line in proc.stdout:
        if t_sent is None and line.split() and line.split()[0] == "1":
            os.kill(proc.pid, signal.SIGINT)
            t_sent = time.monotonic()
        if line.startswith("RESULT"):
            break
    proc.wait(timeout=30)
    assert t_sent is not None and time.monotonic() - t_sent < 5.0
    _, status, incomplete, iters = line.split()
    assert status == "interrupted" and incomplete == "True" and int(iters) <= 3
    assert proc.returncode == 0


class SqpLGR(CasadiLGR):
    """The same transcription solved by CasADi's sqpmethod with the qrqp QP solver."""

    key = "sqp_qrqp"
    nlp_solver = "sqpmethod"

    def default_options(self) -> dict:
        quiet = {"print_iter": False, "print_header": False, "error_on_fail": False}
        return {"qpsol": "qrqp", "qpsol_options": quiet, "print_time": False, "print_header": False,
                "print_iteration": False, "max_iter": 50, "tol_pr": 1e-12, "tol_du": 1e-12, "error_on_fail": False}  # fmt: skip


def test_registry_and_second_backend() -> None:
    assert registry.resolve("ocp_backends", "casadi_lgr") is CasadiLGR
    registry.register("ocp_backends", "sqp_qrqp", SqpLGR)
    cls = registry.resolve("ocp_backends", "sqp_qrqp")
    assert issubclass(cls, OCPBackend)
    lines: list[str] = []
    sol = cls(lq_problem(L, A, R, dae=True), transcription=Radau(6, 16), progress=lines.append).solve()
    _check_lq(sol)
    iteration_lines = [line for line in lines if not line.startswith("-- ")]  # not the pass header
    assert lines[0].startswith("-- solve: 16 intervals (96 points)")
    assert sol.backend == "sqp_qrqp" and len(iteration_lines) == sol.iterations + 1


@pytest.mark.skipif(shutil.which("gcc") is None, reason="compiling needs a C compiler")
def test_compiled_interval_functions_cached_by_content(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("RACESIM_CACHE_DIR", str(tmp_path))
    pb = lq_problem(L, A, R, dae=True)
    plain = CasadiLGR(pb, transcription=Radau(4, 12)).solve()
    first = CasadiLGR(pb, transcription=Radau(4, 12), jit=True).solve()
    libs = sorted((tmp_path / "ocp").glob("*.so"))
    assert len(libs) == 1
    stamp = libs[0].stat().st_mtime_ns
    again = CasadiLGR(pb, transcription=Radau(4, 24), jit=True).solve()  # other mesh, same interval code
    assert sorted((tmp_path / "ocp").glob("*.so")) == libs and libs[0].stat().st_mtime_ns == stamp
    assert first.converged and again.converged and first.iterations == plain.iterations
    assert first.J == pytest.approx(plain.J, rel=1e-12)
    # f and g are evaluated by the compiled code too (no AD graph): the multipliers still come back
    assert first.lam_g is not None and np.all(np.isfinite(first.lam_g)) and np.all(np.isfinite(first.lam_x))
    np.testing.assert_allclose(first.lam_g, plain.lam_g, rtol=1e-8, atol=1e-10)
    CasadiLGR(lq_problem(L, A, R, dae=True, u_max=0.3), transcription=Radau(4, 12), jit=True).build()
    assert len(list((tmp_path / "ocp").glob("*.so"))) == 1  # bounds are not in the code: same library
    CasadiLGR(pb, transcription=Radau(5, 12), jit=True).build()
    assert len(list((tmp_path / "ocp").glob("*.so"))) == 2  # another degree: new code, new library
    # the library is found from the interval function, not from generated code: a change inside it (here
    # the state's scaling, a constant of the code) must still give a new library, and the same solution
    scaled = lq_problem(L, A, R, dae=True, x_nominal=2.0)
    other = CasadiLGR(scaled, transcription=Radau(4, 12), jit=True).solve()
    assert len(list((tmp_path / "ocp").glob("*.so"))) == 3
    assert other.J == pytest.approx(CasadiLGR(scaled, transcription=Radau(4, 12)).solve().J, rel=1e-12)


def test_cold_start_through_a_coarse_mesh() -> None:
    pb = lq_problem(L, A, R, dae=True, u_max=0.3, time_state=True)  # active control bound
    direct = CasadiLGR(pb, transcription=Radau(4, 40)).solve()
    backend = CasadiLGR(pb, transcription=Radau(4, 40), coarse_intervals=10)
    staged = backend.solve()
    assert staged.converged and staged.mesh.intervals == 40
    assert [h["intervals"] for h in staged.history] == [10, 40]
    assert staged.iterations == sum(h["iterations"] for h in staged.history) > staged.history[1]["iterations"]
    assert staged.solve_time == pytest.approx(sum(h["solve_s"] for h in staged.history))
    assert staged.J == pytest.approx(direct.J, rel=1e-6)  # both to IPOPT tol 1e-8
    assert abs(staged.history[0]["J"] - direct.J) > 1e-6 * abs(direct.J)  # the coarse pass is another mesh
    # the coarse multipliers, moved to the fine mesh, save iterations over the primal values alone
    primal = CasadiLGR(pb, transcription=Radau(4, 40), coarse_intervals=10, warm_duals=False).solve()
    assert primal.converged and primal.history[1]["iterations"] > staged.history[1]["iterations"]
    fine_nlp = backend.transcribe(backend.mesh)
    again = backend.solve()  # both meshes' NLPs are kept: a second cold solve builds nothing
    assert backend.transcribe(backend.mesh) is fine_nlp and again.J == pytest.approx(staged.J, rel=1e-12)
    # and reports no build time: each NLP's build is counted by the first solve only (IPOPT's set-up, made again
    # for each mesh a solve is on, is solve time)
    assert staged.history[0]["build_s"] > 0 and staged.history[1]["build_s"] > 0
    assert again.build_time == 0.0 and [h["build_s"] for h in again.history] == [0.0, 0.0]
    # a ladder: each level from the one before; all three NLPs are kept, so again nothing is built
    ladder = CasadiLGR(pb, transcription=Radau(4, 40), coarse_intervals=[10, 20])
    laddered = ladder.solve()
    assert [h["intervals"] for h in laddered.history] == [10, 20, 40]
    assert laddered.converged and laddered.J == pytest.approx(direct.J, rel=1e-6)
    assert laddered.history[1]["iterations"] < staged.history[0]["iterations"]  # started from the 10's solution
    assert [h["build_s"] > 0 for h in laddered.history] == [True, True, True]
    assert [h["build_s"] for h in ladder.solve().history] == [0.0, 0.0, 0.0]
    # the three NLPs share one set of interval Functions and derivatives (they do not depend on the mesh)
    nlps = [ladder.transcribe(m) for m in (*ladder.continuation_meshes(), laddered.mesh)]
    assert len({id(nlp) for nlp in nlps}) == 3
    assert len({id(nlp.interval_derivatives(4)["hess"]) for nlp in nlps}) == 1
    # no coarse pass when the coarse mesh is not the smaller one, nor on a warm start
    assert len(CasadiLGR(pb, transcription=Radau(4, 10), coarse_intervals=10).solve().history) == 1
    assert [
        h["intervals"] for h in CasadiLGR(pb, transcription=Radau(4, 15), coarse_intervals=[10, 20]).solve().history
    ] == [10, 15]
    warm = CasadiLGR(pb, transcription=Radau(4, 40), coarse_intervals=10).solve(warm_start=direct)
    assert len(warm.history) == 1 and warm.J == pytest.approx(direct.J, rel=1e-6)


def test_an_interrupt_while_the_next_mesh_is_built_keeps_the_finished_level(monkeypatch) -> None:
    """Ctrl-C while the fine mesh's NLP is being built (Python code, between two IPOPT runs) returns the
    converged coarse level marked interrupted, not nothing; before any pass ends, it propagates."""
    pb = lq_problem(L, A, R, dae=True, u_max=0.3, time_state=True)
    lines: list[str] = []
    backend = CasadiLGR(pb, transcription=Radau(4, 40), coarse_intervals=10, progress=lines.append)
    transcribe = backend.transcribe

    def interrupted_on_the_fine_mesh(mesh):
        if mesh.intervals == 40:
            raise KeyboardInterrupt
        return transcribe(mesh)

    monkeypatch.setattr(backend, "transcribe", interrupted_on_the_fine_mesh)
    sol = backend.solve()
    coarse = CasadiLGR(pb, transcription=Radau(4, 10), cold_barrier="monotone").solve()  # as a first level starts
    assert sol.incomplete and not sol.converged and sol.status == "interrupted"
    assert sol.mesh.intervals == 10 and sol.J == pytest.approx(coarse.J, rel=1e-8)
    assert [h["intervals"] for h in sol.history] == [10] and sol.iterations == sol.history[0]["iterations"]
    assert any("interrupted between passes" in line for line in lines)
    with pytest.raises(KeyboardInterrupt):  # nothing finished: nothing to keep
        CasadiLGR(pb, transcription=Radau(4, 40), coarse_intervals=10).solve(guess=_raising_guess())


def _raising_guess():
    """A guess whose evaluation raises KeyboardInterrupt (a signal before the first pass has ended)."""

    class Guess:
        def __getattr__(self, name):
            raise KeyboardInterrupt

    return Guess()


def test_a_continuation_level_that_does_not_converge_is_said_and_hands_on_its_best_iterate(monkeypatch) -> None:
    """A level stopped by its iteration cap is reported with its NLP size; the next mesh starts from its last
    iterate (less infeasible than the guess), not from the guess, and the solve still converges."""
    from racesim.ocp import casadi_lgr

    pb = lq_problem(L, A, R, dae=True, u_max=0.3, time_state=True)
    direct = CasadiLGR(pb, transcription=Radau(4, 40)).solve()
    monkeypatch.setattr(casadi_lgr, "CONTINUATION_MAX_ITER", 3)
    lines: list[str] = []
    backend = CasadiLGR(pb, transcription=Radau(4, 40), coarse_intervals=10, progress=lines.append)
    sol = backend.solve()
    first, _ = sol.history
    assert first["status"] == "Maximum_Iterations_Exceeded" and first["iterations"] == 3
    assert sol.converged and sol.J == pytest.approx(direct.J, rel=1e-6)
    headers = [line for line in lines if line.startswith("-- ")]
    nlp10 = backend.transcribe(Mesh.uniform(L, 10, 4))
    assert (
        headers[0]
        == f"-- continuation 1 of 1: 10 intervals (40 points): {nlp10.nw} variables, {nlp10.ng_total} constraints"
    )
    assert (
        "did not converge (Maximum_Iterations_Exceeded" in headers[1] and "starts from its last iterate" in headers[1]
    )
    assert headers[2].startswith("-- solve: 40 intervals (160 points)")
    # started from the coarse iterate: the fine pass began less infeasible than a start from the guess
    cold = CasadiLGR(pb, transcription=Radau(4, 40)).solve()
    assert sol.start_violation < cold.start_violation


def test_a_solve_that_breaks_down_starts_again_from_its_best_feasible_iterate(monkeypatch) -> None:
    """After a breakdown (here the first solve is cut short and its status made ``Restoration_Failed``), the
    mesh is solved again from the feasible iterate of lowest cost, with its multipliers, and the restart is
    said and recorded; it reaches the direct solve's optimum."""
    from racesim.ocp import casadi_lgr

    pb = lq_problem(L, A, R, dae=True, u_max=0.3)
    direct = CasadiLGR(pb, transcription=Radau(4, 30)).solve()
    real = casadi_lgr.run_nlpsol
    calls: list[tuple[dict, dict]] = []

    def breaks_down_once(plugin, nlp, options, args, **kw):
        first = not calls
        out = real(plugin, nlp, {**options, "ipopt.max_iter": 6} if first else options, args, **kw)
        calls.append((args, out))
        if first:
            out["success"], out["status"] = False, "Restoration_Failed"
        return out

    monkeypatch.setattr(casadi_lgr, "run_nlpsol", breaks_down_once)
    lines: list[str] = []
    sol = CasadiLGR(pb, transcription=Radau(4, 30), progress=lines.append).solve()
    (_, first), (again, _) = calls
    best = first["best"]
    assert 0 < best["iteration"] <= 6 and best["violation"] <= casadi_lgr.FEASIBLE_VIOLATION
    np.testing.assert_array_equal(again["x0"], best["x"])
    np.testing.assert_array_equal(again["lam_g0"], best["lam_g"])
    assert sol.converged and sol.J == pytest.approx(direct.J, rel=1e-8)
    assert [h.get("restart", False) for h in sol.history] == [False, True]
    assert sol.iterations == first["iterations"] + sol.history[1]["iterations"]
    assert any("starting again from its best feasible iterate (iteration" in line for line in lines)


def test_a_solve_stopped_by_its_iteration_limit_is_not_started_again() -> None:
    pb = lq_problem(L, A, R, dae=True, u_max=0.3)
    sol = CasadiLGR(pb, transcription=Radau(4, 30), options={"ipopt.max_iter": 6}).solve()
    assert sol.status == "Maximum_Iterations_Exceeded" and len(sol.history) == 1 and sol.iterations == 6


def test_a_breakdown_with_no_feasible_iterate_starts_again_from_the_guess_in_the_free_barrier_mode(monkeypatch) -> None:
    """No feasible iterate to start from (the first solve is cut after one iteration and made to break down):
    the mesh is solved again from the same guess, with IPOPT's adaptive barrier kept in its free mode."""
    from racesim.ocp import casadi_lgr

    pb = lq_problem(L, A, R, dae=True, u_max=0.3)
    direct = CasadiLGR(pb, transcription=Radau(4, 30)).solve()
    real = casadi_lgr.run_nlpsol
    calls: list[tuple[dict, dict, dict]] = []

    def breaks_down_at_once(plugin, nlp, options, args, **kw):
        first = not calls
        out = real(plugin, nlp, {**options, "ipopt.max_iter": 1} if first else options, args, **kw)
        calls.append((options, args, out))
        if first:
            out["success"], out["status"], out["best"] = False, "Restoration_Failed", {}
        return out

    monkeypatch.setattr(casadi_lgr, "run_nlpsol", breaks_down_at_once)
    lines: list[str] = []
    sol = CasadiLGR(pb, transcription=Radau(4, 30), progress=lines.append).solve()
    (opts0, args0, _), (opts1, args1, _) = calls
    np.testing.assert_array_equal(args1["x0"], args0["x0"])  # the guess again, not the failed iterate
    assert "lam_g0" not in args1
    assert opts1["ipopt.adaptive_mu_globalization"] == "never-monotone-mode"
    assert "ipopt.adaptive_mu_globalization" not in opts0
    assert opts1["ipopt.max_iter"] == casadi_lgr.RESTART_MAX_ITER
    assert sol.converged and sol.J == pytest.approx(direct.J, rel=1e-8)
    assert [h.get("restart", False) for h in sol.history] == [False, True]
    assert any("no iterate was feasible: starting again from the guess" in line for line in lines)


def _ipopt_line(k: int, inf_pr: float, alpha_pr: float, restoration: bool = False) -> str:
    """One line of IPOPT's iteration table (iter objective inf_pr inf_du lg(mu) ||d|| lg(rg) alpha_du alpha_pr ls)."""
    it = f"{k}r" if restoration else f"{k}"
    return f"{it:>5s}  1.4559514e+02 {inf_pr:.2e} 6.80e+04  -3.6 2.28e+02    -  1.77e-04 {alpha_pr:.2e}h  7"


def test_a_solve_is_called_stalled_only_when_its_steps_and_its_infeasibility_have_both_stopped() -> None:
    """The pattern of Sochi reverse (steps of 1e-3, the infeasibility above 10x its earlier best for 200
    iterations) is a stall, from iteration 400 on; a slow solve that comes back, one taking full steps, a
    young one and restoration-phase lines are not."""
    from racesim.ocp.run import StallWatch

    def run(lines):
        watch = StallWatch()
        return next((i for i, line in enumerate(lines) if watch.add(line)), None)

    feasible_then_lost = [_ipopt_line(k, 1e-2 if k < 100 else 2.0, 1.0 if k < 100 else 1e-3) for k in range(600)]
    assert run(feasible_then_lost) == 399  # the 400th iteration line: its last 200 were all stalled
    coming_back = [_ipopt_line(k, 1e-2 if k < 100 else 10.0 * 0.95 ** (k - 100), 1e-3) for k in range(600)]
    assert run(coming_back) is None  # tiny steps, but back within 10x of its best (by iteration 280)
    full_steps = [_ipopt_line(k, 1e-2 if k < 100 else 2.0, 1.0) for k in range(600)]
    assert run(full_steps) is None
    assert run(feasible_then_lost[:399]) is None
    restoration = [_ipopt_line(k, 1e-2, 1.0) for k in range(100)]
    restoration += [_ipopt_line(k, 2.0, 1e-3, restoration=True) for k in range(100, 600)]
    assert run(restoration) is None
    assert run(["iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls"] * 500) is None


def test_a_stalled_cold_start_restarts_in_the_free_mode_then_from_that_run_s_best_feasible_iterate(monkeypatch) -> None:
    """A stall counts as a breakdown. With no feasible iterate the guess is solved again in the free barrier
    mode; when that run stalls too, after passing feasible iterates, it starts again from the best of them
    (Sochi reverse: the free-mode run was feasible at iteration 150 and wandered off after it)."""
    from racesim.ocp import casadi_lgr
    from racesim.ocp.run import STALLED

    assert STALLED in casadi_lgr.BREAKDOWNS
    pb = lq_problem(L, A, R, dae=True, u_max=0.3)
    direct = CasadiLGR(pb, transcription=Radau(4, 30)).solve()
    real = casadi_lgr.run_nlpsol
    calls: list[tuple[dict, dict, dict]] = []

    def stalls_twice(plugin, nlp, options, args, **kw):
        n = len(calls)
        out = real(plugin, nlp, {**options, "ipopt.max_iter": 1 if n == 0 else 6} if n < 2 else options, args, **kw)
        calls.append((options, args, out))
        assert kw["stall"] is True
        if n == 0:
            out["success"], out["status"], out["best"] = False, STALLED, {}
        elif n == 1:
            out["success"], out["status"] = False, STALLED
        return out

    monkeypatch.setattr(casadi_lgr, "run_nlpsol", stalls_twice)
    lines: list[str] = []
    sol = CasadiLGR(pb, transcription=Radau(4, 30), progress=lines.append).solve()
    (_, args0, _), (opts1, args1, out1), (_, args2, _) = calls
    np.testing.assert_array_equal(args1["x0"], args0["x0"])  # the free-mode run starts from the guess
    assert opts1["ipopt.adaptive_mu_globalization"] == "never-monotone-mode"
    np.testing.assert_array_equal(args2["x0"], out1["best"]["x"])  # then from that run's best feasible iterate
    np.testing.assert_array_equal(args2["lam_g0"], out1["best"]["lam_g"])
    assert sol.converged and sol.J == pytest.approx(direct.J, rel=1e-8)
    assert [h.get("restart", False) for h in sol.history] == [False, True, True]
    assert [h["status"] for h in sol.history][:2] == [STALLED, STALLED]


def test_a_cold_start_uses_the_monotone_barrier_on_a_continuation_level_only(tmp_path) -> None:
    """``cold_barrier: auto``: IPOPT's monotone barrier on the first continuation level, the capped adaptive one
    on the full mesh; ``adaptive`` and ``monotone`` force one of them; anything else is refused, by the backend
    and by the scenario's ``solver:`` loader (one error naming the key)."""
    from racesim.core.errors import ConfigError
    from racesim.core.params import from_mapping
    from racesim.lap.options import SolverOptions
    from racesim.ocp.casadi_lgr import COARSE_COLD_START_OPTIONS, COLD_START_OPTIONS

    pb = lq_problem(L, A, R, dae=True, u_max=0.3, time_state=True)
    auto = CasadiLGR(pb, transcription=Radau(3, 20), coarse_intervals=10)
    assert auto.cold_options(level=True) == COARSE_COLD_START_OPTIONS
    assert auto.cold_options(level=False) == COLD_START_OPTIONS
    assert COARSE_COLD_START_OPTIONS["ipopt.mu_strategy"] == "monotone" != COLD_START_OPTIONS["ipopt.mu_strategy"]
    for forced, options in (("adaptive", COLD_START_OPTIONS), ("monotone", COARSE_COLD_START_OPTIONS)):
        backend = CasadiLGR(pb, transcription=Radau(3, 20), cold_barrier=forced)
        assert backend.cold_options(level=True) == backend.cold_options(level=False) == options
    asked: list[bool] = []
    original = auto.cold_options
    auto.cold_options = lambda level=False: asked.append(level) or original(level)  # type: ignore[method-assign]
    assert auto.solve().converged
    assert asked == [True]  # the 10-interval level starts cold; the 20-interval solve starts from it
    with pytest.raises(ValueError, match="cold_barrier"):
        CasadiLGR(pb, transcription=Radau(3, 20), cold_barrier="fast")
    with pytest.raises(ConfigError, match=r"solver\.cold_barrier"):
        from_mapping(SolverOptions, {"cold_barrier": "fast"}, file="s.yaml", key="solver")
