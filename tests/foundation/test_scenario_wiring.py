"""The scenario wires car, track, surface, model and driver (Scenario.surface_model, .model, .driver)."""

from __future__ import annotations

from pathlib import Path

import attrs
import numpy as np
import pytest

from racesim.core.errors import ConfigError
from racesim.model import CarOnTrack
from racesim.scenario import DEFAULT_DRIVER, load_scenario, scenario_from_mapping
from racesim.track import load_track

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "darlington.yaml"
STATIONS = np.array([50.0, 400.0, 900.0])


def test_the_model_is_the_car_on_the_chosen_surface_in_the_scenarios_direction() -> None:
    sc = attrs.evolve(load_scenario(SCENARIO), direction="reverse")
    track = load_track(sc.track_path)
    for kind in ("flat", "curved"):
        by_hand = CarOnTrack(sc.car(), track.surface(kind, direction="reverse"))
        np.testing.assert_array_equal(sc.model(kind).local_data(STATIONS), by_hand.local_data(STATIONS))
    forward = CarOnTrack(sc.car(), track.surface("curved", direction="forward"))
    assert not np.allclose(sc.model("curved").local_data(STATIONS), forward.local_data(STATIONS))
    # no kind: the scenario's own surface variant
    np.testing.assert_array_equal(
        sc.surface_model().local_data_grid(STATIONS), track.surface(sc.surface, "reverse").local_data_grid(STATIONS)
    )


def test_the_model_takes_another_car_and_model_options() -> None:
    sc = load_scenario(SCENARIO)
    car = sc.car()
    stiffer = car.replace("suspension.k_rl", car.suspension.params.k_rl * 1.1)
    model = sc.model(car=stiffer, regularisation={"delta_acc": 2e-3})
    assert model.car is stiffer
    assert model.regularisation["delta_acc"] == 2e-3
    assert not np.allclose(model.parameters, sc.model().parameters)


def _scenario(driver: dict | None) -> object:
    data = {"schema_version": 1, "car": "../cars/nascar_cup.yaml", "track": "../tracks/darlington.yaml"}
    if driver is not None:
        data["driver"] = driver
    return scenario_from_mapping(data, file=str(SCENARIO))


def test_the_driver_comes_from_the_section_or_a_named_choice() -> None:
    default = _scenario(None)
    assert default.driver_model() == DEFAULT_DRIVER
    assert type(default.driver()).__name__ == "PathFollowing"
    careful = _scenario({"model": "path_following", "yaw_gain": 1.2345})
    assert careful.driver().params.yaw_gain == 1.2345
    # a named driver replaces the section, with its own defaults
    assert careful.driver_model("replay") == "replay"
    assert type(careful.driver("replay")).__name__ == "Replay"
    assert careful.driver("path_following").params.yaw_gain != 1.2345


def test_a_reference_given_apart_reaches_the_driver(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"driver\.reference") as info:
        _scenario({"model": "replay"}).driver(reference=tmp_path / "missing.csv")
    assert info.value.key == "driver.reference" and str(info.value.found).endswith("missing.csv")


def test_an_unknown_driver_is_refused_naming_the_key() -> None:
    with pytest.raises(ConfigError, match=r"driver\.model"):
        _scenario({"model": "no_such_driver"}).driver()


@pytest.mark.parametrize(
    ("section", "value", "key"),
    [
        ("qss", {"step": 0.1}, "qss.step"),
        ("simulation", {"method": "euler"}, "simulation.method"),
        ("solver", {"intervals": 2.5}, "solver.intervals"),
        ("sweep", {"workers": 0}, "sweep.workers"),
    ],
)
def test_every_section_is_validated_with_only_the_scenario_module_imported(section, value, key) -> None:
    """The section table is static: no section's module needs to have been imported for its checks to run."""
    import json
    import subprocess
    import sys

    data = {"schema_version": 1, "car": "../cars/nascar_cup.yaml", "track": "../tracks/darlington.yaml", section: value}
    code = (
        "import json, sys\n"
        "from racesim.core.errors import ConfigError\n"
        "from racesim.scenario import scenario_from_mapping\n"
        "try:\n"
        f"    scenario_from_mapping(json.loads(sys.argv[1]), file={str(SCENARIO)!r})\n"
        "except ConfigError as exc:\n"
        "    print(exc.key)\n"
    )
    out = subprocess.run([sys.executable, "-c", code, json.dumps(data)], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == key


def test_a_recording_section_is_refused_the_recording_is_chosen_on_the_command_line() -> None:
    data = {"schema_version": 1, "car": "../cars/nascar_cup.yaml", "track": "../tracks/darlington.yaml"}
    with pytest.raises(ConfigError, match="recording"):
        scenario_from_mapping({**data, "recording": {"path": "lap.rrd"}}, file=str(SCENARIO))
