"""``racesim qss SCENARIO [--out DIR]``: the quasi-steady-state lap (g-g-v envelope + speed profile)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from racesim.outdir import prepare_output_dir
from racesim.yamlio import atomic_write_text

NAME = "qss"
HELP = "quasi-steady-state lap: envelope from the full model, speed profile on the centre line"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--out", default="out/qss", help="output folder")
    parser.add_argument("--surface", choices=["flat", "curved"], help="override the scenario's surface")
    parser.add_argument("--step", type=float, default=10.0, help="station spacing, m (default 10)")
    parser.add_argument("--force", action="store_true", help="replace an existing output folder")


def run(args: argparse.Namespace) -> int:
    from racesim.model import CarOnTrack
    from racesim.qss.profile import solve_qss
    from racesim.qss.report import write_profile
    from racesim.scenario import load_scenario

    sc = load_scenario(args.scenario)
    surface_kind = args.surface or sc.surface
    out = prepare_output_dir(Path(args.out), force=args.force)
    track = sc.track()
    surface = track.surface(surface_kind, direction=sc.direction)
    model = CarOnTrack(sc.car(), surface)
    print(f"QSS lap: {sc.name}, {surface_kind} surface, stations every {args.step} m")
    res = solve_qss(model, step=args.step)
    summary = {
        "lap_time_s": res.lap_time_s,
        "wall_s": res.wall_s,
        "converged": res.converged,
        "surface": surface_kind,
        "track": str(sc.track_path),
        "car": str(sc.car_path),
        "stations": len(res.s),
        "min_speed_mps": float(res.speed.min()),
        "max_speed_mps": float(res.speed.max()),
    }
    write_profile(out, res)
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    print(
        f"lap time {res.lap_time_s:.3f} s (speed {res.speed.min():.1f}-{res.speed.max():.1f} m/s), wall {res.wall_s:.1f} s"
    )
    print(f"wrote {out}/summary.json, speed_profile.csv, speed_profile.png")
    return 0 if res.converged else 3
