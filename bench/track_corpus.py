"""The public-circuit corpus: fit and solve every circuit with the default car and default settings.

For each survey ``CIRCUIT.csv`` in the corpus folder (default ``../shared/data/tracks``: 24 circuits of
the TUM racetrack database, plan view, 2-7 km) this runs what a new user runs, as subprocesses,
with no per-track option::

    racesim fit-track CIRCUIT.csv --out OUT/CIRCUIT/CIRCUIT.yaml --quiet
    racesim solve OUT/CIRCUIT/scenario.yaml --out OUT/CIRCUIT/flat[_reverse]

(the scenario names ``cars/nascar_cup.yaml``, the fitted track, ``surface: flat`` and nothing else, so
every solver setting is the default, derived from the track where the default is ``auto``). It prints
one row per circuit and direction as it finishes: length, fit time and edge RMS, solve time,
iterations, lap time, mean speed, converged, slide warnings; then the totals. Rows are also written
to ``OUT/corpus.json`` and a markdown table to ``OUT/corpus.md``.

    .venv/bin/python bench/track_corpus.py                          # all circuits, forward
    .venv/bin/python bench/track_corpus.py --reverse                # forward and reverse
    .venv/bin/python bench/track_corpus.py --only Spa,Norisring --out out/corpus_some
    .venv/bin/python bench/track_corpus.py --workers 2               # robustness sweep, not timings
    .venv/bin/python bench/track_corpus.py --reverse-only --from-end --out out/corpus_rev  # beside a forward run
    .venv/bin/python bench/track_corpus.py --collect out/corpus out/corpus_rev --out out/corpus_all

Run it with nothing else on the machine: the solve times are wall-clock times.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RACESIM = [sys.executable, "-m", "racesim"]
COLUMNS = ("circuit", "dir", "length_m", "fit_s", "fit_rms_cm", "solve_s", "iterations", "intervals",
           "lap_s", "mean_mps", "converged", "slides")  # fmt: skip


TIMEOUT_S = None  # set from --timeout: a solve still running then is interrupted (it keeps its last iterate)


def run(cmd: list[str], log: Path, timeout: float | None = None) -> tuple[int, float]:
    """Run ``cmd`` with its output in ``log``; return the exit code and the wall time, s.

    After ``timeout`` seconds the command gets SIGINT (racesim then writes what it has and exits 130)
    and, 30 s later, SIGKILL.
    """
    t0 = time.perf_counter()
    with log.open("w") as fh:
        proc = subprocess.Popen(cmd, stdout=fh, stderr=subprocess.STDOUT)
        try:
            code = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGINT)
            try:
                code = proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                code = proc.wait()
    return code, time.perf_counter() - t0


def fit(csv: Path, folder: Path) -> dict:
    """``racesim fit-track`` with default options; the report's length and edge RMS."""
    track = folder / f"{csv.stem}.yaml"
    code, wall = run([*RACESIM, "fit-track", str(csv), "--out", str(track), "--quiet", "--force"], folder / "fit.log")
    row = {"fit_s": wall, "fit_ok": code == 0, "track": track}
    report = folder / f"{csv.stem}_fit_report.json"
    if code == 0 and report.exists():
        rep = json.loads(report.read_text())
        row["length_m"] = rep["length_m"]
        edges = [v["rms_m"] for k, v in rep["residuals"].items() if "edge" in k]
        row["fit_rms_cm"] = 100.0 * max(edges) if edges else float("nan")
    return row


def solve(name: str, track: Path, folder: Path, direction: str) -> dict:
    """``racesim solve`` on a scenario with the default car and settings; the summary's figures."""
    scenario = folder / f"scenario_{direction}.yaml"
    scenario.write_text(
        f"schema_version: 1\nname: {name} ({direction})\ncar: {ROOT / 'cars' / 'nascar_cup.yaml'}\n"
        f"track: {track.name}\ndirection: {direction}\nsurface: flat\n"
    )
    out = folder / ("flat" if direction == "forward" else f"flat_{direction}")
    code, wall = run(
        [*RACESIM, "solve", str(scenario), "--out", str(out), "--force"],
        folder / f"solve_{direction}.log",
        timeout=TIMEOUT_S,
    )
    row = {"solve_s": wall, "exit": code, "timed_out": code == 130}
    summary = out / "summary.json"
    if summary.exists():
        s = json.loads(summary.read_text())
        row.update(
            iterations=s["iterations"],
            intervals=s["intervals"],
            lap_s=s["lap_time_s"],
            converged=s["converged"],
            slides=len(s.get("sliding", [])),
            qss_lap_s=s.get("qss_lap_time_s"),
        )
    return row


def fmt(row: dict) -> str:
    def cell(key: str, spec: str) -> str:
        value = row.get(key)
        return format(value, spec) if isinstance(value, (int, float)) and not isinstance(value, bool) else str(value)

    return (
        f"{row['circuit']:14s} {row['dir']:7s} {cell('length_m', '7.0f')} {cell('fit_s', '6.1f')} "
        f"{cell('fit_rms_cm', '6.1f')} {cell('solve_s', '7.1f')} {cell('iterations', '5d')} {cell('intervals', '5d')} "
        f"{cell('lap_s', '8.2f')} {cell('mean_mps', '6.1f')} {row.get('converged', '-')!s:>9s} "
        f"{cell('slides', '3d')}"
    )


