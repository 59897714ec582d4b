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
    multibody: nascar_cup_multibody.yaml            # optional: the multibody car's own data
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
from racesim.multibody_data import MultibodyCarData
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
    #: the multibody car's own data (unsprung masses, tyre radial stiffness, kinematics; issue [L])
    multibody: MultibodyCarData | None = None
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
        if self.multibody is not None:
            out["multibody"] = _params.to_mapping(self.multibody)
        return out

    def _parameter_owners(self) -> list[tuple[str, Any]]:
        """(path prefix, parameter object) in the order of the parameter vector: chassis, tyres fr, fl,
        rr, rl, aero, suspension, powertrain."""
        owners: list[tuple[str, Any]] = [("chassis", self.chassis)]
        owners += [(f"tyres.{c}", self.tyres[c].params) for c in CORNERS]
        owners += [(name, getattr(self, name).params) for name in _COMPONENTS if getattr(self, name) is not None]
        return owners

    def parameters(self) -> _params.ParameterLayout:
        """The car's parameter vector by name (dotted paths such as ``suspension.k_rl``, units, values): the
        layout every model of this car (:class:`racesim.model.CarOnTrack`), a sweep point and a warm start share."""
        entries: list[_params.ParameterEntry] = []
        for prefix, obj in self._parameter_owners():
            offset = entries[-1].offset + entries[-1].size if entries else 0
            entries += _params.parameter_entries(obj, prefix, offset)
        return _params.ParameterLayout(tuple(entries))

    def symbolic(self, vector_sym: Any) -> Car:
        """The same car whose chassis and component parameters are entries of the CasADi column
        ``vector_sym`` (or of a numeric vector), laid out as :meth:`parameters`; every view keeps its class (derived properties,
        methods). Raises ValueError when the column's length is not the layout's."""
        size = self.parameters().size
        given = vector_sym.numel() if hasattr(vector_sym, "numel") else len(vector_sym)
        if given != size:
            raise ValueError(f"the parameter column has {given} entries, the car's layout {size}")
        chassis, offset = _params.symbolic_view(self.chassis, vector_sym, 0)
        tyres = {}
        for c in CORNERS:
            tyres[c], offset = self.tyres[c].symbolic(vector_sym, offset)
        others = {}
        for name in _COMPONENTS:
            if getattr(self, name) is not None:
                others[name], offset = getattr(self, name).symbolic(vector_sym, offset)
        return attrs.evolve(self, chassis=chassis, tyres=tyres, **others)

    def replace(self, path: str, value: Any) -> Car:
        """A copy with one parameter changed, by dotted path (``suspension.k_rl``, ``tyres.fr.mu_x1``),
        checked as the loader checks a file's value (a ConfigError naming the car file and the path)."""
        head, _, rest = path.partition(".")
        if head == "chassis" and rest:
            chassis = _params.replaced(self.chassis, rest, value, file=self.source, key=path)
            _check_driver_mass(chassis, self.source)
            return attrs.evolve(self, chassis=chassis)
        if head == "tyres":
            corner, _, name = rest.partition(".")
            if corner in self.tyres and name:
                tyre = self.tyres[corner].replaced(name, value, file=self.source, key=path)
                return attrs.evolve(self, tyres={**self.tyres, corner: tyre})
        elif head in _COMPONENTS and rest and getattr(self, head) is not None:
            component = getattr(self, head).replaced(rest, value, file=self.source, key=path)
            return attrs.evolve(self, **{head: component})
        raise ConfigError("no such parameter path", file=self.source, key=path,
                          expected="chassis.NAME, tyres.CORNER.NAME, aero.NAME, suspension.NAME or powertrain.NAME")  # fmt: skip


#: the car's components after the chassis and tyres, in the order of the parameter vector
_COMPONENTS = ("aero", "suspension", "powertrain")


def _check_driver_mass(chassis: Chassis, file: str | None) -> None:
    if chassis.driver_mass < 0:
        raise ConfigError(
            "the set-up corner masses add up to more than the vehicle mass",
            file=file,
            key="chassis.mass",
            expected=f">= {chassis.setup_mass:.2f} kg",
            found=chassis.mass,
        )


_CAR_KEYS = {
    "schema_version": True,
    "name": False,
    "chassis": True,
    "tyres": True,
    "aero": True,
    "suspension": True,
    "powertrain": True,
    "multibody": False,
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
    _check_driver_mass(chassis, file)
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
    multibody = _multibody_data(data["multibody"], file) if "multibody" in data else None
    return Car(
        name=name,
        chassis=chassis,
        tyres=tyres,
        aero=aero,  # type: ignore[arg-type]
        suspension=suspension,  # type: ignore[arg-type]
        powertrain=powertrain,  # type: ignore[arg-type]
        multibody=multibody,
        source=file,
    )


def _multibody_data(entry: Any, file: str | None) -> MultibodyCarData:
    """The ``multibody:`` entry: an inline mapping or a file of its own (``schema_version: 1``)."""
    if isinstance(entry, str):
        from racesim.io.loading import resolve_reference

        ref = resolve_reference(entry, file, "multibody")
        return _params.from_mapping(MultibodyCarData, yamlio.load(ref), file=str(ref), ignore=("schema_version",))
    return _params.from_mapping(MultibodyCarData, entry, file=file, key="multibody")


def load_car(path: str | Path) -> Car:
    """Load and validate a car file (raises ConfigError naming the file and key path)."""
    return car_from_mapping(yamlio.load(path), file=str(path))
