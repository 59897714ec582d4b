"""Limits and finiteness through every entry point: alias bombs, oversize files, NaN/inf, CSV rows.

The loaders' promises (docs/security.md): YAML only through the safe loader; files over
``yamlio.MAX_BYTES`` and documents expanding to over ``yamlio.MAX_NODES`` nodes refused before
they are built; every number finite, the error naming the key (YAML) or the line/row and column
(CSV); CSV files over ``MAX_BYTES`` or with over ``MAX_ROWS`` data rows refused.
"""

from __future__ import annotations

import copy
import math
import re
from pathlib import Path

import pytest
import yaml

from racesim.aero.fit import read_wind_tunnel
from racesim.car import load_car
from racesim.cli import main
from racesim.core.errors import ConfigError
from racesim.io import csvio, telemetry, yamlio
from racesim.scenario import load_scenario
from racesim.sim.options import load_simulation
from racesim.track import Track, load_track
from tests.hardening.strategies import BOMB, CAR, TRACK, WIND_TUNNEL


def _scenario(tmp_path: Path, car: Path = CAR, track: Path = TRACK, extra: str = "") -> Path:
    p = tmp_path / "scenario.yaml"
    p.write_text(f"schema_version: 1\ncar: {car}\ntrack: {track}\n{extra}")
    return p


# ---------------------------------------------------------------- alias bombs and oversize files
@pytest.fixture
def bomb(tmp_path) -> Path:
    p = tmp_path / "bomb.yaml"
    p.write_text(BOMB)
    return p


@pytest.fixture
def oversize(tmp_path, monkeypatch) -> Path:
    monkeypatch.setattr(yamlio, "MAX_BYTES", 4096)
    p = tmp_path / "big.yaml"
    p.write_text("schema_version: 1\nname: " + "x" * 5000 + "\n")
    return p


ENTRY_POINTS = {
    "car": load_car,
    "track": load_track,
    "scenario": load_scenario,
    "scenario -> car": lambda p: load_scenario(_scenario(p.parent, car=p)).car(),
    "scenario -> track": lambda p: load_scenario(_scenario(p.parent, track=p)).track(),
}


@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
def test_alias_bomb_refused_by_every_loader(bomb, entry):
    with pytest.raises(ConfigError, match=r"bomb.yaml: document expands to more than 2000000 nodes"):
        ENTRY_POINTS[entry](bomb)


@pytest.mark.parametrize("entry", sorted(ENTRY_POINTS))
def test_oversize_file_refused_by_every_loader(oversize, entry):
    with pytest.raises(ConfigError, match=r"big.yaml: file larger than the 4 KiB limit"):
        ENTRY_POINTS[entry](oversize)


def test_alias_bomb_in_a_component_file(tmp_path, bomb):
    """A car whose aero entry names a bomb file: refused naming that file."""
    text = CAR.read_text()
    start, end = text.index("# BEGIN aero"), text.index("# END aero")
    car = tmp_path / "car.yaml"
    car.write_text(text[:start] + f"aero: {bomb.name}\n" + text[end + len("# END aero\n") :])
    with pytest.raises(ConfigError, match=r"bomb\.yaml: document expands"):
        load_car(car)


def test_node_limit_is_the_documented_one(tmp_path, monkeypatch):
    """A document just over a (patched) node limit is refused, one just under is read."""
    monkeypatch.setattr(yamlio, "MAX_NODES", 50)
    assert len(yamlio.loads("a: [" + ", ".join(["1"] * 40) + "]")["a"]) == 40  # 1 + 2 + 1 + 40 = 44 nodes
    with pytest.raises(ConfigError, match="more than 50 nodes"):
        yamlio.loads("a: [" + ", ".join(["1"] * 50) + "]")


@pytest.mark.parametrize("kind", ["bomb", "oversize"])
def test_cli_check_refuses(kind, bomb, tmp_path, monkeypatch, capsys):
    if kind == "oversize":
        monkeypatch.setattr(yamlio, "MAX_BYTES", 100)
        path = tmp_path / "big.yaml"
        path.write_text("schema_version: 1\n" + "#" * 200)
    else:
        path = bomb
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("racesim: error: ") and "Traceback" not in err
    assert ("expands to more than" if kind == "bomb" else "larger than") in err


def test_python_tags_never_construct_objects():
    for doc in (
        "!!python/object/apply:os.system ['true']",
        "a: !!python/name:os.system",
        "!!python/object/new:list [[1]]",
    ):
        with pytest.raises(ConfigError, match="not valid YAML"):
            yamlio.loads(doc)


