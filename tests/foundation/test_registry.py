"""Plug-in discovery: entry points, module paths, broken plug-ins, registry-only mode."""

from __future__ import annotations

import importlib.metadata
import subprocess
import sys
import warnings

import pytest

from racesim.car import car_from_mapping
from racesim.core import registry
from racesim.core.errors import ConfigError
from racesim.io import yamlio
from racesim.tyres.perantoni import PerantoniTyre


@pytest.fixture(autouse=True)
def _fresh_registry():
    registry.clear_cache()
    registry.set_registry_only(False)
    yield
    registry.clear_cache()
    registry.set_registry_only(None)  # type: ignore[arg-type]


def _fake_entry_points(monkeypatch, extra):
    real = registry._entry_points

    def fake(group):
        eps = real(group)
        for g, name, value in extra:
            if g == group:
                eps.append(importlib.metadata.EntryPoint(name=name, value=value, group=group))
        return eps

    monkeypatch.setattr(registry, "_entry_points", fake)


def test_builtins_are_registered_like_plugins():
    assert registry.resolve("tyres", "perantoni") is PerantoniTyre
    assert "linear_springs" in registry.available("suspensions")


def test_fake_entry_point_is_discovered(monkeypatch):
    _fake_entry_points(monkeypatch, [("racesim.tyres", "fake", "racesim_brush_tyre.brush:BrushTyre")])
    cls = registry.resolve("tyres", "fake")
    assert cls.__name__ == "BrushTyre"


def test_broken_plugin_warns_at_discovery_and_errors_when_named(monkeypatch):
    _fake_entry_points(monkeypatch, [("racesim.tyres", "broken", "no_such_module_xyz:Tyre")])
    with pytest.warns(UserWarning, match="broken"):
        good, bad = registry.load_all("tyres")
    assert "broken" in bad and "perantoni" in good
    with pytest.raises(ConfigError, match="failed to load"):
        registry.resolve("tyres", "broken", file="car.yaml", key="tyres.fr.model")


def test_entry_point_of_wrong_kind_is_refused(monkeypatch):
    _fake_entry_points(monkeypatch, [("racesim.tyres", "springs", "racesim.suspensions.linear_springs:LinearSprings")])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _, bad = registry.load_all("tyres")
    assert "not a subclass of Tyre" in bad["springs"]


@pytest.mark.parametrize(
    ("path", "fragment"),
    [
        ("racesim.suspensions.linear_springs:LinearSprings", "not a subclass of Tyre"),
        ("racesim.core.smooth:smooth_abs", "not a subclass of Tyre"),
        ("no_such_pkg.mod:Thing", "cannot import module"),
        ("racesim.tyres.perantoni:Nope", "has no attribute"),
        ("os;rm:x", "malformed"),
        ("pacejka", "unknown tyre model"),
    ],
)
def test_bad_model_names(path, fragment):
    with pytest.raises(ConfigError) as err:
        registry.resolve("tyres", path, file="car.yaml", key="tyres.fr.model")
    assert fragment in str(err.value)
    assert "tyres.fr.model" in str(err.value)


def test_unknown_key_lists_registered_names():
    with pytest.raises(ConfigError) as err:
        registry.resolve("tyres", "perantony", file="car.yaml", key="tyres.fr.model")
    assert "did you mean 'perantoni'" in str(err.value)
    assert "brush" in str(err.value)


def test_module_path_accepted_unless_registry_only():
    path = "racesim.tyres.perantoni:PerantoniTyre"
    assert registry.resolve("tyres", path) is PerantoniTyre
    registry.set_registry_only(True)
    with pytest.raises(ConfigError, match="module paths are disabled"):
        registry.resolve("tyres", path)


def test_example_plugin_used_from_yaml(car_file):
    data = yamlio.load(car_file)
    data["tyres"]["fl"] = {"model": "brush", "radius": 0.358, "mu": 1.2, "stiffness": 1.4e5}
    car = car_from_mapping(data, file=str(car_file))
    assert type(car.tyres["fl"]).__name__ == "BrushTyre"
    assert float(car.tyres["fl"].forces(0.0, 0.5, -4000.0).fy) == pytest.approx(1.2 * 4000.0)


def test_plugins_command_lists_builtins_and_example():
    proc = subprocess.run([sys.executable, "-m", "racesim.cli", "plugins"], capture_output=True, text=True)
    assert proc.returncode == 0
    assert "perantoni" in proc.stdout and "brush" in proc.stdout and "racesim.tyres:" in proc.stdout


def test_entry_point_objects_of_another_importlib_metadata_load(monkeypatch):
    """Dask swaps in the importlib_metadata backport; its entry points are not stdlib EntryPoints."""

    class BackportEntryPoint:
        name = "backport"

        def load(self):
            return PerantoniTyre

    monkeypatch.setattr(registry, "available", lambda kind: {"backport": BackportEntryPoint()})
    assert registry.resolve("tyres", "backport") is PerantoniTyre