HEADER = (
    f"{'circuit':14s} {'dir':7s} {'len m':>7s} {'fit s':>6s} {'rms cm':>6s} {'solve s':>7s} {'iter':>5s} "
    f"{'intv':>5s} {'lap s':>8s} {'m/s':>6s} {'converged':>9s} {'sl':>3s}"
)


def markdown(rows: list[dict]) -> str:
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for r in rows:
        cells = []
        for k in COLUMNS:
            v = r.get(k, "")
            cells.append(f"{v:.2f}" if isinstance(v, float) else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tracks", type=Path, default=ROOT.parent / "shared" / "data" / "tracks")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "corpus")
    ap.add_argument("--only", help="comma-separated circuit names (file stems)")
    ap.add_argument("--reverse", action="store_true", help="also solve every circuit in the reverse direction")
    ap.add_argument("--reverse-only", action="store_true", help="solve every circuit in the reverse direction only")
    ap.add_argument("--from-end", action="store_true", help="take the circuits in reverse alphabetical order")
    ap.add_argument(
        "--workers",
        type=int,
        default=1,
        help="circuits at a time (default 1; with more, each solve has one BLAS thread and the times are not "
        "a quiet machine's)",
    )
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds before a solve is interrupted (default 900)")
    ap.add_argument("--collect", type=Path, nargs="+", metavar="FOLDER",
                    help="solve nothing: one table from the corpus.json of earlier runs, into --out")  # fmt: skip
    args = ap.parse_args()
    if args.collect:
        return collect(args.collect, args.out)
    global TIMEOUT_S
    TIMEOUT_S = args.timeout
    files = sorted(args.tracks.glob("*.csv"))
    if args.only:
        wanted = set(args.only.split(","))
        files = [f for f in files if f.stem in wanted]
    if not files:
        print(f"no survey files in {args.tracks}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    if args.workers > 1:
        os.environ["OPENBLAS_NUM_THREADS"] = "1"  # the subprocesses inherit it
    print(HEADER, flush=True)
    directions = ("reverse",) if args.reverse_only else ("forward", "reverse") if args.reverse else ("forward",)
    if args.from_end:
        files = files[::-1]
    rows: list[dict] = []

    def one(csv: Path) -> list[dict]:
        folder = args.out / csv.stem
        folder.mkdir(parents=True, exist_ok=True)
        fitted = fit(csv, folder)
        done = []
        for direction in directions:
            row = {"circuit": csv.stem, "dir": direction, **{k: v for k, v in fitted.items() if k != "track"}}
            if fitted["fit_ok"]:
                row.update(solve(csv.stem, fitted["track"], folder, direction))
                if row.get("lap_s"):
                    row["mean_mps"] = row["length_m"] / row["lap_s"]
            done.append(row)
        return done

    with ThreadPoolExecutor(max_workers=args.workers) as pool:  # each job is subprocesses: threads suffice
        for job in as_completed([pool.submit(one, f) for f in files]):  # a row as soon as its circuit is done
            for row in job.result():
                rows.append(row)
                print(fmt(row), flush=True)
            (args.out / "corpus.json").write_text(json.dumps(rows, indent=1, default=str) + "\n")
    return report(rows, len(files), args.out)


def report(rows: list[dict], n_files: int, out: Path) -> int:
    """Print the totals of ``rows`` and write ``out/corpus.md``; 0 when every solve converged cleanly."""
    rows.sort(key=lambda r: (r["circuit"], r["dir"]))
    solved = [r for r in rows if r.get("converged")]
    fitted_n = len({r["circuit"] for r in rows if r.get("fit_ok")})
    clean = [r for r in solved if not r.get("slides")]
    print(
        f"totals: {fitted_n}/{n_files} fitted; {len(solved)}/{len(rows)} solves converged, {len(clean)} without "
        f"slide warnings; fit {sum(r.get('fit_s', 0) for r in rows):.0f} s, solve "
        f"{sum(r.get('solve_s', 0) for r in rows):.0f} s in all"
    )
    if solved:
        speeds = [r["mean_mps"] for r in solved]
        print(f"mean speed {min(speeds):.1f}-{max(speeds):.1f} m/s over the converged laps")
    out.mkdir(parents=True, exist_ok=True)
    (out / "corpus.md").write_text(markdown(rows))
    return 0 if len(clean) == len(rows) else 1


def collect(folders: list[Path], out: Path) -> int:
    """``--collect``: one table from the ``corpus.json`` of earlier runs (e.g. forward and reverse run apart);
    a circuit and direction in more than one folder keeps the row of the last folder (a re-run)."""
    kept = {(r["circuit"], r["dir"]): r for folder in folders for r in json.loads((folder / "corpus.json").read_text())}
    rows = list(kept.values())
    print(HEADER)
    for row in sorted(rows, key=lambda r: (r["circuit"], r["dir"])):
        print(fmt(row))
    return report(rows, len({r["circuit"] for r in rows}), out)


if __name__ == "__main__":
    raise SystemExit(main())
