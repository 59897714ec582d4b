"""``racesim plugins``: list the registered components of every kind."""

from __future__ import annotations

import argparse
import json
import warnings

from racesim.core import registry

NAME = "plugins"
HELP = "list registered components (built-in and plug-ins)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print as JSON")


def run(args: argparse.Namespace) -> int:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        table = registry.describe()
    if args.json:
        print(json.dumps(table, indent=2))
        return 0
    for kind, rows in table.items():
        print(f"{registry.GROUPS[kind]}:")
        if not rows:
            print("  (none)")
        for key, where in rows.items():
            print(f"  {key:20s} {where}")
    return 0
