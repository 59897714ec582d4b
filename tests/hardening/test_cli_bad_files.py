"""Every command given a bad file exits 2 with one line on stderr and no traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from racesim.cli import main
from tests.hardening.strategies import BOMB, CAR, SCENARIO, TRACK, WIND_TUNNEL

BAD_YAML = {
    "missing": None,
    "folder": "",
    "syntax": "a: [1, 2\nb: 3\n",
    "alias_bomb": BOMB,
    "random_bytes": b"\x89PNG\r\n\x1a\n\x00\xff\xfe\x00",
    "utf16": "schema_version: 1\n".encode("utf-16"),
    "empty": "",
    "list": "- 1\n- 2\n",
    "python_tag": "!!python/object/apply:os.system ['true']\n",
    "nan_schema": "schema_version: .nan\n",
}
BAD_CSV = {
    "missing": None,
    "folder": "",
    "random_bytes": b"\x00\x01\xff\xfe\x00",
    "empty": "",
    "no_header": "1,2,3\n4,5,6\n",
    "nan": None,  # the shipped data with one cell 'nan'
    "huge": None,  # the shipped data with one cell 1e999
}


def _write(tmp_path: Path, name: str, content, suffix: str) -> Path:
    p = tmp_path / f"bad_{name}{suffix}"
    if content is None and name == "missing":
        return p
    if content == "" and name == "folder":
        p.mkdir()
        return p
    if isinstance(content, bytes):
        p.write_bytes(content)
    else:
        p.write_text(content)
    return p


def _bad_csv(tmp_path: Path, name: str) -> Path:
    if name in ("nan", "huge"):
        lines = WIND_TUNNEL.read_text().splitlines()
        i = next(k for k, line in enumerate(lines) if not line.startswith("#")) + 3
        cells = lines[i].split(",")
        cells[2] = "nan" if name == "nan" else "1e999"
        lines[i] = ",".join(cells)
        p = tmp_path / f"bad_{name}.csv"
        p.write_text("\n".join(lines) + "\n")
        return p
    return _write(tmp_path, name, BAD_CSV[name], ".csv")


def _small_wind_tunnel(tmp_path: Path) -> Path:
    """The shipped data cut to 60 samples (enough for the 35-term fit, fast)."""
    lines = WIND_TUNNEL.read_text().splitlines(keepends=True)
    p = tmp_path / "wt.csv"
    p.write_text(
        "".join(
            [line for line in lines if line.startswith("#")] + [line for line in lines if not line.startswith("#")][:61]
        )
    )
    return p


def _yaml_commands(bad: Path, out: Path, wt: Path = WIND_TUNNEL) -> dict[str, list[str]]:
    return {
        "check": ["check", str(bad)],
        "demo": ["demo", str(bad), "--out", str(out)],
        "qss": ["qss", str(bad), "--out", str(out)],
        "simulate": ["simulate", str(bad), "--out", str(out)],
        "tyre-rig": ["tyre-rig", str(bad), "--out", str(out)],
        "fit-aero --car": ["fit-aero", str(wt), "--car", str(bad)],
        "view": ["view", str(bad)],
    }


_REPLAY = ("simulate", str(SCENARIO), "--driver", "replay")


def _csv_commands(bad: Path, out: Path) -> dict[str, list[str]]:
    return {
        "fit-aero": ["fit-aero", str(bad), "--out", str(out / "aero.yaml")],
        "simulate --reference": [*_REPLAY, "--reference", str(bad), "--out", str(out)],
    }


def _check_one_line(rc: int, err: str) -> None:
    assert rc == 2, err
    assert err.count("\n") == 1, err
    assert err.startswith("racesim: error: ") and "Traceback" not in err


#: fit-aero --car treats the car file as text: it replaces the marked aero block and only checks that the
#: result is YAML, so an empty file or one with a bad schema_version gets an aero block (not refused).
_TEXT_ONLY = {("fit-aero --car", "empty"), ("fit-aero --car", "nan_schema")}
YAML_CASES = [
    (c, b) for c in sorted(_yaml_commands(Path("x"), Path("o"))) for b in sorted(BAD_YAML) if (c, b) not in _TEXT_ONLY
]


@pytest.mark.parametrize(("command", "bad"), YAML_CASES)
def test_yaml_commands_with_bad_files(tmp_path, capsys, command, bad):
    path = _write(tmp_path, bad, BAD_YAML[bad], ".yaml")
    out = tmp_path / "out"
    car_copy = None
    if command == "fit-aero --car" and bad not in ("missing", "folder", "alias_bomb"):
        car_copy = path.read_bytes()
    rc = main(_yaml_commands(path, out, _small_wind_tunnel(tmp_path))[command])
    _check_one_line(rc, capsys.readouterr().err)
    if car_copy is not None:
        assert path.read_bytes() == car_copy  # untouched
    produced = [p.name for p in out.rglob("*") if p.name != ".racesim-output"] if out.exists() else []
    assert produced == []


@pytest.mark.parametrize("bad", sorted(BAD_CSV))
@pytest.mark.parametrize("command", sorted(_csv_commands(Path("x"), Path("o"))))
def test_csv_commands_with_bad_files(tmp_path, capsys, command, bad):
    path = _bad_csv(tmp_path, bad)
    out = tmp_path / "out"
    rc = main(_csv_commands(path, out)[command])
    _check_one_line(rc, capsys.readouterr().err)
    assert not out.exists() or [p.name for p in out.iterdir()] in ([], [".racesim-output"])


def test_bad_track_and_car_behind_a_scenario(tmp_path, capsys):
    """A scenario naming a broken car or track: the error names the broken file, exit 2."""
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(BOMB)
    for car, track in ((bomb, TRACK), (CAR, bomb)):
        sc = tmp_path / "s.yaml"
        sc.write_text(f"schema_version: 1\ncar: {car}\ntrack: {track}\n")
        for cmd in (["check", str(sc)], ["qss", str(sc), "--out", str(tmp_path / "q")]):
            rc = main(cmd)
            err = capsys.readouterr().err
            _check_one_line(rc, err)
            assert "bomb.yaml" in err


def test_real_process_exit_code_and_single_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(BOMB)
    exe = Path(sys.executable).parent / "racesim"
    proc = subprocess.run([str(exe), "check", str(bad)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr and proc.stdout == ""


#: Commands other issues added (solve, sweep, fit-track, report): the same promise, a smaller set of bad files.
NEW_COMMANDS = {
    "solve": lambda bad, out: ["solve", str(bad), "--out", str(out)],
    "sweep": lambda bad, out: ["sweep", str(bad), "--out", str(out)],
    "fit-track": lambda bad, out: ["fit-track", str(bad), "--format", "tum", "--out", str(out / "t.yaml")],
    "fit-track detected": lambda bad, out: ["fit-track", str(bad), "--out", str(out / "t.yaml")],
    "report --telemetry": lambda bad, out: ["report", str(out), "--telemetry", str(bad)],
    "report": lambda bad, out: ["report", str(bad)],
}
NEW_BAD = ["missing", "random_bytes", "alias_bomb", "syntax"]


@pytest.mark.parametrize("bad", NEW_BAD)
@pytest.mark.parametrize("command", sorted(NEW_COMMANDS))
def test_other_commands_with_bad_files(tmp_path, capsys, command, bad):
    import racesim.commands as pkg

    module = command.split()[0].replace("-", "_")
    if not (Path(pkg.__path__[0]) / f"{module}.py").exists():
        pytest.skip(f"racesim {command} does not exist yet")
    csv_input = command in ("fit-track", "fit-track detected", "report --telemetry")
    path = _write(tmp_path, bad, BAD_YAML[bad], ".csv" if csv_input else ".yaml")
    out = tmp_path / "out"
    rc = main(NEW_COMMANDS[command](path, out))
    _check_one_line(rc, capsys.readouterr().err)


@pytest.mark.parametrize(
    ("entry", "named"),
    [
        ("wheel_mass: -1.0\n", "multibody.yaml"),  # a value out of range in the car's multibody file
        ("wheel_mass: 31.0\nwheel_mas: 2\n", "multibody.yaml"),  # an unknown key
        (None, "car.yaml: key 'multibody'"),  # the file the car names is not there: the car's key is named
        # a damper curve that is not monotonic, one without its [0, 0] point, one with a broken pair
        ("damper_curve_front: [[-1, -3000], [0, 0], [0.1, 900], [0.3, 800]]\n", "key 'damper_curve_front'"),
        ("damper_curve_rear: [[-1, -3000], [1, 3000]]\n", "key 'damper_curve_rear'"),
        ("damper_curve_rear: [[-1, -3000], [0, 0], [1]]\n", "key 'damper_curve_rear.2'"),
        ("spring_progression_front: [[0, 100], [0.05, 2000]]\n", "key 'spring_progression_front'"),
    ],
)
def test_a_bad_multibody_file_behind_a_car(tmp_path, capsys, entry, named):
    """The car's ``multibody:`` file: one line naming that file and the key (or, when it is missing, the car's
    ``multibody`` key), exit 2."""
    import yaml

    data = yaml.safe_load(CAR.read_text())
    if entry is None:
        data["multibody"] = str(tmp_path / "missing_multibody.yaml")
    else:
        (tmp_path / "multibody.yaml").write_text("schema_version: 1\n" + entry)
        data["multibody"] = "multibody.yaml"
    car = tmp_path / "car.yaml"
    car.write_text(yaml.safe_dump(data))
    rc = main(["check", str(car)])
    err = capsys.readouterr().err
    _check_one_line(rc, err)
    assert named in err and ("multibody.yaml" in err or entry is None)
