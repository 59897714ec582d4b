"""Regenerate ``tests/sim/data/darlington_curved_refined.csv``, the replay test's reference lap.

The reference is the curved-Darlington minimum-lap-time solution after hp mesh refinement to the
solver's tolerance (``racesim solve scenarios/darlington.yaml --surface curved --refine``, from 60
intervals, ``mesh_tolerance`` 1e-3): only such a solution is a trajectory of the model between its
collocation points, so only it can be replayed (a uniform 40-150 interval solution has mesh errors
of 0.2-2 and no closed-loop driver can follow it through the turns). The solve takes about ten
minutes, too long for the suite, so its result is kept here, trimmed to the columns the Replay
driver reads, with the SHA-256 of the car and track files it was made from: the test refuses a
reference made from other files.

    .venv/bin/python tests/sim/make_replay_reference.py                 # solve, then write
    .venv/bin/python tests/sim/make_replay_reference.py --from-solution out/refined/solution.csv
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import attrs
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "tests" / "sim" / "data" / "darlington_curved_refined.csv"
SOURCES = (ROOT / "cars" / "nascar_cup.yaml", ROOT / "tracks" / "darlington.yaml")


def source_hashes() -> dict[str, str]:
    """SHA-256 of the car and track files, keyed by their path relative to the repository."""
    return {str(p.relative_to(ROOT)): hashlib.sha256(p.read_bytes()).hexdigest() for p in SOURCES}


def _solve(folder: Path) -> Path:
    from racesim.lap.options import SolverOptions
    from racesim.lap.solve import solve_scenario
    from racesim.scenario import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    opts = attrs.evolve(SolverOptions(), intervals=60, refine=True, mesh_tolerance=1e-3, refine_passes=12)
    res = solve_scenario(sc, "curved", folder, opts=opts, progress=lambda line: print(line, flush=True))
    if not res.summary["converged"] or res.summary["mesh_error"] > opts.mesh_tolerance:
        raise SystemExit(f"refined solve did not reach its tolerance: {res.summary}")
    return folder / "solution.csv"


def write_reference(solution: Path) -> Path:
    from racesim.drivers.replay import COLUMNS, OPTIONAL
    from racesim.io.atomic import atomic_write_text
    from racesim.io.csvio import format_csv, read_csv

    summary = json.loads((solution.parent / "summary.json").read_text(encoding="utf-8"))
    table = read_csv(solution, required=COLUMNS)
    names = [n for n in ("s", "t", *COLUMNS[1:], *OPTIONAL) if n in table.header]
    data = np.column_stack([table.column(n) for n in names])
    comments = [
        "racesim replay reference: curved synthetic Darlington, hp-refined minimum-lap-time solution (SI units)",
        "regenerate: .venv/bin/python tests/sim/make_replay_reference.py",
        f"lap_time_s {summary['lap_time_s']!r} mesh_error {summary['mesh_error']!r} intervals {summary['intervals']}",
        *(f"sha256 {path} {digest}" for path, digest in source_hashes().items()),
    ]
    REFERENCE.parent.mkdir(parents=True, exist_ok=True)
    return atomic_write_text(REFERENCE, format_csv(names, data, comments))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--from-solution", type=Path, help="an existing refined solution.csv (summary.json beside it)")
    ap.add_argument("--work", type=Path, default=ROOT / "out" / "replay_reference", help="folder for the solve")
    args = ap.parse_args(argv)
    solution = args.from_solution or _solve(args.work)
    print(f"wrote {write_reference(solution)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
