"""Parameter classes: conversion, validation and the error messages users see."""

from __future__ import annotations

import math

import attrs
import pytest

from racesim.core.errors import ConfigError
from racesim.core.params import flatten, from_mapping, quantity, reference_rows, symbolic_view, to_mapping, vector


@attrs.frozen
class Sample:
    mass: float = quantity("kg", "a mass", lower=0.0, lower_open=True)
    bank: float = quantity("rad", "an angle", default=0.0, lower=-1.0, upper=1.0, angle=True)
    point: tuple[float, ...] = vector("m", "a point", length=3, default=(0.0, 0.0, 0.0))


def test_strings_from_yaml_become_floats():
    s = from_mapping(Sample, {"mass": "1e3"})
    assert s.mass == 1000.0 and isinstance(s.mass, float)


def test_deg_suffix_converts_to_radians():
    s = from_mapping(Sample, {"mass": 1, "bank_deg": 25})
    assert s.bank == pytest.approx(math.radians(25))


@pytest.mark.parametrize(
    ("data", "key", "fragment"),
    [
        ({"mass": -1}, "mass", "> 0.0 kg"),
        ({"mass": 0}, "mass", "> 0.0 kg"),
        ({"mass": "heavy"}, "mass", "a number"),
        ({"mass": float("nan")}, "mass", "finite"),
        ({"mass": float("inf")}, "mass", "finite"),
        ({"mass": True}, "mass", "a number"),
        ({"mass": 1, "bank_deg": 80}, "bank", "<= 1.0 rad"),
        ({"mass": 1, "masss": 2}, "masss", "did you mean 'mass'"),
        ({}, "mass", "missing"),
        ({"mass": 1, "point": [1, 2]}, "point", "3 numbers"),
        ({"mass": 1, "point": "x"}, "point", "list of numbers"),
        ({"mass": 1, "mass_deg": 2}, "mass_deg", "not an angle"),
    ],
)
def test_bad_values_name_the_key(data, key, fragment):
    with pytest.raises(ConfigError) as err:
        from_mapping(Sample, data, file="car.yaml", key="chassis")
    text = str(err.value)
    assert text.startswith("car.yaml: key 'chassis.")
    assert f"chassis.{key}" in text
    assert fragment in text


def test_round_trip_and_flatten():
    s = from_mapping(Sample, {"mass": 2.5, "bank": 0.1, "point": [1, 2, 3]})
    assert from_mapping(Sample, to_mapping(s)) == s
    assert flatten(s) == [2.5, 0.1, 1.0, 2.0, 3.0]


def test_symbolic_view_slices_a_vector():
    import casadi as ca

    p = ca.SX.sym("p", 5)
    view, end = symbolic_view(Sample(mass=1.0), p)
    assert end == 5
    f = ca.Function("f", [p], [view.mass * view.point[2]])
    assert float(f([2, 0, 0, 0, 7])) == 14.0


def test_reference_rows_carry_units_and_ranges():
    rows = {r["name"]: r for r in reference_rows(Sample)}
    assert rows["mass"]["units"] == "kg" and rows["mass"]["range"] == "(0.0, inf]"
    assert rows["bank (or _deg)"]["range"] == "[-1.0, 1.0]"
