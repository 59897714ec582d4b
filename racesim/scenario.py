"""Scenario files: which car on which track, running direction, surface variant, options.

Layout::

    schema_version: 1
    name: Darlington, paper car
    car: ../cars/nascar_cup.yaml          # path relative to this file
    track: ../tracks/darlington.yaml
    direction: forward                    # forward | reverse (Appendix 1)
    surface: curved                       # flat | curved
    solver: {...}                         # optimal-control options (racesim.ocp)
    simulation: {...}                     # time-stepper options (racesim.sim)
    driver: {model: path_following, ...}  # forward-simulation driver

Sections other issues own are validated by the option classes registered in
:data:`SECTIONS`; a section nobody has registered yet is kept as a plain mapping.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import attrs

from racesim.car import Car, load_car
from racesim.core.errors import ConfigError
from racesim.io import yamlio
from racesim.io.loading import check_keys, check_schema, resolve_reference

#: Optional sections: name -> loader(mapping, file, key) returning a validated object.
SECTIONS: dict[str, Callable[[Any, str | None, str], Any]] = {}

DIRECTIONS = ("forward", "reverse")
SURFACES = ("flat", "curved")
#: the driver of a simulation when the scenario has no ``driver:`` section
DEFAULT_DRIVER = "path_following"


@attrs.frozen
class Scenario:
    name: str
    car_path: Path
    track_path: Path
    direction: str = "forward"
    surface: str = "curved"
    sections: dict[str, Any] = attrs.field(factory=dict)
    source: str | None = None

    def car(self) -> Car:
        return load_car(self.car_path)

    def track(self) -> Any:
        from racesim.track import load_track

        return load_track(self.track_path)

    def section(self, name: str, default: Any = None) -> Any:
        return self.sections.get(name, default)

    def surface_model(self, kind: str | None = None) -> Any:
        """The track's road surface of variant ``kind`` (``flat`` | ``curved``; default: the scenario's
        ``surface``), run in the scenario's direction."""
        return self.track().surface(kind or self.surface, direction=self.direction)

    def model(self, kind: str | None = None, *, car: Car | None = None, **options: Any) -> Any:
        """The car on the track (:class:`racesim.model.CarOnTrack`) on surface variant ``kind``; ``car``
        replaces the scenario's car (e.g. a set-up change), ``options`` go to the model (``regularisation``)."""
        from racesim.model import CarOnTrack

        return CarOnTrack(car or self.car(), self.surface_model(kind), **options)

    def driver_model(self, name: str | None = None) -> str:
        """The driver's registry key or module path: ``name``, else the ``driver:`` section's ``model``."""
        return name or (self.section("driver") or {}).get("model", DEFAULT_DRIVER)

    def driver(self, name: str | None = None, *, reference: str | Path | None = None) -> Any:
        """The simulation's driver: the ``driver:`` section, or driver ``name`` with its defaults when given
        (a command-line choice); ``reference`` (a solution or lap file) overrides the section's."""
        from racesim.core import registry

        section = dict(self.section("driver") or {"model": DEFAULT_DRIVER})
        file = section.pop("_file", self.source)
        if name:
            section = {"model": name}
        if reference:
            section["reference"] = str(Path(reference).resolve())
        cls = registry.resolve("drivers", self.driver_model(name), file=file, key="driver.model")
        return cls.from_mapping(section, file=file, key="driver")


def _choice(data: dict[str, Any], key: str, options: tuple[str, ...], default: str, file: str | None) -> str:
    value = data.get(key, default)
    if value not in options:
        raise ConfigError("bad value", file=file, key=key, expected=" or ".join(options), found=value)
    return value


_KEYS = {
    "schema_version": True,
    "name": False,
    "car": True,
    "track": True,
    "direction": False,
    "surface": False,
    "solver": False,
    "simulation": False,
    "driver": False,
    "qss": False,
    "sweep": False,
}


def scenario_from_mapping(data: Any, *, file: str | None = None) -> Scenario:
    _register_builtin_sections()
    data = check_schema(data, file, "scenario")
    check_keys(data, _KEYS, file)
    for key in ("car", "track"):
        if not isinstance(data[key], str):
            raise ConfigError("wrong type", file=file, key=key, expected="a file path", found=data[key])
    car_path = resolve_reference(data["car"], file, "car")
    track_path = resolve_reference(data["track"], file, "track")
    name = data.get("name", Path(file).stem if file else "scenario")
    sections = {}
    for key in ("solver", "simulation", "driver", "qss", "sweep"):
        if key in data:
            loader = SECTIONS.get(key)
            sections[key] = loader(data[key], file, key) if loader else data[key]
    return Scenario(
        name=str(name),
        car_path=car_path,
        track_path=track_path,
        direction=_choice(data, "direction", DIRECTIONS, "forward", file),
        surface=_choice(data, "surface", SURFACES, "curved", file),
        sections=sections,
        source=file,
    )


def load_scenario(path: str | Path) -> Scenario:
    return scenario_from_mapping(yamlio.load(path), file=str(path))


def _register_builtin_sections() -> None:
    """The option sections racesim itself defines (solver, qss, simulation, driver)."""
    from racesim.lap.options import solver_options
    from racesim.qss.options import load_qss

    SECTIONS.setdefault("solver", solver_options)
    SECTIONS.setdefault("qss", load_qss)
    try:
        from racesim.sim.options import register_sections
    except ImportError:  # pragma: no cover - the simulator is part of racesim
        return
    register_sections()


def file_kind(data: Any) -> str:
    """Guess what a YAML document is: 'car', 'track', 'scenario' or 'sweep'."""
    if isinstance(data, dict):
        if "chassis" in data or "tyres" in data:
            return "car"
        if "car" in data and "track" in data:
            return "scenario"
        if "centreline" in data or "centre_line" in data or ("surface" in data and "length" in data):
            return "track"
        if "scenario" in data and "parameters" in data:
            return "sweep"
    return "unknown"
