"""``racesim docs [--check] [--out DIR]``: regenerate (or check) the YAML and CLI references.

Writes ``yaml_reference.md`` and ``cli_reference.md`` (see :mod:`racesim.docgen`); both are
rendered before either is written, and each is written atomically. ``--check`` writes nothing
and exits 1 when a file is missing or differs from what the code generates now.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from racesim import docgen
from racesim.core import exit_codes

NAME = "docs"
HELP = "regenerate docs/yaml_reference.md and docs/cli_reference.md from the code (or --check them)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out", default=None, help="docs folder (default: docs/ of the racesim source tree, else ./docs)"
    )
    parser.add_argument(
        "--check", action="store_true", help="write nothing; exit 1 if a generated file is missing or out of date"
    )


def run(args: argparse.Namespace) -> int:
    out = Path(args.out) if args.out else docgen.default_docs_dir()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rendered = docgen.render()
    for w in caught:
        if str(w.message).startswith("racesim docs:"):
            print(f"racesim: warning: {w.message}", file=sys.stderr)
    if args.check:
        stale = docgen.stale_files(out, rendered)
        if stale:
            names = ", ".join(str(out / n) for n in stale)
            print(
                f"racesim docs: out of date: {names}; run `racesim docs` (or `.venv/bin/racesim docs`) to regenerate",
                file=sys.stderr,
            )
            return exit_codes.STALE
        print(f"racesim docs: {', '.join(str(out / n) for n in rendered)} up to date")
        return 0
    from racesim.io.atomic import atomic_write_text

    out.mkdir(parents=True, exist_ok=True)
    for name, text in rendered.items():
        atomic_write_text(out / name, text)
        print(f"wrote {out / name}")
    return 0
