"""``racesim demo SCENARIO --out DIR``: the project's main job on a scenario (what ``make demo`` runs).

1. Validate the scenario, print the car's static set-up (Appendix 5) and the track's figures
   (``setup.json``).
2. Solve the minimum-lap-time problem on both surface variants, curved and flat (``curved/``,
   ``flat/``: ``summary.json``, ``solution.csv``, the paper-style figures; a comparison of the
   two in the folder itself and ``comparison.json`` beside the paper's Table 1).
3. Write ``recording.rrd``: the 3D track coloured by camber and both optimal laps, for the
   rerun viewer (``racesim view DIR/recording.rrd``).
4. Drive the multibody car one lap of the curved surface after the optimal curved lap at 90 % of its
   speeds (``multibody/``; :mod:`racesim.sim.multibody`) and print Table 1 beside racesim's laps
   (``comparison.json`` gains the multibody lap).

``--quick`` stops after step 1 and records the track only.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from racesim.cliargs import INTERVALS
from racesim.commands.check import _print_text, summarise
from racesim.core import exit_codes
from racesim.io.atomic import atomic_write_text
from racesim.io.outdir import FORCE_HELP, prepare_output_dir

NAME = "demo"
HELP = "the default job: validate, static set-up, optimal laps on the flat and curved surfaces, recording"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    parser.add_argument("--force", action="store_true", help=FORCE_HELP)
    parser.add_argument("--quick", action="store_true", help="validate and record the track only (no solve)")
    parser.add_argument("--intervals", type=INTERVALS, help="collocation intervals (default: the scenario's)")
    parser.add_argument(
        "--refine", action="store_true", help="hp mesh refinement of both laps to the scenario's mesh tolerance"
    )


def run(args: argparse.Namespace) -> int:
    out = prepare_output_dir(Path(args.out), force=args.force, inputs=(args.scenario,))
    summary = summarise(args.scenario)
    _print_text(summary)
    atomic_write_text(out / "setup.json", json.dumps(summary, indent=2) + "\n")
    print(f"wrote {out / 'setup.json'}")
    if args.quick:
        _record_track(args.scenario, out)
        return 0
    from racesim.cli import build_parser

    argv = ["solve", args.scenario, "--surface", "both", "--out", str(out / "solutions")]
    argv += ["--rrd", str(out / "recording.rrd"), "--force"]
    if args.intervals:
        argv += ["--intervals", str(args.intervals)]
    if args.refine:
        argv += ["--refine"]
    solve_args = build_parser().parse_args(argv)
    rc = solve_args._run(solve_args)
    if rc == exit_codes.OK:
        rc = _multibody_lap(args.scenario, out)
    return rc


#: the share of the optimal lap's speeds the multibody car drives in the demo (racesim.sim.multibody)
DEMO_SPEED_SCALE = 0.9


def _multibody_lap(scenario_path: str, out: Path) -> int:
    """The multibody car round the curved surface after the optimal curved lap (``multibody/``), and the
    Table 1 comparison with it (``comparison.json``)."""
    from racesim.scenario import load_scenario
    from racesim.sim.multibody import run_multibody

    sc = load_scenario(scenario_path)
    reference = out / "solutions" / "curved" / "solution.csv"
    if not reference.exists():
        print(f"no optimal curved lap in {reference.parent}: the multibody lap is left out")
        return exit_codes.OK
    folder = out / "multibody"
    folder.mkdir(exist_ok=True)
    print(f"== multibody car: one lap of the curved surface at {DEMO_SPEED_SCALE:.0%} of the optimal lap's speeds ==")
    summary = run_multibody(sc, reference, folder, speed_scale=DEMO_SPEED_SCALE, say=lambda line: None)
    lap = summary["lap_time_s"][0] if summary["lap_time_s"] else None
    print(f"multibody: {summary['stop_reason']}" + (f", lap {lap:.3f} s" if lap is not None else ""), flush=True)
    comparison_path = out / "solutions" / "comparison.json"
    compare = json.loads(comparison_path.read_text()) if comparison_path.exists() else {}
    compare["multibody"] = {"lap_time_s": lap, "speed_scale": DEMO_SPEED_SCALE, "stop_reason": summary["stop_reason"]}
    atomic_write_text(comparison_path, json.dumps(compare, indent=2) + "\n")
    table = compare.get("reference", {})
    rows = [("paper: measured", table.get("measured")), ("paper: industrial multibody", table.get("industrial")),
            ("paper: optimal, flat", table.get("optimal_flat")), ("paper: optimal, curved", table.get("optimal_curved")),
            ("racesim: optimal, flat", compare.get("flat")), ("racesim: optimal, curved", compare.get("curved")),
            (f"racesim: multibody at {DEMO_SPEED_SCALE:.0%} of the optimal speeds", lap)]  # fmt: skip
    print("Table 1 beside racesim's laps:")
    for case, value in rows:
        print(f"  {case:<50} {'-' if value is None else f'{value:.3f} s'}")
    print(f"wrote {folder}/summary.json, trajectory.csv and {comparison_path}")
    return exit_codes.OK if summary["complete"] else exit_codes.NOT_CONVERGED


def _record_track(scenario_path: str, out: Path) -> None:
    from racesim.io.recording import Recording
    from racesim.scenario import load_scenario
    from racesim.surfaces.mesh import track_mesh

    sc = load_scenario(scenario_path)
    surface = sc.surface_model()
    mesh = track_mesh(surface)
    with Recording(out / "recording.rrd", recording_name=sc.name, world_z_down=False) as rec:
        rec.log_track(mesh, colour_by="camber")
    print(f"wrote {out / 'recording.rrd'} (track mesh, {len(mesh.vertices)} vertices; open with: racesim view)")
