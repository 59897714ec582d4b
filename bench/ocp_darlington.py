"""Benchmark of the minimum-lap-time solve on the synthetic Darlington (issue [F]).

Prints, for the full model on the chosen surface: NLP build time, cold solve time (initial
guess from the quasi-steady lap, whose time is listed apart; the cold start first solves the
``solver.coarse_intervals`` meshes, 60 then 120 intervals by default, and the solve time and
iterations add up all passes, listed one by one; ``s/iter`` is the final pass's), iterations, lap time, peak
memory (each configuration in its own process, so the peak is its own), and a warm re-solve
after one spring-rate change (``k_rl`` +5 %); "cold in all" includes the check for sliding tyres
that ``racesim solve`` makes (a slide would make it solve once more, which this benchmark does not
do: it prints the number of sliding spans instead). The solver options are the scenario's
(``scenarios/darlington.yaml``) with the intervals and ``--jit`` from the command line.

    .venv/bin/python bench/ocp_darlington.py                       # 250 500 1000 2000 intervals
    .venv/bin/python bench/ocp_darlington.py --intervals 500 --surface flat
    .venv/bin/python bench/ocp_darlington.py --intervals 500 --jit off   # CasADi's virtual machine only

``--jit auto`` (the default) is what ``racesim solve`` does with the shipped scenario: the interval
derivatives are compiled from 400 collocation points on (``JIT_MIN_POINTS``) when a C compiler is found (a row marked
``(jit)``). The build column then includes the one-off C compilation (about a minute) the first
time; it is cached by content hash, so later rows and runs load it: run twice for the cached figure.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def one(intervals: int, surface: str, warm: bool, jit: bool | None = None, cold_barrier: str | None = None) -> dict:
    import attrs

    from racesim.lap.guess import guess_from_qss
    from racesim.lap.options import SolverOptions
    from racesim.lap.solve import make_backend, slides
    from racesim.model import CarOnTrack
    from racesim.scenario import load_scenario

    sc = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    car = sc.car()
    surf = sc.track().surface(surface)
    model = CarOnTrack(car, surf)
    opts = attrs.evolve(sc.section("solver") or SolverOptions(), intervals=intervals, jit=jit)  # the scenario's
    if cold_barrier is not None:
        opts = attrs.evolve(opts, cold_barrier=cold_barrier)
    t0 = time.perf_counter()
    guess, qss = guess_from_qss(model, opts.qss_step, opts.guess_line)
    qss_lap = qss.lap_time_s
    qss_wall = time.perf_counter() - t0
    backend = make_backend(model, opts, progress=lambda line: None)
    build = backend.build()
    t1 = time.perf_counter()
    sol = backend.solve(guess)
    solve_wall = time.perf_counter() - t1  # all passes, with the coarse mesh's build
    t1 = time.perf_counter()
    spans = slides(model, sol, opts)  # the check racesim solve makes
    check_wall = time.perf_counter() - t1
    row = {
        "intervals": intervals,
        "jit": bool(getattr(backend, "jit", False)),
        "nlp_variables": len(sol.w) if getattr(sol, "w", None) is not None else None,
        "build_s": build,
        "solve_s": solve_wall,
        "iterations": sol.iterations,
        "s_per_iter": sol.history[-1]["solve_s"] / max(sol.history[-1]["iterations"], 1),
        "passes": [(h["intervals"], h["iterations"], round(h["solve_s"], 1)) for h in sol.history],
        "status": sol.status,
        "lap_s": float(sol.final("t")),
        "J": float(sol.J),
        "qss_s": qss_wall,
        "qss_lap_s": qss_lap,
        "slide_check_s": check_wall,
        "sliding_spans": len(spans),
    }
    if warm:
        car2 = car.replace("suspension.k_rl", car.suspension.params.k_rl * 1.05)
        model2 = CarOnTrack(car2, surf)
        t1 = time.perf_counter()
        sol2 = backend.solve(warm_start=sol, parameters=model2.parameters)
        row["warm_solve_s"] = time.perf_counter() - t1
        row["warm_iterations"] = sol2.iterations
        row["warm_lap_s"] = float(sol2.final("t"))
    row["peak_MiB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--intervals", type=int, nargs="+", default=[250, 500, 1000, 2000])
    ap.add_argument("--surface", choices=["flat", "curved"], default="curved")
    ap.add_argument(
        "--jit",
        choices=("auto", "on", "off"),
        default="auto",
        help="compile the interval derivatives (cached; see SolverOptions.jit); auto (default): as `racesim solve` "
        "decides (from 400 collocation points when a C compiler is found)",
    )
    ap.add_argument("--cold-barrier", choices=("auto", "adaptive", "monotone"), default=None,
                    help="solver.cold_barrier (default: the scenario's, auto)")  # fmt: skip
    ap.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    jit = {"auto": None, "on": True, "off": False}[args.jit]
    if args.one:
        print(json.dumps(one(args.intervals[0], args.surface, warm=True, jit=jit, cold_barrier=args.cold_barrier)))
        return 0
    print(
        f"minimum-lap-time solve, synthetic Darlington, {args.surface} surface, LGR degree 3, jit={args.jit}, "
        f"cold barrier {args.cold_barrier or 'auto'}"
    )
    head = (
        f"{'N':>5} {'vars':>7} {'build s':>8} {'solve s':>8} {'iters':>6} {'s/iter':>7} {'lap s':>7} "
        f"{'warm s':>7} {'w.iters':>7} {'peak MiB':>9} status"
    )
    print(head)
    for n in args.intervals:
        proc = subprocess.run(
            [
                sys.executable,
                __file__,
                "--one",
                "--surface",
                args.surface,
                "--intervals",
                str(n),
                "--jit",
                args.jit,
                *(["--cold-barrier", args.cold_barrier] if args.cold_barrier else []),
            ],
            capture_output=True,
            text=True,
        )
        if proc.returncode != 0:
            print(f"{n:>5} failed: {proc.stderr.strip().splitlines()[-1] if proc.stderr else proc.returncode}")
            continue
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        print(
            f"{r['intervals']:>5} {r['nlp_variables'] or 0:>7} {r['build_s']:>8.2f} {r['solve_s']:>8.1f} "
            f"{r['iterations']:>6} {r['s_per_iter']:>7.3f} {r['lap_s']:>7.3f} {r.get('warm_solve_s', 0):>7.1f} "
            f"{r.get('warm_iterations', 0):>7} {r['peak_MiB']:>9.0f} {r['status']}{' (jit)' if r['jit'] else ''}"
        )
        passes = ", ".join(f"{n_} intervals {it} it {t:.1f} s" for n_, it, t in r["passes"])
        cold = r["qss_s"] + r["build_s"] + r["solve_s"] + r["slide_check_s"]
        print(f"      cold in all {cold:.1f} s = quasi-steady guess {r['qss_s']:.1f} s (QSS lap {r['qss_lap_s']:.3f} s)"
              f" + build + solve + slide check {r['slide_check_s']:.2f} s ({r['sliding_spans']} sliding spans); "
              f"passes: {passes}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
