"""``racesim simulate SCENARIO [--driver NAME] [--reference solution.csv] [--laps K] [--out DIR] [--force]``.

Forward time-domain simulation (racesim.sim) with the scenario's ``simulation:`` and ``driver:``
sections. Writes ``summary.json`` and ``trajectory.csv``; Ctrl-C or SIGTERM stops within a chunk,
writes the trajectory so far (``"complete": false``) and exits 130.
"""

from __future__ import annotations

import argparse
import signal
from pathlib import Path

NAME = "simulate"
HELP = "forward time-domain simulation with a driver (path_following, replay, open_loop, or your own)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--driver", help="driver registry key or package.module:Class (overrides driver.model)")
    parser.add_argument("--reference", help="solution.csv for the replay driver")
    parser.add_argument("--laps", type=int, help="laps to run (overrides simulation.laps)")
    parser.add_argument("--out", default="out/simulate", help="output folder (default out/simulate)")
    parser.add_argument("--force", action="store_true", help="replace an existing output folder")
    parser.add_argument("--rrd", type=Path, help="also write a rerun recording (with the --reference solution)")
    parser.add_argument("--telemetry", type=Path, help="measured lap CSV to overlay in the --rrd recording")


def run(args: argparse.Namespace) -> int:
    import attrs

    from racesim import registry
    from racesim.errors import ConfigError
    from racesim.model import CarOnTrack
    from racesim.outdir import prepare_output_dir
    from racesim.scenario import load_scenario
    from racesim.sim.options import SimulationOptions, register_sections
    from racesim.sim.output import write_run
    from racesim.sim.simulator import Simulator

    register_sections()
    sc = load_scenario(args.scenario)
    lap = None
    if args.telemetry:
        from racesim.telemetry import load_lap_csv

        lap = load_lap_csv(args.telemetry)
    opts = sc.section("simulation") or SimulationOptions()
    if isinstance(opts, dict):  # loaded before the section loader was registered
        from racesim.sim.options import load_simulation

        opts = load_simulation(opts, sc.source)
    if args.laps is not None:
        if args.laps < 0:
            raise ConfigError("--laps must be >= 0", found=args.laps)
        opts = attrs.evolve(opts, laps=float(args.laps))
    section = dict(sc.section("driver") or {"model": "path_following"})
    file = section.pop("_file", sc.source)
    name = args.driver or section.get("model", "path_following")
    if args.driver:
        section = {"model": name}
    if args.reference:
        section["reference"] = str(Path(args.reference).resolve())
    cls = registry.resolve("drivers", name, file=file, key="driver.model")
    driver = cls.from_mapping(section, file=file, key="driver")
    out = prepare_output_dir(Path(args.out), force=args.force)
    model = CarOnTrack(sc.car(), sc.track().surface(sc.surface, direction=sc.direction))
    print(f"simulate: {sc.name}, driver {name}, step {opts.step * 1e3:g} ms, {opts.method}, laps {int(opts.laps)}")
    sim = Simulator(model, driver, opts)

    stop = {"flag": False}

    def handler(signum, frame):
        stop["flag"] = True

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        res = sim.run(
            should_stop=lambda: stop["flag"],
            progress=lambda t, s, laps: print(f"  t = {t:7.2f} s  s = {s:9.1f} m  laps {laps}", flush=True),
        )
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    summ = write_run(out, res, model.surface, driver=name, scenario=str(sc.source), step_s=opts.step)
    for e in res.events:
        print(f"  event {e.kind} {e.detail} at t = {e.t:.3f} s, s = {e.s:.1f} m")
    laps = ", ".join(f"{x:.3f}" for x in summ["lap_time_s"]) or "none"
    print(
        f"laps {laps} s; stop: {res.stop_reason}; {res.sim_time:.2f} s simulated in {res.wall_s:.2f} s "
        f"({res.real_time_factor:.0f}x real time)"
    )
    print(f"wrote {out}/summary.json, trajectory.csv")
    if args.rrd:
        from racesim.report.record import record_simulation

        record_simulation(args.rrd, out, model.surface, reference=args.reference, telemetry=lap, name=sc.name)
        print(f"wrote {args.rrd}")
    return 0 if res.complete else 130
