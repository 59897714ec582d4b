"""A car: chassis (Table A2) plus four tyres, aero, suspension and powertrain; its YAML file.

Car file layout (SI units; angles may be given as ``NAME_deg``)::

    schema_version: 1
    name: NASCAR Cup, Darlington set-up
    chassis: {mass: 1552.2, a: 1.325, ...}           # racesim.chassis.Chassis fields
    tyres:                                           # one entry per corner: fr, fl, rr, rl
      fr: {model: perantoni, radius: 0.364, fz1: -5524.54, ...}
      ...
    aero: aero.yaml                                  # inline mapping or a file path
    suspension: {model: linear_springs, k_fr: 281.63e3, ...}
    powertrain: {model: power_limited, p_max: 410.135e3, brake_balance: 0.45, k_diff: 2.5e4}
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import attrs

from racesim.aero.base import Aero
from racesim.chassis import CORNERS, Chassis
from racesim.core import params as _params
from racesim.core.errors import ConfigError
from racesim.io import yamlio
from racesim.io.loading import SCHEMA_VERSION, check_keys, check_schema, load_component
from racesim.powertrains.base import Powertrain
from racesim.suspensions.base import StaticSetup, Suspension
from racesim.tyres.base import Tyre


@attrs.frozen(eq=True)
class Car:
    """The assembled car description (data and components; the equations live in the model)."""

    name: str
    chassis: Chassis
    tyres: dict[str, Tyre]
    suspension: Suspension
    powertrain: Powertrain
    aero: Aero | None = None
    source: str | None = attrs.field(default=None, eq=False)

    def tyre(self, corner: str) -> Tyre:
        return self.tyres[corner]

    def static_setup(self) -> StaticSetup:
        """Appendix 5: CoG offsets, corner travel and preloads."""
        return self.suspension.static_setup(self.chassis)

    def to_mapping(self) -> dict[str, Any]:
        out: dict[str, Any] = {"schema_version": SCHEMA_VERSION, "name": self.name}
        out["chassis"] = _params.to_mapping(self.chassis)
        out["tyres"] = {c: self.tyres[c].to_mapping() for c in CORNERS}
        if self.aero is not None:
            out["aero"] = self.aero.to_mapping()
        out["suspension"] = self.suspension.to_mapping()
        out["powertrain"] = self.powertrain.to_mapping()
        return out

    def replace(self, path: str, value: Any) -> Car:
        """A copy with one parameter changed, by dotted path (``suspension.k_rl``, ``tyres.fr.mu_x1``)."""
        data = self.to_mapping()
        node = data
        parts = path.split(".")
        for part in parts[:-1]:
            if not isinstance(node, dict) or part not in node:
                raise ConfigError("no such parameter path", key=path)
            node = node[part]
        if not isinstance(node, dict) or parts[-1] not in node:
            raise ConfigError("no such parameter path", key=path)
        node[parts[-1]] = value
        return car_from_mapping(data, file=self.source)


_CAR_KEYS = {
    "schema_version": True,
    "name": False,
    "chassis": True,
    "tyres": True,
    "aero": True,
    "suspension": True,
    "powertrain": True,
}


def car_from_mapping(data: Any, *, file: str | None = None) -> Car:
    data = check_schema(data, file, "car")
    check_keys(data, _CAR_KEYS, file)
    name = data.get("name", Path(file).stem if file else "car")
    if not isinstance(name, str):
        raise ConfigError("wrong type", file=file, key="name", expected="a string", found=name)
    chassis_entry = data["chassis"]
    if isinstance(chassis_entry, str):
        from racesim.io.loading import resolve_reference

        ref = resolve_reference(chassis_entry, file, "chassis")
        chassis = _params.from_mapping(Chassis, yamlio.load(ref), file=str(ref), ignore=("schema_version",))
    else:
        chassis = _params.from_mapping(Chassis, chassis_entry, file=file, key="chassis")
    if chassis.driver_mass < 0:
        raise ConfigError(
            "the set-up corner masses add up to more than the vehicle mass",
            file=file,
            key="chassis.mass",
            expected=f">= {chassis.setup_mass:.2f} kg",
            found=chassis.mass,
        )
    tyres_entry = data["tyres"]
    if not isinstance(tyres_entry, dict):
        raise ConfigError(
            "wrong type", file=file, key="tyres", expected="a mapping with fr, fl, rr, rl", found=tyres_entry
        )
    for corner in tyres_entry:
        if corner not in CORNERS:
            raise ConfigError("unknown corner", file=file, key=f"tyres.{corner}", expected="fr, fl, rr, rl")
    tyres = {}
    for corner in CORNERS:
        if corner not in tyres_entry:
            raise ConfigError(
                "missing corner", file=file, key=f"tyres.{corner}", expected="one tyre for each of fr, fl, rr, rl"
            )
        tyres[corner] = load_component("tyres", tyres_entry[corner], file=file, key=f"tyres.{corner}")
    aero = load_component("aero", data["aero"], file=file, key="aero") if "aero" in data else None
    suspension = load_component("suspensions", data["suspension"], file=file, key="suspension")
    powertrain = load_component("powertrains", data["powertrain"], file=file, key="powertrain")
    return Car(
        name=name,
        chassis=chassis,
        tyres=tyres,
        aero=aero,  # type: ignore[arg-type]
        suspension=suspension,  # type: ignore[arg-type]
        powertrain=powertrain,  # type: ignore[arg-type]
        source=file,
    )


def load_car(path: str | Path) -> Car:
    """Load and validate a car file (raises ConfigError naming the file and key path)."""
    return car_from_mapping(yamlio.load(path), file=str(path))