# ---------------------------------------------------------------- finite numbers: YAML
@pytest.fixture(scope="module")
def track_doc():
    return yaml.safe_load(TRACK.read_text())


@pytest.mark.parametrize(
    ("path", "value", "key"),
    [
        (("length",), math.inf, "length"),
        (("centre_line", "s", 3), math.nan, r"centre_line.s\[3\]"),
        (("centre_line", "theta", 10), -math.inf, r"centre_line.theta\[10\]"),
        (("centre_line", "turns"), math.nan, "centre_line.turns"),
        (("centre_line", "origin", 2), math.inf, r"centre_line.origin\[2\]"),
        (("half_width_left", 0), math.nan, r"half_width_left\[0\]"),
        (("half_width_right", -1), math.inf, r"half_width_right\[837\]"),
        (("variants", "curved", "a3", 5), math.nan, r"variants.curved.a3\[5\]"),
        (("landmarks", "Turn 2"), math.nan, "landmarks.Turn 2"),
    ],
)
def test_track_non_finite_values_name_the_key(track_doc, path, value, key):
    doc = copy.deepcopy(track_doc)
    node = doc
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value
    with pytest.raises(ConfigError, match=rf"key '{key}'.*finite"):
        Track(doc, str(TRACK))


def test_track_yaml_spellings_of_nan_and_inf(tmp_path):
    """``.nan``, ``.inf``, ``-.Inf`` and ``1e999`` in a track file are floats and refused."""
    text = TRACK.read_text()
    for spelling in (".nan", ".inf", "-.Inf", "1e999"):
        p = tmp_path / "t.yaml"
        p.write_text(text.replace("length: 2095.0", f"length: {spelling}", 1))
        with pytest.raises(ConfigError, match="key 'length'"):
            load_track(p)


@pytest.mark.parametrize(
    ("section", "key"),
    [
        ({"step": math.nan}, "simulation.step"),
        ({"max_time": math.inf}, "simulation.max_time"),
        ({"start_n": -math.inf}, "simulation.start_n"),
        ({"sideslip_limit_deg": math.nan}, "simulation.sideslip_limit"),
    ],
)
def test_simulation_section_non_finite(section, key):
    with pytest.raises(ConfigError, match=rf"key '{key}'.*finite"):
        load_simulation(section, "s.yaml")


