"""How fast each phase of a long command stops on Ctrl-C (SIGINT) or SIGTERM.

Each case starts a racesim command as a subprocess, waits for a line that shows it has reached the
phase, sends the signal, and times the exit. It prints one row per case: phase, signal, seconds from
the signal to the exit, exit code, and what was left in the output folder. The target ([O]) is under
one second for every phase on a quiet machine; the tests check only that the stop was early and
clean (what was written), never the clock.

    .venv/bin/python bench/interrupt_latency.py                 # every case, SIGINT and SIGTERM
    .venv/bin/python bench/interrupt_latency.py --signal SIGTERM --repeat 3

Run it with nothing else on the machine: the figures are wall-clock times.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
EXE = str(Path(sys.executable).parent / "racesim")
SCENARIO = ROOT / "scenarios" / "darlington.yaml"


def _scenario(folder: Path, **solver: object) -> Path:
    """The Darlington scenario on a 60-interval mesh, with the ``solver`` keys given."""
    import yaml

    path = folder / "scenario.yaml"
    spec = {
        "schema_version": 1,
        "car": str(ROOT / "cars" / "nascar_cup.yaml"),
        "track": str(ROOT / "tracks" / "darlington.yaml"),
        "surface": "curved",
        "solver": {"intervals": 60, "qss_step": 10.0, **solver},
    }
    path.write_text(yaml.safe_dump(spec))
    return path


def cases(folder: Path) -> list[tuple[str, list[str], str, dict[str, str]]]:
    """(phase, racesim arguments, the line that shows the phase has begun, extra environment)."""
    solve = str(_scenario(folder, max_iter=3000))
    cold_cache = {"RACESIM_CACHE_DIR": str(folder / "cache")}
    return [
        ("simulate: compiling the step", ["simulate", str(SCENARIO), "--laps", "1"], "simulate: ", cold_cache),
        ("simulate: stepping", ["simulate", str(SCENARIO), "--laps", "30"], "  t = ", {}),
        ("qss: station solves", ["qss", str(SCENARIO), "--step", "4"], "QSS lap:", {}),
        ("solve: quasi-steady guess", ["solve", solve], "initial guess: ", {}),
        ("solve: IPOPT iterations", ["solve", solve], "  5  ", {}),
        ("solve: second continuation level", ["solve", str(SCENARIO), "--intervals", "500"], "-- continuation 2", {}),
    ]


def measure(args: list[str], ready: str, env: dict[str, str], signum: int, out: Path) -> tuple[float, int]:
    """Seconds from the signal to the exit, and the exit code."""
    proc = subprocess.Popen(
        [EXE, *args, "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1", **env},
    )
    seen = threading.Event()

    def read() -> None:
        for line in proc.stdout:
            if ready in line:
                seen.set()

    threading.Thread(target=read, daemon=True).start()
    if not seen.wait(300):
        proc.kill()
        raise SystemExit(f"never saw {ready!r} from racesim {' '.join(args)}")
    proc.send_signal(signum)
    t0 = time.perf_counter()
    proc.wait(timeout=120)
    return time.perf_counter() - t0, proc.returncode


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--signal", choices=("SIGINT", "SIGTERM", "both"), default="both")
    parser.add_argument("--repeat", type=int, default=1, help="runs per case (the worst is printed)")
    args = parser.parse_args()
    names = ("SIGINT", "SIGTERM") if args.signal == "both" else (args.signal,)
    print(f"{'phase':32s} {'signal':8s} {'stop s':>7s} {'exit':>5s}  left in the output folder")
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp)
        for k, (phase, argv, ready, env) in enumerate(cases(base)):
            for name in names:
                worst, code, left = 0.0, 0, []
                for r in range(args.repeat):
                    out = base / f"out_{k}_{name}_{r}"
                    if "RACESIM_CACHE_DIR" in env:
                        env = {**env, "RACESIM_CACHE_DIR": str(base / f"cache_{k}_{name}_{r}")}
                    took, code = measure(argv, ready, env, getattr(signal, name), out)
                    worst = max(worst, took)
                    left = sorted(p.name for p in out.iterdir()) if out.exists() else []
                print(f"{phase:32s} {name:8s} {worst:7.2f} {code:5d}  {', '.join(left)}", flush=True)


if __name__ == "__main__":
    main()
