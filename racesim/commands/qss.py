"""``racesim qss SCENARIO [--out DIR]``: the quasi-steady-state lap (g-g-v envelope + speed profile).

Ctrl-C or SIGTERM during the solve stops it within a station solve, writes only
``summary.json`` with ``"complete": false`` (no profile, no picture) and exits 130. A signal
that arrives while the results are being written is deferred until they are all written.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path
from typing import Any

from racesim.cliargs import finite
from racesim.core import exit_codes
from racesim.io.atomic import atomic_write_text
from racesim.io.outdir import FORCE_HELP, prepare_output_dir

NAME = "qss"
HELP = "quasi-steady-state lap: envelope from the full model, speed profile on the centre line"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--out", default="out/qss", help="output folder")
    parser.add_argument("--surface", choices=["flat", "curved"], help="override the scenario's surface")
    parser.add_argument(
        "--step", type=finite(0.5, 1000.0, unit="m"), help="station spacing, m (default: the scenario's qss.step, 10)"
    )
    parser.add_argument("--force", action="store_true", help=FORCE_HELP)


class _Interrupts:
    """SIGINT/SIGTERM while solving: raise KeyboardInterrupt at the next Python-level call.

    IPOPT under CasADi (``error_on_fail: False``) turns a KeyboardInterrupt raised inside its own
    interrupt check into a failed station that the QSS code then retries, so the handler only
    records the signal and a profile hook raises in Python code between solver calls. With
    ``deferred`` set (while writing) the signal is only recorded.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self.deferred = False
        self._old: dict[int, Any] = {}

    def __enter__(self) -> _Interrupts:
        self._old = {s: signal.signal(s, self._handler) for s in (signal.SIGINT, signal.SIGTERM)}
        return self

    def __exit__(self, *exc: object) -> None:
        sys.setprofile(None)
        for s, h in self._old.items():
            signal.signal(s, h)

    def _handler(self, signum: int, frame: Any) -> None:
        self.signum = signum
        if not self.deferred:
            sys.setprofile(self._profile)

    @staticmethod
    def _profile(frame: Any, event: str, arg: Any) -> None:
        if event in ("call", "c_call"):
            sys.setprofile(None)
            raise KeyboardInterrupt


def run(args: argparse.Namespace) -> int:
    from racesim.qss.options import QSSOptions
    from racesim.qss.profile import solve_qss
    from racesim.qss.report import write_profile
    from racesim.scenario import load_scenario

    sc = load_scenario(args.scenario)
    surface_kind = args.surface or sc.surface
    step = args.step if args.step is not None else sc.section("qss", QSSOptions()).step
    out = prepare_output_dir(Path(args.out), force=args.force, inputs=(args.scenario,))
    summary: dict[str, Any] = {
        "complete": False,
        "stop_reason": "interrupted",
        "surface": surface_kind,
        "track": str(sc.track_path),
        "car": str(sc.car_path),
    }
    with _Interrupts() as guard:
        try:
            model = sc.model(surface_kind)
            print(f"QSS lap: {sc.name}, {surface_kind} surface, stations every {step:g} m", flush=True)
            res = solve_qss(model, step=step)
            guard.deferred = True
            sys.setprofile(None)
        except KeyboardInterrupt:
            guard.deferred = True
            atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
            print(f"racesim qss: interrupted; wrote {out}/summary.json (complete: false) only", file=sys.stderr)
            return exit_codes.INTERRUPTED
        summary.update(
            {
                "complete": True,
                "stop_reason": "finished",
                "lap_time_s": res.lap_time_s,
                "wall_s": res.wall_s,
                "converged": res.converged,
                "stations": len(res.s),
                "failed_stations_s": [float(x) for x in res.failed_s],
                "min_speed_mps": float(res.speed.min()),
                "max_speed_mps": float(res.speed.max()),
            }
        )
        write_profile(out, res)
        atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")  # last: marks the set complete
    print(
        f"lap time {res.lap_time_s:.3f} s (speed {res.speed.min():.1f}-{res.speed.max():.1f} m/s), wall {res.wall_s:.1f} s"
    )
    if res.failed_s:
        from racesim.lap.guess import describe_failed_stations

        print(describe_failed_stations(res))
    print(f"wrote {out}/summary.json, speed_profile.csv, speed_profile.png")
    return 0 if res.converged else 3
