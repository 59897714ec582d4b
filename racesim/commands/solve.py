"""``racesim solve SCENARIO``: the minimum-lap-time optimal control problem of the paper's Section 5."""

from __future__ import annotations

import argparse
import contextlib
import json
from pathlib import Path
from typing import Any

from racesim.cliargs import DEGREE, INTERVALS
from racesim.core import exit_codes
from racesim.io.atomic import atomic_write_text
from racesim.io.outdir import FORCE_HELP, prepare_output_dir

NAME = "solve"
HELP = "minimum-lap-time optimal control (LGR collocation + IPOPT) on the scenario's track"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument(
        "--surface",
        choices=["flat", "curved", "both"],
        help="surface variant (default: the scenario's; both = curved, then flat from the curved solution)",
    )
    parser.add_argument("--out", default="out/solve", help="output folder (default out/solve)")
    parser.add_argument(
        "--intervals",
        type=INTERVALS,
        help="collocation intervals, a uniform mesh (default: scenario solver.intervals, else graded by the track's "
        "corner radii)",
    )
    parser.add_argument("--degree", type=DEGREE, help="LGR degree per interval (default 3)")
    parser.add_argument("--refine", action="store_true", help="hp mesh refinement to solver.mesh_tolerance")
    parser.add_argument("--warm-start", type=Path, help="folder (or solution.csv) of an earlier solve to start from")
    parser.add_argument("--rrd", type=Path, help="also write a rerun recording of the result(s)")
    parser.add_argument("--force", action="store_true", help=FORCE_HELP)
    parser.add_argument("--telemetry", type=Path, help="measured lap CSV: overlay page (and in the --rrd recording)")


def options_from(args: argparse.Namespace, scenario) -> object:
    import attrs

    from racesim.lap.options import SolverOptions

    opts = scenario.section("solver") or SolverOptions()
    changes = {}
    if args.intervals is not None:
        changes["intervals"] = args.intervals
    if args.degree is not None:
        changes["degree"] = args.degree
    if args.refine:
        changes["refine"] = True
    return attrs.evolve(opts, **changes) if changes else opts


def outcome_line(kind: str, s: dict[str, Any]) -> str:
    """The last line of one surface's solve; a solve that did not converge leads with that."""
    effort = (f"{s['iterations']} iterations, build {s['build_wall_s']:.2f} s, solve {s['solve_wall_s']:.1f} s, "
              f"{s['total_wall_s']:.1f} s in all")  # fmt: skip
    if not s["converged"]:
        return (f"{kind}: NOT CONVERGED ({s['status']}) after {effort}; the last iterate is saved (its lap "
                f"{s['lap_time_s']:.3f} s, constraint violation {s['max_constraint_violation']:.1e}, is no result)")  # fmt: skip
    state = "converged"
    if s["warnings"]:
        state += f" (with {len(s['warnings'])} warning{'s' if len(s['warnings']) > 1 else ''}, above)"
    return f"{kind}: {state}: lap {s['lap_time_s']:.3f} s, J {s['J']:.3f}, {effort}"


def run(args: argparse.Namespace) -> int:
    from racesim.core.interrupts import SignalGuard

    # SIGINT/SIGTERM from the very start: while loading, guessing or building they raise (the CLI exits
    # 130); during IPOPT the solver stops at its next iteration and its last iterate is written
    # (marked incomplete); while results are written they are deferred, so a result set is never cut.
    with SignalGuard() as guard:
        try:
            return _run(args, guard)
        except KeyboardInterrupt:
            guard.caught()
            raise


@contextlib.contextmanager
def _deferred(guard: Any) -> Any:
    guard.set_mode("defer")
    try:
        yield
    finally:
        guard.set_mode("raise")
    if guard.stopped():
        raise KeyboardInterrupt


def _first_solution(results: dict[str, Any], out: Path) -> Path | None:
    """The start of the second surface of ``--surface both``: the first surface's solution when it converged.

    The two surfaces are one track with and without its camber, so the first optimum is a near start for the
    second. On the Darlington (150 intervals, ``make demo``) the flat lap from the curved solution took 163
    iterations against 459 from its own quasi-steady guess and continuation, to the same optimum (J 29.210526
    both).
    """
    kind, first = next(iter(results.items()))
    if not first.summary["converged"]:
        return None
    csv = out / kind / "solution.csv"
    return csv if csv.exists() else None


def _run(args: argparse.Namespace, guard: Any) -> int:
    from racesim.lap import figures
    from racesim.lap.solve import solve_scenario
    from racesim.scenario import load_scenario

    sc = load_scenario(args.scenario)
    opts = options_from(args, sc)
    lap = None
    if args.telemetry:
        from racesim.io.telemetry import load_lap_csv

        lap = load_lap_csv(args.telemetry)
    kinds = ["curved", "flat"] if args.surface == "both" else [args.surface or sc.surface]
    if args.warm_start is not None and not args.warm_start.exists():
        from racesim.core.errors import ConfigError

        raise ConfigError("warm-start folder or file not found", file=args.warm_start)
    out = prepare_output_dir(Path(args.out), force=args.force, inputs=(args.scenario, args.warm_start, args.telemetry))
    results = {}
    for kind in kinds:
        folder = out / kind if len(kinds) > 1 else out
        folder.mkdir(parents=True, exist_ok=True)
        print(f"== {sc.name}: {kind} surface ==", flush=True)
        warm = args.warm_start
        if warm is not None and len(kinds) > 1 and (warm / kind).is_dir():
            warm = warm / kind
        elif warm is None and results:
            warm = _first_solution(results, out)
        res = solve_scenario(
            sc,
            kind,
            folder,
            opts=opts,
            warm_start=warm,
            progress=lambda line: print(line, flush=True),
            writing=_deferred(guard),
        )
        if res.summary["incomplete"]:
            print(f"{kind}: interrupted: last iterate written to {folder} (marked incomplete)", flush=True)
            return exit_codes.INTERRUPTED
        with _deferred(guard):
            figures.write_all({kind: res.table}, folder, res.model.surface)
        print(outcome_line(kind, res.summary), flush=True)
        results[kind] = res
    if len(results) > 1:
        runs = {k: r.table for k, r in results.items()}
        figures.write_all(runs, out, results["curved"].model.surface)
        compare = {k: r.summary["lap_time_s"] for k, r in results.items()}
        reference = next((r.summary.get("reference_lap_times_s") for r in results.values()), None)
        if reference:  # the track file's published lap times (Darlington: the paper's Table 1)
            compare["reference"] = reference
        atomic_write_text(out / "comparison.json", json.dumps(compare, indent=2) + "\n")
    if lap is not None:
        from racesim.report.build import solve_telemetry

        solve_telemetry(out, results, lap, args.rrd, name=sc.name)
    elif args.rrd:
        from racesim.lap.record import record_runs

        first = next(iter(results.values()))
        record_runs(args.rrd, first.model.surface, {k: r.table for k, r in results.items()}, name=sc.name)
        print(f"wrote {args.rrd}")
    print(f"wrote {out}")
    return 0 if all(r.summary["converged"] for r in results.values()) else exit_codes.NOT_CONVERGED
