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

Every option section is loaded into the declared class :data:`SECTIONS` names for it (fields with
units, ranges and descriptions; :func:`racesim.core.params.from_mapping`), whatever modules were
imported before; a null section means every default. The ``driver:`` section names a driver
(``model``) whose own class validates the rest when the driver is built.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import attrs

from racesim.car import Car, load_car
from racesim.core.errors import ConfigError
from racesim.core.fields import text
from racesim.core.params import from_mapping
from racesim.io import yamlio
from racesim.io.loading import check_keys, check_schema, resolve_reference
from racesim.lap.options import SolverOptions
from racesim.qss.options import QSSOptions
from racesim.sim.options import SimulationOptions
from racesim.sweep.config import SweepSection

DIRECTIONS = ("forward", "reverse")
SURFACES = ("flat", "curved")
#: the driver of a simulation when the scenario has no ``driver:`` section
DEFAULT_DRIVER = "path_following"


@attrs.frozen
class DriverSection:
    """The ``driver:`` section: ``model`` names the driver, the other keys are that driver's parameters.

    Those are in the driver's table under Components (drivers), validated when the driver is built."""

    model: str = text(
        "the driver: a registry key of `racesim.drivers` or `module:Class`",
        default=DEFAULT_DRIVER,
        valid="a registry key or 'module:Class'",
    )

    @staticmethod
    def load(data: Any, file: str | None, key: str) -> dict[str, Any]:
        """The section as a mapping (``model`` checked; ``_file``: where it was written)."""
        if not isinstance(data, dict):
            raise ConfigError("wrong type", file=file, key=key, expected="a mapping with 'model'", found=data)
        if "model" in data:
            from_mapping(DriverSection, {"model": data["model"]}, file=file, key=key)
        return {**data, "_file": file}


#: The option sections of a scenario: name -> the declared class its mapping is loaded into.
SECTIONS: dict[str, type] = {
    "solver": SolverOptions,
    "simulation": SimulationOptions,
    "qss": QSSOptions,
    "sweep": SweepSection,
    "driver": DriverSection,
}


def load_section(name: str, data: Any, file: str | None) -> Any:
    """Section ``name`` of a scenario, validated (null: every default)."""
    cls = SECTIONS[name]
    loader: Callable[[Any, str | None, str], Any] | None = getattr(cls, "load", None)
    if loader is not None:
        return loader({} if data is None else data, file, name)
    return from_mapping(cls, {} if data is None else data, file=file, key=name)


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
    data = check_schema(data, file, "scenario")
    check_keys(data, _KEYS, file)
    for key in ("car", "track"):
        if not isinstance(data[key], str):
            raise ConfigError("wrong type", file=file, key=key, expected="a file path", found=data[key])
    car_path = resolve_reference(data["car"], file, "car")
    track_path = resolve_reference(data["track"], file, "track")
    name = data.get("name", Path(file).stem if file else "scenario")
    sections = {key: load_section(key, data[key], file) for key in SECTIONS if key in data}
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
