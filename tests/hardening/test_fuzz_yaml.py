"""Fuzzing every YAML loader: random documents, mutated shipped files, random text and bytes.

Each input must load or raise a RacesimError (ConfigError) with a one-line message; anything
else (TypeError, KeyError, a numpy or CasADi error, a hang) fails the test. Example counts are
set per test (``max_examples``) and tallied in :mod:`tests.hardening.fuzzcount`.
"""

from __future__ import annotations

import random

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from racesim.car import car_from_mapping
from racesim.commands.check import summarise
from racesim.io import loading, yamlio
from racesim.io.loading import check_schema, load_component
from racesim.scenario import DriverSection, scenario_from_mapping
from racesim.sim.options import load_simulation
from racesim.track import Track
from tests.hardening.strategies import (
    CAR,
    SCENARIO,
    TRACK,
    fuzz,
    mutate,
    mutate_text,
    nasty_numbers,
    only_racesim_errors,
    paths,
    values,
)


def _track(doc, file="random.yaml"):
    return Track(check_schema(doc, file, "track"), file)


def _driver(doc, file="random.yaml"):
    from racesim.core import registry

    section = DriverSection.load(doc, file, "driver")
    section.pop("_file")
    cls = registry.resolve("drivers", section.get("model", "path_following"), file=file, key="driver.model")
    return cls.from_mapping(section, file=file, key="driver")


LOADERS = {
    "car": lambda d: car_from_mapping(d, file="random.yaml"),
    "scenario": lambda d: scenario_from_mapping(d, file=str(SCENARIO)),
    "track": _track,
    "simulation": lambda d: load_simulation(d, "random.yaml"),
    "driver": _driver,
    **{
        f"component:{kind}": (lambda k: lambda d: load_component(k, d, file=str(CAR), key=k))(kind)
        for kind in ("tyres", "aero", "suspensions", "powertrains")
    },
}


@pytest.fixture(scope="module")
def shipped():
    return {
        "car": yaml.safe_load(CAR.read_text()),
        "track": yaml.safe_load(TRACK.read_text()),
        "scenario": yaml.safe_load(SCENARIO.read_text()),
    }


@fuzz(250)
@given(values, st.sampled_from(sorted(LOADERS)))
def test_random_documents(doc, loader):
    only_racesim_errors(f"yaml:random:{loader.split(':')[0]}", lambda: LOADERS[loader](doc))


_TOP_KEYS = ["name", "chassis", "tyres", "aero", "suspension", "powertrain", "car", "track", "length"]
_TOP_KEYS += ["centre_line", "half_width_left", "half_width_right", "variants", "landmarks", "simulation", "driver"]


@fuzz(150)
@given(
    st.dictionaries(
        st.sampled_from(_TOP_KEYS),
        values,
        max_size=6,
    ),
    st.sampled_from(["car", "scenario", "track"]),
)
def test_random_documents_with_real_keys(body, loader):
    """Documents that pass the schema check and use real top-level keys reach the deeper checks."""
    doc = {"schema_version": 1, **body}
    only_racesim_errors(f"yaml:keys:{loader}", lambda: LOADERS[loader](doc))


@fuzz(150)
@given(st.randoms(use_true_random=False), values, st.sampled_from(["replace", "delete", "rename", "scale"]))
def test_mutated_car_file(shipped, rnd: random.Random, value, action):
    doc = shipped["car"]
    data = mutate(doc, rnd, value, action, list(paths(doc)))
    only_racesim_errors("yaml:mutated:car", lambda: car_from_mapping(data, file=str(CAR)))


@fuzz(80)
@given(st.randoms(use_true_random=False), values, st.sampled_from(["replace", "delete", "rename", "scale"]))
def test_mutated_scenario_file(shipped, rnd: random.Random, value, action):
    doc = dict(shipped["scenario"])
    doc["simulation"] = {"step": 0.005, "laps": 2, "method": "rk4", "stop_on": ["off_track"], "sideslip_limit_deg": 15}
    doc["driver"] = {"model": "path_following", "speed": 50.0, "preview_time": 0.5}
    data = mutate(doc, rnd, value, action, list(paths(doc)))
    only_racesim_errors("yaml:mutated:scenario", lambda: scenario_from_mapping(data, file=str(SCENARIO)))


