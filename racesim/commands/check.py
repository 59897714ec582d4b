"""``racesim check FILE [--json]``: validate a car, track, scenario or sweep file and summarise it."""

from __future__ import annotations

import argparse
import json
from typing import Any

from racesim.core.errors import ConfigError
from racesim.io import yamlio

NAME = "check"
HELP = "validate a car, track, scenario or sweep file and print a summary"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="car, track, scenario or sweep YAML file")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def car_summary(car: Any) -> dict[str, Any]:
    ch = car.chassis
    out: dict[str, Any] = {
        "kind": "car",
        "name": car.name,
        "mass_kg": ch.mass,
        "setup_mass_kg": ch.setup_mass,
        "driver_mass_kg": ch.driver_mass,
        "tyres": {c: car.tyres[c].key or type(car.tyres[c]).__name__ for c in car.tyres},
        "aero": None if car.aero is None else (car.aero.key or type(car.aero).__name__),
        "suspension": car.suspension.key or type(car.suspension).__name__,
        "powertrain": car.powertrain.key or type(car.powertrain).__name__,
    }
    setup = car.static_setup()
    out["static_setup"] = {
        "c": setup.c,
        "d": setup.d,
        "X": list(setup.X),
        "p": list(setup.p),
        "order": ["fr", "fl", "rr", "rl"],
    }
    return out


def named_models(sc: Any) -> dict[str, str]:
    """Resolve every model class the scenario names outside the car and track files (the driver, the
    optimal-control backend): an unknown or misspelt one is a ConfigError now, not at solve or simulate."""
    from racesim.core import registry

    found: dict[str, str] = {}
    driver = sc.section("driver")
    if driver:
        section = dict(driver)
        file = section.pop("_file", sc.source)
        model = section.get("model", "path_following")
        found["driver"] = registry.resolve("drivers", model, file=file, key="driver.model").__name__
    solver = sc.section("solver")
    backend = getattr(solver, "backend", None)
    if backend is not None:
        found["backend"] = registry.resolve("ocp_backends", backend, file=sc.source, key="solver.backend").__name__
    return found


def sweep_summary(path: str) -> dict[str, Any]:
    """A sweep file checked as far as it can be without solving: its keys, its scenario (and every model that
    names), the parameter paths and every value the points will set (within each parameter's range)."""
    from racesim.scenario import load_scenario
    from racesim.sweep.config import checked_points, load_sweep

    cfg = load_sweep(path)
    sc = load_scenario(cfg.scenario)
    named_models(sc)
    car = sc.car()
    paths, pts = checked_points(cfg, car)
    return {"kind": "sweep", "name": cfg.name, "scenario": str(cfg.scenario), "method": cfg.method,
            "parameters": paths, "points": len(pts), "workers": cfg.workers}  # fmt: skip


def summarise(path: str) -> dict[str, Any]:
    from racesim.car import car_from_mapping
    from racesim.scenario import file_kind, scenario_from_mapping

    data = yamlio.load(path)
    kind = file_kind(data)
    if kind == "car":
        return car_summary(car_from_mapping(data, file=path))
    if kind == "sweep":
        return sweep_summary(path)
    if kind == "scenario":
        sc = scenario_from_mapping(data, file=path)
        named_models(sc)
        car = sc.car()
        out: dict[str, Any] = {
            "kind": "scenario",
            "name": sc.name,
            "car": str(sc.car_path),
            "track": str(sc.track_path),
            "direction": sc.direction,
            "surface": sc.surface,
            "sections": sorted(sc.sections),
            "car_summary": car_summary(car),
        }
        try:
            from racesim.track import track_summary
        except ImportError:
            return out
        out["track_summary"] = track_summary(sc.track())
        return out
    if kind == "track":
        from racesim.track import load_track, track_summary

        return track_summary(load_track(path))
    raise ConfigError(
        "cannot tell what this file is",
        file=path,
        expected="a car (chassis, tyres), track, scenario (car, track) or sweep (scenario, parameters) file",
    )


def _print_text(summary: dict[str, Any]) -> None:
    kind = summary.get("kind")
    print(f"{kind}: {summary.get('name')}  -- OK")
    car = summary if kind == "car" else summary.get("car_summary")
    if kind == "sweep":
        print(f"  scenario: {summary['scenario']}\n  {summary['points']} points ({summary['method']}) over "
              f"{', '.join(summary['parameters'])}; {summary['workers']} workers")  # fmt: skip
    if kind == "scenario":
        print(
            f"  car: {summary['car']}\n  track: {summary['track']}\n  direction: {summary['direction']}, surface: {summary['surface']}"
        )
    if car:
        print(
            f"  mass {car['mass_kg']:.2f} kg (set-up {car['setup_mass_kg']:.2f} kg + driver {car['driver_mass_kg']:.2f} kg)"
        )
        print(
            f"  tyres {car['tyres']}, aero {car['aero']}, suspension {car['suspension']}, powertrain {car['powertrain']}"
        )
        st = car.get("static_setup")
        if st:
            print("  static set-up (Appendix 5), corners fr, fl, rr, rl:")
            print(f"    c = {st['c']:+.6f} m, d = {st['d']:+.6f} m")
            print("    X = [" + ", ".join(f"{v:.7f}" for v in st["X"]) + "] m")
            print("    p = [" + ", ".join(f"{v:+.7f}" for v in st["p"]) + "] m")
    track = summary if kind == "track" else summary.get("track_summary")
    if track:
        for k, v in track.items():
            if k not in ("kind", "name"):
                print(f"  track {k}: {v}")


def run(args: argparse.Namespace) -> int:
    summary = summarise(args.file)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        _print_text(summary)
    return 0
