"""The shipped car file and what loading a bad car file says."""

from __future__ import annotations

import copy
import subprocess
import sys

import pytest

from racesim.car import car_from_mapping, load_car
from racesim.core.errors import ConfigError
from racesim.io import yamlio


def test_car_carries_tables_a2_a3(car_file):
    car = load_car(car_file)
    assert car.chassis.mass == 1552.20
    assert car.chassis.setup_mass == pytest.approx(1475.09)
    assert car.tyres["fr"].params.fz2 == -13728.37
    assert car.tyres["rl"].params.q_y == 1.362036
    assert [car.tyres[c].radius for c in ("fr", "fl", "rr", "rl")] == [0.364, 0.358, 0.361, 0.359]
    assert car.powertrain.params.brake_balance == 0.45


def test_round_trip_load_dump_load(car_file, tmp_path):
    car = load_car(car_file)
    out = tmp_path / "car.yaml"
    yamlio.dump(out, car.to_mapping())
    again = load_car(out)
    assert again == car


def _mutated(car_file, edit):
    data = yamlio.load(car_file)
    data = copy.deepcopy(data)
    edit(data)
    return data


@pytest.mark.parametrize(
    ("edit", "key", "fragment"),
    [
        (lambda d: d["chassis"].__setitem__("mass", -5), "chassis.mass", "out of range"),
        (lambda d: d["chassis"].__setitem__("mass", 0), "chassis.mass", "out of range"),
        (lambda d: d["chassis"].__setitem__("mass", 1000.0), "chassis.mass", "corner masses"),
        (lambda d: d["tyres"].pop("rl"), "tyres.rl", "missing corner"),
        (lambda d: d["tyres"]["fr"].__setitem__("model", "pacejka96"), "tyres.fr.model", "perantoni"),
        (lambda d: d["suspension"].__setitem__("k_rll", 1.0), "suspension.k_rll", "did you mean 'k_rl'"),
        (lambda d: d["chassis"].__setitem__("a", "long"), "chassis.a", "wrong type"),
        (
            lambda d: d["tyres"]["fl"].update(alpha1_deg=120, alpha1=None) or d["tyres"]["fl"].pop("alpha1"),
            "tyres.fl.alpha1",
            "out of range",
        ),
        (lambda d: d["tyres"]["fl"].__setitem__("alpha1_deg", 3), "tyres.fl.alpha1", "given twice"),
        (lambda d: d.__setitem__("suspension", "springs.yaml"), "suspension", "referenced file not found"),
        (lambda d: d.__setitem__("schema_version", 7), "schema_version", "unsupported"),
        (lambda d: d.__setitem__("wheels", 4), "wheels", "unknown key"),
        (lambda d: d["tyres"]["fr"].__setitem__("mu_x1", float("nan")), "tyres.fr.mu_x1", "finite"),
    ],
)
def test_bad_car_names_file_and_key(car_file, edit, key, fragment):
    data = _mutated(car_file, edit)
    with pytest.raises(ConfigError) as err:
        car_from_mapping(data, file="bad_car.yaml")
    text = str(err.value)
    assert "bad_car.yaml" in text
    assert f"key '{key}'" in text
    assert fragment in text


def test_component_from_referenced_file(car_file, tmp_path):
    data = yamlio.load(car_file)
    yamlio.dump(tmp_path / "springs.yaml", {"schema_version": 1, **data["suspension"]})
    data["suspension"] = "springs.yaml"
    car = car_from_mapping(data, file=str(tmp_path / "car.yaml"))
    assert car.suspension.params.k_rl == 50.75e3


def test_cli_bad_car_exits_2_without_traceback(car_file, tmp_path):
    data = yamlio.load(car_file)
    data["chassis"]["mass"] = -1
    bad = tmp_path / "bad.yaml"
    yamlio.dump(bad, data)
    proc = subprocess.run([sys.executable, "-m", "racesim.cli", "check", str(bad)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert "chassis.mass" in proc.stderr and str(bad) in proc.stderr
