"""``racesim sweep FILE``: set-up sweeps (many warm-started minimum-lap-time solves) on Dask."""

from __future__ import annotations

import argparse
from pathlib import Path

from racesim.cliargs import DEGREE, INTERVALS, ITERATIONS, whole
from racesim.core import exit_codes
from racesim.sweep.config import MAX_WORKERS

NAME = "sweep"
HELP = "set-up sweep: many minimum-lap-time solves over car parameters on a Dask cluster"
DESCRIPTION = (
    "Solve the nominal car once, then one optimal-control solve per point, each re-using the built NLP with the "
    "point's car parameters and warm-started from its nearest solved neighbour or the nominal solution "
    "(sweep.warm_start). FILE is a sweep YAML (schema_version, "
    "scenario, parameters, method, count, seed, ...) or a scenario (its sweep: section and/or --set). Results: "
    "OUT/results.parquet, best.csv, sensitivity.png; re-running into the same OUT solves only the missing points."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="sweep YAML or scenario YAML")
    parser.add_argument(
        "--set",
        dest="sets",
        action="append",
        default=[],
        metavar="PATH=VALUES",
        help="parameter and values, e.g. car.suspension.k_rl=40e3:80e3:5 (start:stop:count), "
        "car.powertrain.brake_balance=0.43,0.45,0.47 (list), or start:stop (a range for random/lhs); repeatable",
    )
    parser.add_argument("--method", choices=["grid", "random", "lhs"], help="sampling (default: the file's or grid)")
    parser.add_argument("--count", type=whole(1, 100_000), help="number of points for random / lhs")
    parser.add_argument("--seed", type=whole(0, 2**32 - 1), help="random seed for random / lhs (default 0)")
    parser.add_argument("--surface", choices=["flat", "curved"], help="surface variant (default: the scenario's)")
    parser.add_argument("--intervals", type=INTERVALS, help="collocation intervals (default: the scenario's)")
    parser.add_argument("--degree", type=DEGREE, help="LGR degree per interval")
    parser.add_argument("--max-iter", type=ITERATIONS, help="IPOPT iteration limit of the nominal and the points")
    parser.add_argument("--point-max-iter", type=ITERATIONS, help="IPOPT iteration limit of each point")
    parser.add_argument(
        "--workers", type=whole(1, MAX_WORKERS), help=f"local Dask worker processes (default 2, at most {MAX_WORKERS})"
    )
    parser.add_argument("--threads-per-worker", type=whole(1, 64), help="threads per local worker (default 1)")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="existing Dask scheduler, e.g. tcp://host:8786")
    parser.add_argument("--best", type=whole(1, 100_000), help="number of best points to list (default 10)")
    parser.add_argument("--out", default="out/sweep", help="output folder (default out/sweep); re-use it to resume")
    parser.add_argument("--force", action="store_true", help="start afresh, replacing an earlier sweep in --out")


def config_from(args: argparse.Namespace):
    import attrs

    from racesim.core.errors import ConfigError
    from racesim.sweep import load_sweep, parse_set

    cfg = load_sweep(args.file)
    dims = {d.path: d for d in cfg.dims}
    for text in args.sets:
        d = parse_set(text)
        dims[d.path] = d
    changes = {"dims": tuple(dims.values())}
    for name in (
        "method",
        "count",
        "seed",
        "surface",
        "point_max_iter",
        "workers",
        "threads_per_worker",
        "scheduler",
        "best",
    ):
        value = getattr(args, name)
        if value is not None:
            changes[name] = value
    for name in ("count", "workers", "threads_per_worker", "best", "point_max_iter"):
        if changes.get(name) is not None and changes[name] < 1:
            raise ConfigError("must be at least 1", key=f"--{name.replace('_', '-')}", found=changes[name])
    return attrs.evolve(cfg, **changes)


def run(args: argparse.Namespace) -> int:
    """SIGINT and SIGTERM (handler installed first) both raise KeyboardInterrupt in Python code: the runner
    keeps the finished points and marks the folder interrupted; before the folder opens nothing is written."""
    from racesim.core.interrupts import SignalGuard

    with SignalGuard(hook=False):  # SIGTERM behaves as Ctrl-C
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    import sys

    from racesim.sweep.runner import format_result, run_sweep

    cfg = config_from(args)
    overrides = {"intervals": args.intervals, "degree": args.degree, "max_iter": args.max_iter}
    outcome = run_sweep(
        cfg, Path(args.out), force=args.force, solver_overrides=overrides, log=lambda s: print(s, flush=True)
    )
    print(format_result(outcome), flush=True)
    print(f"wrote {outcome.out}", flush=True)
    if outcome.state == "interrupted":
        print(
            f"racesim: interrupted: {outcome.done} of {outcome.total} points kept in {outcome.out} "
            "(run the same command again to solve the rest)",
            file=sys.stderr,
        )
        return exit_codes.INTERRUPTED
    return 0
