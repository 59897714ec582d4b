"""``racesim report DIR [--telemetry CSV] [--out REPORT_DIR] [--force]``.

Renders the results in DIR (a ``racesim solve`` folder, with ``curved/`` and ``flat/`` for
``--surface both``, and/or ``racesim simulate`` folders) into one PNG page per topic plus
``index.png``, ``index.md``, ``index.html`` and ``report.json``; ``--telemetry`` overlays a
measured lap (speed trace and lap-time delta to the reference run).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from racesim.io.outdir import FORCE_HELP

NAME = "report"
HELP = "figure pages and an index (lap times beside the paper's Table 1) from solve/simulate results"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dir", type=Path, help="a solve or simulate output folder")
    parser.add_argument("--telemetry", type=Path, help="measured lap CSV to overlay (racesim.io.telemetry format)")
    parser.add_argument("--out", type=Path, help="report folder (default DIR/report)")
    parser.add_argument("--force", action="store_true", help=FORCE_HELP)


def run(args: argparse.Namespace) -> int:
    from racesim.io.outdir import prepare_output_dir
    from racesim.report.build import build_report, prepare

    prepared = prepare(args.dir, args.telemetry)
    out = prepare_output_dir(args.out or args.dir / "report", force=args.force, inputs=(args.dir, args.telemetry))
    rep = build_report(args.dir, out, prepared=prepared)
    for row in rep.rows:
        if row.report_s is not None:
            paper = f" (paper {row.paper_s:.2f} s)" if row.paper_s is not None else ""
            print(f"{row.case}: {row.report_s:.3f} s{paper}; {row.note}")
    for note in rep.notes:
        print(note)
    print(f"wrote {len(rep.pages)} pages and {out}/index.png, index.md, index.html")
    return 0
