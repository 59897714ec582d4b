"""``racesim demo SCENARIO --out DIR``: the project's main job on a scenario (what ``make demo`` runs).

It grows as capabilities land: today it validates the scenario, prints the car's static
set-up and the track's figures, writes ``setup.json`` and a rerun recording
``recording.rrd`` of the 3D track surface (coloured by camber, boundaries and centre line).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from racesim.commands.check import _print_text, summarise
from racesim.outdir import prepare_output_dir
from racesim.yamlio import atomic_write_text

NAME = "demo"
HELP = "run the default job on a scenario (validate, static set-up, and every stage that exists)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    parser.add_argument("--force", action="store_true", help="replace an existing output folder")


def run(args: argparse.Namespace) -> int:
    out = prepare_output_dir(Path(args.out), force=args.force)
    summary = summarise(args.scenario)
    _print_text(summary)
    atomic_write_text(out / "setup.json", json.dumps(summary, indent=2) + "\n")
    print(f"wrote {out / 'setup.json'}")
    _record_track(args.scenario, out)
    return 0


def _record_track(scenario_path: str, out: Path) -> None:
    from racesim.recording import Recording
    from racesim.scenario import load_scenario
    from racesim.surfaces.mesh import track_mesh

    sc = load_scenario(scenario_path)
    surface = sc.track().surface(sc.surface, direction=sc.direction)
    mesh = track_mesh(surface)
    with Recording(out / "recording.rrd", recording_name=sc.name, world_z_down=False) as rec:
        rec.log_track(mesh, colour_by="camber")
    print(f"wrote {out / 'recording.rrd'} (track mesh, {len(mesh.vertices)} vertices; open with: racesim view)")
