"""The car's named parameter layout (Car.parameters), its typed symbolic views (Car.symbolic) and Car.replace."""

from __future__ import annotations

from pathlib import Path

import attrs
import casadi as ca
import numpy as np
import pytest

from racesim.car import car_from_mapping, load_car
from racesim.chassis import Chassis
from racesim.core.errors import ConfigError
from racesim.core.params import flatten

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def car():
    return load_car(ROOT / "cars" / "nascar_cup.yaml")


def test_the_layout_names_every_entry_once_in_the_order_of_the_components(car) -> None:
    layout = car.parameters()
    names = layout.names
    assert len(names) == len(set(names)) == layout.size == layout.values.size
    expected = flatten(car.chassis)
    for c in ("fr", "fl", "rr", "rl"):
        expected += car.tyres[c].parameter_vector()
    for comp in (car.aero, car.suspension, car.powertrain):
        expected += comp.parameter_vector()
    np.testing.assert_array_equal(layout.values, expected)
    assert layout.values[layout.index("suspension.k_rl")] == car.suspension.params.k_rl
    assert layout.values[layout.index("tyres.rl.mu_x1")] == car.tyres["rl"].params.mu_x1
    aero = layout.entry("aero.cd_x")
    assert aero.vector and aero.size == 35 and names[aero.offset] == "aero.cd_x[0]"
    assert layout.entry("chassis.mass").units == "kg"
    with pytest.raises(KeyError, match=r"suspension\.k_rl"):
        layout.entry("suspension.k_rll")


def test_the_symbolic_car_keeps_classes_and_derived_properties(car) -> None:
    layout = car.parameters()
    P = ca.SX.sym("p", layout.size)
    sym = car.symbolic(P)
    assert isinstance(sym.chassis, Chassis)
    assert type(sym.suspension.params) is type(car.suspension.params)
    derived = ca.Function("derived", [P], [ca.vertcat(*sym.chassis.mass_centre(), sym.chassis.driver_mass)])
    got = np.asarray(derived(layout.values)).ravel()
    np.testing.assert_allclose(got, [*car.chassis.mass_centre(), car.chassis.driver_mass], rtol=1e-14)
    # the set-up (A37), (A38) offsets of the suspension come from the same chassis method
    c, d = car.chassis.setup_offsets()
    setup = car.static_setup()
    assert (setup.c, setup.d) == pytest.approx((c, d), rel=1e-14)
    with pytest.raises(ValueError, match="layout"):
        car.symbolic(ca.SX.sym("p", layout.size - 1))


def test_replace_changes_one_entry_as_a_round_trip_through_the_file_would(car) -> None:
    layout = car.parameters()
    for path, value in (("suspension.k_rl", 61234.5), ("tyres.fr.mu_x1", 1.61), ("chassis.driver_y", -0.35)):
        changed = car.replace(path, value)
        data = car.to_mapping()
        node = data
        *heads, last = path.split(".")
        for part in heads:
            node = node[part]
        node[last] = value
        assert changed == car_from_mapping(data, file=car.source)
        diff = np.flatnonzero(changed.parameters().values != layout.values)
        assert list(diff) == [layout.index(path).start]


@pytest.mark.parametrize(
    ("path", "value", "reason"),
    [
        ("suspension.k_rl", -1.0, "out of range"),
        ("suspension.k_rll", 1.0, "no such parameter path"),
        ("tyres.xx.mu_x1", 1.0, "no such parameter path"),
        ("chassis.mass", 1000.0, "add up to more than the vehicle mass"),
        ("powertrain.brake_balance", 2.0, "out of range"),
    ],
)
def test_replace_refuses_a_bad_value_naming_the_file_and_path(car, path, value, reason) -> None:
    with pytest.raises(ConfigError, match=reason) as info:
        car.replace(path, value)
    assert info.value.file == car.source
    assert info.value.key == ("chassis.mass" if path.startswith("chassis") else path)


def test_the_model_uses_the_car_layout(car) -> None:
    from racesim.model import CarOnTrack
    from racesim.model.layout import outputs, residual_names
    from racesim.track import load_track

    surface = load_track(ROOT / "tracks" / "darlington.yaml").surface("flat", direction="forward")
    model = CarOnTrack(car, surface)
    assert model.parameter_layout == car.parameters()
    np.testing.assert_array_equal(model.parameters, car.parameters().values)
    assert model.output_names == tuple(v.name for v in outputs())
    assert model.outputs["fz_fr"].units == "N" and model.outputs["alpha_rl"].units == "rad"
    assert model.residual_names == residual_names() and model.dae_fn.size1_out(0) == len(residual_names())


def test_a_frozen_view_is_not_validated_on_symbols() -> None:
    """A symbolic copy skips converters and checks (``float(SX)`` would fail), keeping field values as given."""
    from racesim.core.params import symbolic_view

    P = ca.SX.sym("p", len(flatten(Chassis())))
    view, end = symbolic_view(Chassis(), P)
    assert end == P.numel() and isinstance(view.mass, ca.SX) and attrs.has(type(view))
