"""Example 6: replay the optimal lap in the time-domain simulator and compare the laps.

Run: ``python examples/06_replay_in_simulator.py [--small]``. The reference must be a trajectory of
the model between its collocation points, i.e. a solution refined to the mesh tolerance: the example
takes the curved-surface ``solution.csv`` of example 5 (``05_min_lap_darlington/curved/``) when its
``mesh_error`` is within 1e-3, else solves one with hp mesh refinement (60 intervals refined to
1e-3, about ten minutes; ``racesim solve ... --refine``). Small mode solves a coarse 12-interval lap
instead, which shows what happens with an unrefined reference. The :class:`racesim.drivers.replay.Replay` driver
feeds the solution's steering ``delta(s)`` and wheel slips ``kappa_ij(s)`` (and their recorded rates)
forward in distance, with a time-varying LQR on the state errors computed from the same model (see
its docstring); the simulator
(:class:`racesim.sim.simulator.Simulator`, RK4 over the same CasADi equations as the optimal
control problem) starts from the solution's state at ``s = 0``. The same as
``racesim simulate scenarios/darlington.yaml --driver replay --reference solution.csv``.

Prints the optimal lap time and the simulated one, or, when the replay does not finish the
lap, the events and where it stopped: an optimal lap runs on the friction limit, so an open-loop
replay of a *coarse* solution (small mode) typically loses control within seconds; the speed
trace shows how far the two agree. Off-track wheels are reported but do not stop the run.

Writes ``06_replay_in_simulator/``: ``trajectory.csv``, ``summary.json`` and ``speed_trace.png``
(speed and lateral position versus s, optimal and simulated). Small mode: at most 5 s simulated.
"""

from __future__ import annotations

import _common
import attrs
import numpy as np

from racesim.drivers.replay import Replay
from racesim.io.csvio import read_csv
from racesim.scenario import load_scenario
from racesim.sim.options import SimulationOptions
from racesim.sim.output import write_run
from racesim.sim.simulator import Simulator


def reference(small: bool, out) -> tuple:
    """Path of a curved-surface solution.csv and its lap time (s)."""
    import json

    folder = _common.examples_out() / "05_min_lap_darlington" / "curved"
    refined = (folder / "summary.json").is_file() and (
        json.loads((folder / "summary.json").read_text()).get("mesh_error") or 1.0
    ) <= 1e-3
    if refined and not small:
        print(f"reference: {folder / 'solution.csv'} (from example 5, refined)")
    else:
        from racesim.lap.options import SolverOptions
        from racesim.lap.solve import solve_scenario

        folder = out / "reference"
        folder.mkdir(parents=True, exist_ok=True)
        opts = SolverOptions(intervals=12, max_iter=15, qss_step=50.0, output_step=5.0)
        if not small:
            opts = attrs.evolve(opts, intervals=60, max_iter=1500, output_step=1.0, refine=True, mesh_tolerance=1e-3)
        what = "an hp-refined lap (about ten minutes)" if opts.refine else f"a coarse lap ({opts.intervals} intervals)"
        print(f"solving {what} into {folder}")
        solve_scenario(load_scenario(_common.SCENARIO), "curved", folder, opts=opts, progress=lambda line: None)
    summary = json.loads((folder / "summary.json").read_text())
    state = "converged" if summary["converged"] else f"NOT converged ({summary['status']})"
    print(f"  optimal lap {summary['lap_time_s']:.3f} s, {summary['intervals']} intervals, {state}")
    return folder / "solution.csv", summary["lap_time_s"]


def main() -> int:
    small = _common.small()
    out = _common.out_dir("06_replay_in_simulator")
    csv, t_opt = reference(small, out)
    sc = load_scenario(_common.SCENARIO)
    model = sc.model("curved")
    tab = read_csv(csv)
    x0 = np.array([float(tab.column(k)[0]) for k in model.sim_states.names])
    opts = SimulationOptions(
        laps=1,
        max_time=5.0 if small else 60.0,
        jit=False,
        progress_interval=0.0,
        stop_on=("loss_of_control", "solver_failure"),
    )
    driver = Replay.from_csv(csv)
    print(f"simulating: replay driver, RK4 step {opts.step * 1e3:g} ms, at most {opts.max_time:g} s")
    res = Simulator(model, driver, opts).run(x0=x0)
    summ = write_run(out, res, model.surface, driver="replay", reference=str(csv), step_s=opts.step)
    print(f"wrote {out / 'trajectory.csv'}, summary.json")
    s_sim, u_sim = res.column("s"), res.column("u")
    for e in res.events[:8]:
        print(f"  event {e.kind} {e.detail} at t = {e.t:.3f} s, s = {e.s:.1f} m")
    if res.lap_times:
        t_sim = res.lap_times[0]
        print(f"lap: optimal {t_opt:.3f} s, replayed {t_sim:.3f} s ({t_sim - t_opt:+.3f} s)")
    else:
        print(f"the replay did not complete the lap: stopped by {res.stop_reason} after {res.sim_time:.2f} s, "
              f"at s = {s_sim[-1]:.1f} m of {model.surface.length:.0f} m")  # fmt: skip
    s_ref, u_ref, n_ref = tab.column("s"), tab.column("u"), tab.column("n")
    u_at = np.interp(s_sim, s_ref, u_ref)
    print(f"speed difference over the simulated stretch: RMS {np.sqrt(np.mean((u_sim - u_at) ** 2)):.3f} m/s, "
          f"max {np.max(np.abs(u_sim - u_at)):.3f} m/s")  # fmt: skip
    plt = _common.pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    ax1.plot(s_ref, u_ref, label=f"optimal control ({t_opt:.3f} s)")
    lab = f"simulated replay ({res.lap_times[0]:.3f} s)" if res.lap_times else f"simulated replay ({res.stop_reason})"
    ax1.plot(s_sim, u_sim, "--", label=lab)
    ax1.set(ylabel="u (m/s)", title="optimal lap replayed in the time-domain simulator")
    ax2.plot(s_ref, n_ref, label="optimal control")
    ax2.plot(s_sim, res.column("n"), "--", label="simulated replay")
    ax2.set(xlabel="s (m)", ylabel="n (m, + right)")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    _common.save(fig, out / "speed_trace.png")
    print(f"summary: complete {summ['complete']}, stop {summ['stop_reason']}, laps {summ['lap_time_s']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
