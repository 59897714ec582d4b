"""``racesim demo SCENARIO --out DIR``: the project's main job on a scenario (what ``make demo`` runs).

It grows as capabilities land: today it validates the scenario, prints the car's static
set-up and writes ``setup.json``.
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
    return 0
