"""``racesim simulate SCENARIO [--driver NAME] [--reference solution.csv] [--laps K] [--out DIR] [--force]``.

Forward time-domain simulation (racesim.sim) with the scenario's ``simulation:`` and ``driver:``
sections. Writes ``summary.json`` and ``trajectory.csv``; Ctrl-C or SIGTERM stops within a chunk,
writes the trajectory so far (``"complete": false``) and exits 130. The handler
(:class:`racesim.core.interrupts.SignalGuard`) is installed before the scenario is loaded, so a
signal while loading or compiling also exits 130 without a traceback (``summary.json`` says
``"phase": "setup"`` once the output folder exists). ``summary.json`` is written before
``trajectory.csv`` (:func:`racesim.sim.output.write_run`).
"""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from racesim.cliargs import whole
from racesim.core import exit_codes
from racesim.io.outdir import FORCE_HELP

NAME = "simulate"
HELP = "forward time-domain simulation with a driver (path_following, replay, open_loop, or your own)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--driver", help="driver registry key or package.module:Class (overrides driver.model)")
    parser.add_argument("--reference", help="solution.csv for the replay driver")
    parser.add_argument("--laps", type=whole(1, 1000), help="laps to run (overrides simulation.laps)")
    parser.add_argument("--out", default="out/simulate", help="output folder (default out/simulate)")
    parser.add_argument("--force", action="store_true", help=FORCE_HELP)
    parser.add_argument("--rrd", type=Path, help="also write a rerun recording (with the --reference solution)")
    parser.add_argument("--telemetry", type=Path, help="measured lap CSV to overlay in the --rrd recording")
    parser.add_argument(
        "--model",
        choices=("paper", "multibody"),
        default="paper",
        help="the car model: the paper's (default) or the multibody car (racesim.model.multibody_car, one lap "
        "following --reference, or the line and speeds of the path_following driver)",
    )
    parser.add_argument(
        "--speed-scale",
        type=float,
        default=None,
        help="multibody: the share of the reference's speeds to drive (default 0.9 of a --reference, 1 of the "
        "path_following driver's)",
    )


def run(args: argparse.Namespace) -> int:
    from racesim.core.interrupts import SignalGuard

    with SignalGuard() as guard:  # from the very start: Ctrl-C while loading or compiling exits cleanly too
        state: dict = {}
        try:
            return _run(args, guard, state)
        except KeyboardInterrupt:
            guard.caught()
            return _interrupted_in_setup(state)


def _interrupted_in_setup(state: dict) -> int:
    """Ctrl-C/SIGTERM before the simulation started: ``summary.json`` (complete: false) and no trajectory."""
    import json
    import sys

    from racesim.io.atomic import atomic_write_text

    out = state.get("out")
    if out is not None:
        summ = {
            "complete": False,
            "stop_reason": "interrupted",
            "phase": "setup",
            "lap_time_s": [],
            "events": [],
            "simulated_time_s": 0.0,
            **state.get("extra", {}),
        }
        atomic_write_text(out / "summary.json", json.dumps(summ, indent=2) + "\n")
        print(
            f"racesim simulate: interrupted during set-up; wrote {out}/summary.json (complete: false)", file=sys.stderr
        )
    else:
        print("racesim simulate: interrupted during set-up; nothing written", file=sys.stderr)
    return exit_codes.INTERRUPTED


def _run(args: argparse.Namespace, guard, state: dict) -> int:
    from racesim.io.outdir import prepare_output_dir
    from racesim.scenario import load_scenario
    from racesim.sim.run import simulate_scenario, simulation_options

    sc = load_scenario(args.scenario)
    if args.model == "multibody":
        return _run_multibody(args, sc)
    lap = None
    if args.telemetry:
        from racesim.io.telemetry import load_lap_csv

        lap = load_lap_csv(args.telemetry)
    opts = simulation_options(sc, args.laps)
    name = sc.driver_model(args.driver)
    driver = sc.driver(args.driver, reference=args.reference)
    out = prepare_output_dir(Path(args.out), force=args.force, inputs=(args.scenario, args.reference, args.telemetry))
    state["out"] = out
    state["extra"] = {"driver": name, "scenario": str(sc.source), "step_s": opts.step}

    @contextlib.contextmanager
    def running():
        guard.set_mode("flag")  # a signal stops the run at the next chunk and keeps the rows so far
        try:
            yield
        finally:
            guard.set_mode("defer")  # never cut the result files half-way

    run = simulate_scenario(
        sc, out, opts, driver=driver, say=lambda line: print(line, flush=True), should_stop=guard.stopped,
        progress=lambda t, s, laps: print(f"  t = {t:7.2f} s  s = {s:9.1f} m  laps {laps}", flush=True),
        running=running(), extra=state["extra"],
    )  # fmt: skip
    res = run.result
    for e in res.events:
        print(f"  event {e.kind} {e.detail} at t = {e.t:.3f} s, s = {e.s:.1f} m")
    laps = ", ".join(f"{x:.3f}" for x in run.summary["lap_time_s"]) or "none"
    print(
        f"laps {laps} s; stop: {res.stop_reason}; {res.sim_time:.2f} s simulated in {res.wall_s:.2f} s "
        f"({res.real_time_factor:.0f}x real time)"
    )
    print(f"wrote {out}/summary.json, trajectory.csv")
    if args.rrd:
        from racesim.report.record import record_simulation

        record_simulation(args.rrd, out, run.model.surface, reference=args.reference, telemetry=lap, name=sc.name)
        print(f"wrote {args.rrd}")
    return 0 if res.complete and not guard.stopped() else exit_codes.INTERRUPTED


def _run_multibody(args: argparse.Namespace, sc) -> int:
    from racesim.core.errors import ConfigError
    from racesim.io.outdir import prepare_output_dir
    from racesim.sim.multibody import run_multibody

    driver = None
    if not args.reference:
        if sc.driver_model(args.driver) != "path_following":
            raise ConfigError("the multibody car follows a reference lap or the path_following driver",
                              key="--reference", expected="a solution.csv, or the driver path_following",
                              found=f"driver {sc.driver_model(args.driver)}")  # fmt: skip
        driver = sc.driver(args.driver)
    scale = args.speed_scale if args.speed_scale is not None else (0.9 if args.reference else 1.0)
    if not 0.1 <= scale <= 1.2:
        raise ConfigError("out of range", key="--speed-scale", expected="from 0.1 to 1.2", found=scale)
    out = prepare_output_dir(Path(args.out), force=args.force, inputs=(args.scenario, args.reference))
    summary = run_multibody(sc, args.reference, out, speed_scale=scale, say=lambda line: print(line, flush=True),
                            rrd=args.rrd, driver=driver)  # fmt: skip
    laps = ", ".join(f"{x:.3f}" for x in summary["lap_time_s"]) or "none"
    print(f"multibody: laps {laps} s (reference {summary['reference_lap_time_s']:.3f} s at full speed); "
          f"stop: {summary['stop_reason']}")  # fmt: skip
    print(f"wrote {out}/summary.json, trajectory.csv")
    return exit_codes.OK if summary["complete"] else exit_codes.NOT_CONVERGED