@pytest.mark.parametrize(
    ("driver", "key"),
    [
        ("{model: path_following, speed: .nan}", "driver.speed"),
        ("{model: path_following, preview_time: .inf}", "driver.preview_time"),
        ("{model: replay, lateral_gain: .nan}", "driver.lateral_gain"),
        ("{model: open_loop, time: [0, .inf], throttle: [0, 1]}", "driver.time"),
        ("{model: open_loop, time: [0, 1], throttle: [0, .nan]}", "driver.throttle"),
        # an integer beyond float range (found by the randomised fuzzing: it raised OverflowError)
        ("{model: open_loop, time: [0, 1" + "0" * 400 + "]}", "driver.time"),
    ],
)
def test_driver_section_non_finite(tmp_path, driver, key, capsys):
    """Through the scenario file and `racesim simulate` (refused before any model is built)."""
    sc = _scenario(tmp_path, extra=f"driver: {driver}\n")
    assert main(["simulate", str(sc), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"key '{key}'" in err and "finite" in err and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


def test_car_non_finite_value(tmp_path):
    p = tmp_path / "car.yaml"
    p.write_text(re.sub(r"\bmass: [0-9.]+", "mass: .nan", CAR.read_text(), count=1))
    with pytest.raises(ConfigError, match=r"key 'chassis.mass'.*finite"):
        load_car(p)


# ---------------------------------------------------------------- finite numbers: CSV
def test_telemetry_names_row_and_column(tmp_path):
    p = tmp_path / "lap.csv"
    p.write_text("# lap\ndistance_m,speed_mps\n0,50\n10,51\n20,nan\n")
    with pytest.raises(ConfigError, match=r"lap.csv: key 'row 5, column speed_mps': not a finite number"):
        telemetry.load_lap_csv(p)
    p.write_text("distance_m,speed_mps\n0,50\n10,1e999\n")
    with pytest.raises(ConfigError, match=r"row 3, column speed_mps"):
        telemetry.load_lap_csv(p)


def test_wind_tunnel_names_line_and_column(tmp_path):
    lines = WIND_TUNNEL.read_text().splitlines()
    header_at = next(i for i, line in enumerate(lines) if not line.startswith("#"))
    cols = lines[header_at].split(",")
    j = cols.index("CM_y")
    row = lines[header_at + 7].split(",")
    row[j] = "inf"
    lines[header_at + 7] = ",".join(row)
    p = tmp_path / "wt.csv"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError, match=rf"line {header_at + 8}, column {j + 1} \('CM_y'\): bad value"):
        read_wind_tunnel(p)


@pytest.mark.parametrize("module", [csvio, telemetry])
def test_csv_byte_limit(tmp_path, monkeypatch, module):
    monkeypatch.setattr(module, "MAX_BYTES", 64)
    p = tmp_path / "big.csv"
    p.write_text("distance_m,speed_mps\n" + "".join(f"{i},50\n" for i in range(20)))
    load = telemetry.load_lap_csv if module is telemetry else csvio.read_csv
    with pytest.raises(ConfigError, match="larger than"):
        load(p)
    parse = telemetry.parse_lap_csv if module is telemetry else csvio.parse_csv
    with pytest.raises(ConfigError, match="larger than"):
        parse(p.read_text())


@pytest.mark.parametrize("module", [csvio, telemetry])
def test_csv_row_limit(tmp_path, monkeypatch, module):
    """Exactly MAX_ROWS data rows load; one more is refused."""
    monkeypatch.setattr(module, "MAX_ROWS", 10)
    parse = telemetry.parse_lap_csv if module is telemetry else csvio.parse_csv
    ok = "distance_m,speed_mps\n" + "".join(f"{i},50\n" for i in range(10))
    parse(ok)
    with pytest.raises(ConfigError, match="more than 10 data rows"):
        parse(ok + "10,50\n")


def test_csv_non_utf8_and_empty(tmp_path):
    p = tmp_path / "x.csv"
    p.write_bytes("distance_m,speed_mps\n0,5\xe9\n".encode("latin-1"))
    for load in (csvio.read_csv, telemetry.load_lap_csv):
        with pytest.raises(ConfigError, match="not UTF-8"):
            load(p)
    p.write_bytes(b"")
    for load in (csvio.read_csv, telemetry.load_lap_csv):
        with pytest.raises(ConfigError, match="header"):
            load(p)


@pytest.mark.parametrize("command", ["check", "fit-track", "fit-aero"])
@pytest.mark.parametrize("special", ["/dev/zero", "/dev/urandom", "fifo", "loop"])
def test_special_files_are_refused_not_read(tmp_path, capsys, command, special):
    """A device, a FIFO or a symbolic-link loop: exit 2 at once (no unbounded read, no hang, no traceback)."""
    import os

    from racesim.cli import main

    if special == "fifo":
        path = tmp_path / "pipe.csv"
        os.mkfifo(path)
    elif special == "loop":
        path = tmp_path / "a.yaml"
        path.symlink_to(tmp_path / "b.yaml")
        (tmp_path / "b.yaml").symlink_to(path)
    else:
        path = special
    argv = {"check": ["check", str(path)], "fit-track": ["fit-track", str(path), "--format", "tum", "--out",
            str(tmp_path / "t.yaml")], "fit-aero": ["fit-aero", str(path), "--out", str(tmp_path / "a.yaml")]}  # fmt: skip
    assert main(argv[command]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and err.count("\n") == 1
    assert "not a regular file" in err or "symbolic link" in err


def test_the_yaml_size_limit_is_what_real_files_need(tmp_path):
    """The limit is 30x the largest real track (0.12 MB), far below the old 20 MiB (a 4 MB file took 27 s and
    744 MB to parse); a document just under it loads, one just over it is refused."""
    assert 2 * 1024 * 1024 <= yamlio.MAX_BYTES <= 8 * 1024 * 1024
    row = "  - [0.123456, 1.234567, 2.345678, 3.456789]\n"
    text = "grid:\n" + row * ((yamlio.MAX_BYTES - 100) // len(row))
    assert len(yamlio.loads(text)["grid"]) > 50_000
    with pytest.raises(ConfigError, match="limit"):
        yamlio.loads(text + row * 1000)


def test_survey_coordinates_of_impossible_size_are_refused(tmp_path, capsys):
    from racesim.cli import main

    survey = tmp_path / "far.csv"
    rows = [f"{1.5e14 + 100.0 * __import__('math').cos(a / 20):.6f},{100.0 * __import__('math').sin(a / 20):.6f},5,5"
            for a in range(126)]  # fmt: skip
    survey.write_text("# x_m,y_m,w_tr_right_m,w_tr_left_m\n" + "\n".join(rows) + "\n")
    assert main(["fit-track", str(survey), "--out", str(tmp_path / "t.yaml"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "beyond 1e+07 m" in err and "1.5e+14" in err and err.count("\n") == 1
