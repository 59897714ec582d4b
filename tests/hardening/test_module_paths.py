"""``package.module:Class`` in track surface variants and driver sections; RACESIM_REGISTRY_ONLY.

Naming a module imports it (runs its top-level code); registry-only mode refuses paths before
importing anything.
"""

from __future__ import annotations

import copy
import sys

import pytest
import yaml

from racesim.cli import main
from racesim.core import registry
from racesim.core.errors import ConfigError
from racesim.track import Track
from tests.hardening.strategies import CAR, TRACK


@pytest.fixture(scope="module")
def track_doc():
    return yaml.safe_load(TRACK.read_text())


def _with_flat_model(doc, model):
    d = copy.deepcopy(doc)
    d["variants"]["flat"]["model"] = model
    return d


@pytest.mark.parametrize(
    ("model", "fragment"),
    [
        ("racesim.drivers.path_following:PathFollowing", "not a subclass of Surface"),
        ("racesim.surfaces.base:Surface.__init__", "malformed path"),
        ("racesim.core.smooth:smooth_abs", "not a subclass of Surface"),
        ("racesim.surfaces.base:Surface", "abstract class"),
        ("racesim.surfaces.road:RibbonParams", "not a subclass of Surface"),
        ("no_such_pkg_xyz.mod:Road", "cannot import module"),
        ("racesim.surfaces.ribbon:Nope", "has no attribute"),
        ("flat_ribon", "did you mean 'flat_ribbon'"),
        (42, "wrong type"),
    ],
)
def test_track_surface_model_paths(track_doc, model, fragment):
    with pytest.raises(ConfigError) as err:
        Track(_with_flat_model(track_doc, model), str(TRACK))
    assert "key 'variants.flat.model'" in str(err.value) and fragment in str(err.value)


def test_track_surface_module_path_to_a_real_surface_class(track_doc):
    t = Track(_with_flat_model(track_doc, "racesim.surfaces.ribbon:FlatRibbon"), str(TRACK))
    assert type(t.surface("flat")).__name__ == "FlatRibbon"


@pytest.fixture
def sentinel_module(tmp_path, monkeypatch):
    """A module on sys.path that records being imported (what a hostile file could run)."""
    mark = tmp_path / "imported.txt"
    (tmp_path / "evil_racesim_plugin.py").write_text(f"open({str(mark)!r}, 'w').write('ran')\nclass Road:\n    pass\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    yield mark
    sys.modules.pop("evil_racesim_plugin", None)


def test_module_path_imports_the_module(track_doc, sentinel_module):
    """Documented behaviour: a module path runs the module's top-level code (then is refused, not a Surface)."""
    with pytest.raises(ConfigError, match="not a subclass of Surface"):
        Track(_with_flat_model(track_doc, "evil_racesim_plugin:Road"), str(TRACK))
    assert sentinel_module.exists()


@pytest.mark.parametrize("how", ["env", "call"])
def test_registry_only_refuses_before_importing(track_doc, sentinel_module, monkeypatch, how):
    if how == "env":
        monkeypatch.setenv("RACESIM_REGISTRY_ONLY", "1")
    else:
        registry.set_registry_only(True)
    with pytest.raises(ConfigError, match="RACESIM_REGISTRY_ONLY") as err:
        Track(_with_flat_model(track_doc, "evil_racesim_plugin:Road"), str(TRACK))
    assert "key 'variants.flat.model'" in str(err.value)
    assert not sentinel_module.exists()
    Track(track_doc, str(TRACK))  # registry keys still work


@pytest.mark.parametrize(
    ("driver", "fragment"),
    [
        ("racesim.surfaces.ribbon:FlatRibbon", "not a subclass of Driver"),
        ("racesim.drivers.base:Driver", "abstract class"),
        ("evil_racesim_plugin:Road", "not a subclass of Driver"),
        ("pathfollowing", "did you mean 'path_following'"),
    ],
)
def test_driver_model_paths_through_simulate(tmp_path, sentinel_module, capsys, driver, fragment):
    sc = tmp_path / "s.yaml"
    sc.write_text(f"schema_version: 1\ncar: {CAR}\ntrack: {TRACK}\ndriver: {{model: '{driver}'}}\n")
    assert main(["simulate", str(sc), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    if fragment:
        assert "key 'driver.model'" in err and fragment in err
    assert not (tmp_path / "out").exists()


def test_driver_module_path_refused_in_registry_only_mode(tmp_path, sentinel_module, monkeypatch, capsys):
    monkeypatch.setenv("RACESIM_REGISTRY_ONLY", "yes")
    sc = tmp_path / "s.yaml"
    sc.write_text(f"schema_version: 1\ncar: {CAR}\ntrack: {TRACK}\n")
    assert main(["simulate", str(sc), "--driver", "evil_racesim_plugin:Road", "--out", str(tmp_path / "o")]) == 2
    assert "RACESIM_REGISTRY_ONLY" in capsys.readouterr().err
    assert not sentinel_module.exists()
