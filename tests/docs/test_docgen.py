"""The documentation generator: coverage of the parameter classes, plug-in exclusion, determinism, CLI."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import attrs
import pytest

from racesim import docgen, scenario
from racesim.chassis import Chassis
from racesim.cli import main
from racesim.core import params, registry
from racesim.core.fields import integer
from racesim.core.params import quantity
from racesim.tyres.base import Tyre, TyreForces


@pytest.fixture(autouse=True)
def _fresh_registry():
    registry.clear_cache()
    yield
    registry.clear_cache()
    registry._extra.get("tyres", {}).pop("outsider", None)


def _table_rows(text: str, heading: str) -> dict[str, list[str]]:
    """Rows (key -> cells) of the first parameter table after a Markdown heading."""
    start = text.index(heading + "\n")
    rows: dict[str, list[str]] = {}
    in_table = False
    for line in text[start:].splitlines()[1:]:
        if line.startswith("| key | type |"):
            in_table = True
            continue
        if in_table and line.startswith("|---"):
            continue
        if in_table and line.startswith("| "):
            cells = [c.strip() for c in line.strip("|").split(" | ")]
            rows[re.match(r"`([^`]+)`", cells[0]).group(1)] = cells
        elif in_table:
            break
    return rows


def _check_class_table(text: str, heading: str, cls: type) -> None:
    rows = _table_rows(text, heading)
    assert list(rows) == [f.name for f in attrs.fields(cls) if params.declared_info(f) is not None]
    fields = [f for f in attrs.fields(cls) if params.field_info(f) is not None]
    for f in fields:
        info = params.field_info(f)
        cells = rows[f.name]
        assert cells[2] == (info["units"] or "-")
        if f.default is attrs.NOTHING:
            assert cells[3] == "required"
        elif info["auto"]:
            assert cells[3] == "`auto`"
        else:  # the printed default reads back to the same number(s)
            printed = [float(v) for v in cells[3].strip("[]").split(",")]
            expected = list(f.default) if isinstance(f.default, tuple) else [f.default]
            assert printed == expected
        span = cells[4].removeprefix("`auto`, or ") if info["auto"] else cells[4]
        if info["lower"] is not None:
            lo = float(span[1:].split(",")[0])
            assert lo == info["lower"] and span[0] == ("(" if info["lower_open"] else "[")
        if info["angle"]:
            assert f"`{f.name}_deg`" in cells[0]


def test_every_builtin_parameter_is_documented_with_units_default_and_range():
    text = docgen.yaml_reference()
    _check_class_table(text, "### Chassis", Chassis)
    documented = 0
    for kind in registry.GROUPS:
        classes, broken = docgen.own_components(kind)
        assert not broken, f"built-in {kind} entry points fail to load: {broken}"
        for key, cls in classes.items():
            assert f"#### `{key}`" in text
            p = getattr(cls, "Params", None)
            if isinstance(p, type) and attrs.has(p):
                _check_class_table(text, f"#### `{key}`", p)
                documented += 1
    assert documented >= 4  # tyre, aero, suspension, powertrain at least


def test_car_and_scenario_top_level_keys_come_from_the_loaders():
    from racesim import car

    text = docgen.yaml_reference()
    car_part = text[text.index("## Car files") : text.index("## Track files")]
    for key, required in car._CAR_KEYS.items():
        assert re.search(rf"^\| `{key}` \| {'yes' if required else 'no'} \|", car_part, re.M), key
    scen_part = text[text.index("## Scenario files") : text.index("## Sweep files")]
    for key in scenario._KEYS:
        assert f"| `{key}` |" in scen_part, key
    assert "`forward` or `reverse` (default `forward`)" in scen_part


def test_third_party_plugins_are_left_out():
    """The example brush tyre plug-in is installed for the test suite; it must not reach the reference."""

    class OutsiderTyre(Tyre):
        """A tyre from outside racesim."""

        Params = type(None)

        def forces(self, kappa, alpha, fz):
            return TyreForces(fx=0.0, fy=0.0)

    registry.register("tyres", "outsider", OutsiderTyre)
    all_tyres, _ = registry.load_all("tyres")
    assert "outsider" in all_tyres
    text = docgen.yaml_reference()
    assert "outsider" not in text and "Outsider" not in text
    if "brush" in all_tyres:  # installed in racesim's dev environment
        assert "brush" not in text and "racesim_brush_tyre" not in text


def test_scenario_section_with_options_class_is_documented(monkeypatch):
    @attrs.frozen
    class SolverOptions:
        """Options of the lap solve."""

        tolerance: float = quantity("-", "NLP tolerance", default=1e-8, lower=0.0, lower_open=True)

    monkeypatch.setitem(scenario.SECTIONS, "solver", SolverOptions)
    text = docgen.yaml_reference()
    assert "### Section solver" in text
    rows = _table_rows(text, "### Section solver")
    assert rows["tolerance"][1:5] == ["number", "-", "1e-08", "(0.0, inf]"]
    assert "see [solver](#section-solver)" in text


def test_every_section_key_is_documented_from_its_declaration():
    """Every field of every scenario section and of the sweep file has a row with its type, default and range."""
    from racesim.sweep.config import SweepFile

    text = docgen.yaml_reference()
    for name, cls in (*scenario.SECTIONS.items(), ("sweep file", SweepFile)):
        heading = f"### Section {name}" if name != "sweep file" else "## Sweep files"
        rows = _table_rows(text, heading)
        assert list(rows) == [f.name for f in attrs.fields(cls)], name
        for f in attrs.fields(cls):
            kind, _units, default, valid = rows[f.name][1:5]
            assert kind and valid, (name, f.name)
            assert (default == "required") == (f.default is attrs.NOTHING), (name, f.name)


def test_track_keys_and_sweep_keys_are_picked_up(monkeypatch):
    import racesim.track
    from racesim.sweep import config

    keys = {"schema_version": True, "centreline": True}
    monkeypatch.setattr(racesim.track, "TRACK_KEYS", keys)

    @attrs.frozen(kw_only=True)
    class SweepFile(config.SweepFile):
        """A sweep file with one more key."""

        jobs: int = integer("-", "parallel jobs", default=1, lower=1)

    monkeypatch.setattr(config, "SweepFile", SweepFile)
    text = docgen.yaml_reference()
    track_part = text[text.index("## Track files") : text.index("## Scenario files")]
    assert "| `centreline` | yes |" in track_part
    sweep_part = text[text.index("## Sweep files") : text.index("## Components")]
    assert "| `jobs` | integer | - | 1 |" in sweep_part and "| `parameters` | mapping | - | required |" in sweep_part


def test_output_is_deterministic_and_portable(monkeypatch):
    first = docgen.render()
    monkeypatch.setenv("COLUMNS", "37")  # argparse would wrap at the terminal width
    second = docgen.render()
    assert first == second
    root = str(docgen.project_root())
    for text in first.values():
        assert root not in text and str(Path.home()) not in text
        assert not re.search(r"\b20\d\d-\d\d-\d\d\b", text)  # no dates


def test_cli_reference_lists_every_subcommand_with_its_options():
    from racesim.cli import build_parser

    text = docgen.cli_reference()
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert sub.choices, "no subcommands"
    for name, p in sub.choices.items():
        assert f"## racesim {name}\n" in text
        section = text[text.index(f"## racesim {name}\n") :]
        for action in p._actions:
            for opt in action.option_strings:
                assert opt in section, (name, opt)


def test_docs_command_writes_then_checks(tmp_path, capsys):
    assert main(["docs", "--check", "--out", str(tmp_path)]) == 1
    assert "racesim docs" in capsys.readouterr().err
    assert main(["docs", "--out", str(tmp_path)]) == 0
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written == sorted([docgen.YAML_REFERENCE, docgen.CLI_REFERENCE])  # no temp files left behind
    assert main(["docs", "--check", "--out", str(tmp_path)]) == 0
    path = tmp_path / docgen.CLI_REFERENCE
    path.write_text(path.read_text() + "hand edit\n")
    capsys.readouterr()
    assert main(["docs", "--check", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert docgen.CLI_REFERENCE in err and "run `racesim docs`" in err
