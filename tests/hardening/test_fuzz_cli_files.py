"""Command-line fuzzing with files: each subcommand that reads a file gets the shipped file with random
character-level edits, through ``racesim.cli.main`` (the code a user's command runs, parser, loaders,
checks and exit codes included).

An input is either accepted, when the command reaches its long work (a solve, the station solves, the
simulation, the sweep, the fit; stubbed here by a sentinel, so no input costs more than its loading),
or refused with exit code 2 and one ``racesim: error:`` line that names the file it is about, never a
traceback. The commands that finish quickly (check, fit-aero, tyre-rig) run to the end.
"""

from __future__ import annotations

import random
import shutil
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from racesim import cli
from tests.hardening.fuzzcount import tried
from tests.hardening.strategies import CAR, ROOT, SCENARIO, TRACK, fuzz, mutate_text

WIND_TUNNEL = ROOT / "cars" / "data" / "nascar_wind_tunnel.csv"


class Accepted(Exception):  # noqa: N818 (a sentinel, not an error)
    """Raised by the stub of a command's long work: the input got through every check before it."""


def _accepted(*args, **kwargs):
    raise Accepted


#: the long work of each command, stubbed (module, attribute)
LONG_WORK = {
    "solve": ("racesim.lap.solve", "solve_scenario"),
    "qss": ("racesim.qss.profile", "solve_qss"),
    "simulate": ("racesim.sim.simulator", "Simulator"),
    "sweep": ("racesim.sweep.runner", "run_sweep"),
    "fit-track": ("racesim.commands.fit_track", "fit_survey"),
}


def _names_the_file(message: str, files: list[Path]) -> bool:
    """Whether a refusal names one of the files involved (the edited one or a file it names)."""
    return any(f.name in message for f in files)


def _run(family: str, argv: list[str], files: list[Path], capsys) -> str:
    """Run the command; 'accepted' or 'refused' (asserting what a refusal must look like), tallied under
    ``family``."""
    try:
        code = cli.main(argv)
    except Accepted:
        code = 0
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err
    tried(f"{family}:{'accepted' if code == 0 else 'refused'}")
    if code == 0:
        return "accepted"
    assert code == 2, (code, captured.err[-2000:])
    lines = [line for line in captured.err.strip().splitlines() if line.startswith("racesim: ")]
    assert len(lines) == 1 and lines[0].startswith("racesim: error: "), captured.err[-2000:]
    assert _names_the_file(lines[0], files), lines[0]
    return "refused"


@pytest.fixture
def stubbed(monkeypatch):
    import importlib

    for module, name in LONG_WORK.values():
        monkeypatch.setattr(importlib.import_module(module), name, _accepted)


def _edited(tmp_path: Path, original: Path, rnd: random.Random, edits: int, name: str | None = None) -> Path:
    path = tmp_path / (name or original.name)
    path.write_text(mutate_text(original.read_text(), rnd, edits))
    return path


def _project(tmp_path: Path) -> dict[str, Path]:
    """The shipped scenario, car, track and sweep copied in the project's layout (the files name each other
    by the same relative paths, so an edit's position never depends on the temporary folder's name)."""
    files = {
        "scenario": SCENARIO,
        "car": CAR,
        "track": TRACK,
        "sweep": ROOT / "scenarios" / "darlington_springs_sweep.yaml",
    }
    copies = {}
    for kind, path in files.items():
        copy = tmp_path / path.relative_to(ROOT)
        copy.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(path, copy)
        copies[kind] = copy
    return copies


SCENARIO_COMMANDS = {
    "solve": ["solve", "{scenario}", "--out", "{out}"],
    "qss": ["qss", "{scenario}", "--out", "{out}"],
    "simulate": ["simulate", "{scenario}", "--out", "{out}"],
    "check": ["check", "{file}"],
}


@fuzz(40)
@given(
    st.randoms(use_true_random=False),
    st.integers(1, 4),
    st.sampled_from(sorted(SCENARIO_COMMANDS)),
    st.sampled_from(["scenario", "car", "track"]),
)
def test_an_edited_file_through_a_scenario_command(tmp_path_factory, stubbed, capsys, rnd, edits, command, which):
    """The scenario, its car or its track edited, then `solve`, `qss`, `simulate` or `check`."""
    files = _project(tmp_path_factory.mktemp("f"))
    edited = files[which]
    edited.write_text(mutate_text(edited.read_text(), rnd, edits))
    file = edited if command == "check" else files["scenario"]
    out = files["scenario"].parent / "out"
    argv = [a.format(scenario=files["scenario"], file=file, out=out) for a in SCENARIO_COMMANDS[command]]
    _run(f"cli:files:{command}:{which}", argv, [files["scenario"], files["car"], files["track"]], capsys)


@fuzz(30)
@given(st.randoms(use_true_random=False), st.integers(1, 4))
def test_an_edited_sweep_file(tmp_path_factory, stubbed, capsys, rnd, edits):
    files = _project(tmp_path_factory.mktemp("s"))
    sweep = files["sweep"]
    sweep.write_text(mutate_text(sweep.read_text(), rnd, edits))
    _run(
        "cli:files:sweep", ["sweep", str(sweep), "--out", str(sweep.parent / "out")], [sweep, files["scenario"]], capsys
    )


@pytest.fixture(scope="module")
def survey(tmp_path_factory) -> Path:
    """Darlington's curved surface as a TUM survey (banked, a station every 5 m)."""
    from racesim.fitting.generator import write_tum
    from racesim.track import load_track

    path = tmp_path_factory.mktemp("survey") / "darlington_tum.csv"
    return write_tum(load_track(TRACK).surface("curved"), path, 5.0)


@fuzz(30)
@given(st.randoms(use_true_random=False), st.integers(1, 4))
def test_an_edited_survey_through_fit_track(tmp_path_factory, stubbed, capsys, survey, rnd, edits):
    tmp = tmp_path_factory.mktemp("t")
    survey = _edited(tmp, survey, rnd, edits)
    _run("cli:files:fit-track", ["fit-track", str(survey), "--out", str(tmp / "track.yaml")], [survey], capsys)


@fuzz(30)
@given(st.randoms(use_true_random=False), st.integers(1, 4), st.booleans())
def test_an_edited_file_through_fit_aero(tmp_path_factory, capsys, rnd, edits, edit_the_car):
    """The wind-tunnel table or the car edited; an accepted run rewrites the car's aero block (a copy)."""
    tmp = tmp_path_factory.mktemp("a")
    table = _edited(tmp, WIND_TUNNEL, rnd, edits) if not edit_the_car else shutil.copy(WIND_TUNNEL, tmp)
    car = _edited(tmp, CAR, rnd, edits) if edit_the_car else shutil.copy(CAR, tmp)
    _run("cli:files:fit-aero", ["fit-aero", str(table), "--car", str(car)], [Path(table), Path(car)], capsys)


@fuzz(20)
@given(st.randoms(use_true_random=False), st.integers(1, 4))
def test_an_edited_car_through_tyre_rig(tmp_path_factory, capsys, rnd, edits):
    tmp = tmp_path_factory.mktemp("r")
    car = _edited(tmp, CAR, rnd, edits)
    _run("cli:files:tyre-rig", ["tyre-rig", str(car), "--corner", "fl", "--out", str(tmp / "out")], [car], capsys)