@fuzz(25)
@given(
    st.randoms(use_true_random=False),
    st.lists(st.tuples(values, st.sampled_from(["replace", "delete", "rename", "scale"])), min_size=1, max_size=3),
)
def test_mutated_track_file(shipped, rnd: random.Random, edits):
    """A handful of keys or grid values of the shipped track changed (each load builds both surfaces)."""
    doc = shipped["track"]
    candidates = list(paths(doc, max_list=2))
    data = doc
    for value, action in edits:
        data = mutate(data, rnd, value, action, candidates)
        candidates = list(paths(data, max_list=2))
    only_racesim_errors("yaml:mutated:track", lambda: _track(data, str(TRACK)))


@fuzz(60)
@given(st.randoms(use_true_random=False), st.integers(1, 6))
def test_mutated_car_text(rnd: random.Random, n):
    """Character-level edits of the car file's text: YAML syntax errors, odd scalars, NUL bytes."""
    text = mutate_text(CAR.read_text(), rnd, n)

    def load():
        return car_from_mapping(yamlio.loads(text, file="car.yaml"), file=str(CAR))

    only_racesim_errors("yaml:text:car", load)


@fuzz(60)
@given(st.binary(max_size=300))
def test_random_bytes_through_check(tmp_path, data):
    """What `racesim check` does with a file of random bytes (any encoding, NUL, BOM...)."""
    p = tmp_path / "random.yaml"
    p.write_bytes(data)
    only_racesim_errors("yaml:bytes:check", lambda: summarise(str(p)))


@fuzz(40)
@given(st.text(max_size=200), st.sampled_from(["utf-8", "utf-16", "latin-1", "utf-8-sig"]))
def test_random_text_in_other_encodings(tmp_path, text, encoding):
    p = tmp_path / "random.yaml"
    p.write_bytes(("schema_version: 1\nname: " + text).encode(encoding, errors="replace"))
    only_racesim_errors("yaml:encoding:check", lambda: summarise(str(p)))


_DRIVER_KEYS = ["model", "speed", "preview_time", "preview_min", "yaw_gain", "speed_gain", "speed_profile", "line"]
_DRIVER_KEYS += ["reference", "lateral_gain", "heading_gain", "lead_time", "file", "time", "steer", "throttle", "brake"]
_SIM_KEYS = ["step", "method", "newton_iterations", "laps", "max_time", "chunk_time", "output_interval", "jit"]
_SIM_KEYS += ["progress_interval", "start_speed", "start_s", "start_n", "sideslip_limit", "sideslip_limit_deg"]
_SIM_KEYS += ["lift_load", "off_track_margin", "stop_on", "idas_tolerance"]
_numbers = st.one_of(nasty_numbers, st.lists(nasty_numbers, max_size=4))


@fuzz(150)
@given(
    st.sampled_from(["path_following", "replay", "open_loop"]),
    st.dictionaries(st.sampled_from(_DRIVER_KEYS[1:]), st.one_of(_numbers, values), max_size=4),
)
def test_driver_sections(model, body):
    doc = {"model": model, **body}
    only_racesim_errors("yaml:section:driver", lambda: _driver(doc, str(SCENARIO)))


@fuzz(100)
@given(st.dictionaries(st.sampled_from(_SIM_KEYS), st.one_of(_numbers, values), max_size=5))
def test_simulation_sections(doc):
    only_racesim_errors("yaml:section:simulation", lambda: load_simulation(doc, "s.yaml"))


def test_resolve_reference_rejects_non_strings():
    """A file path given as a number, list or mapping is a ConfigError naming the key (was a TypeError)."""
    for bad in (5, 1.5, [1], {"a": 1}, None, True):
        with pytest.raises(loading.ConfigError, match=r"key 'driver\.file'"):
            loading.resolve_reference(bad, str(SCENARIO), "driver.file")


def test_resolve_reference_rejects_paths_the_os_cannot_take():
    """A NUL byte or an over-long name is a ConfigError naming the key (was a ValueError / OSError; fuzz find)."""
    for bad in ("\x00", "cars/\x00x.yaml", "x" * 5000 + ".yaml"):
        with pytest.raises(loading.ConfigError, match=r"key 'car\.aero'"):
            loading.resolve_reference(bad, str(SCENARIO), "car.aero")
