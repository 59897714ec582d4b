"""The simulation pipeline behind ``racesim simulate`` (racesim.sim.run)."""

from __future__ import annotations

import contextlib
import json
from pathlib import Path

import attrs
import pytest

from racesim.core.errors import ConfigError
from racesim.scenario import load_scenario
from racesim.sim.run import driver_key, simulate_scenario, simulation_options

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "darlington.yaml"


def test_the_options_are_the_section_with_the_laps_given_apart() -> None:
    sc = load_scenario(SCENARIO)
    assert simulation_options(sc, 3).laps == 3.0
    assert simulation_options(sc).laps == simulation_options(sc, None).laps
    with pytest.raises(ConfigError, match="--laps"):
        simulation_options(sc, -1)


def test_a_driver_is_named_by_its_key_or_its_class_path() -> None:
    sc = load_scenario(SCENARIO)
    assert driver_key(sc.driver("path_following")) == "path_following"

    class Unregistered(type(sc.driver("path_following"))):
        key = ""

    assert driver_key(Unregistered(sc.driver().params)).endswith(":" + Unregistered.__qualname__)


def test_the_run_writes_its_results_after_running_inside_the_given_contexts(tmp_path: Path) -> None:
    sc = load_scenario(SCENARIO)
    opts = attrs.evolve(simulation_options(sc), max_time=0.4, jit=False, progress_interval=0.0)
    entered: list[str] = []

    @contextlib.contextmanager
    def phase(name: str):
        entered.append(f"{name} in")
        yield
        entered.append(f"{name} out")

    lines: list[str] = []
    run = simulate_scenario(sc, tmp_path, opts, say=lines.append, running=phase("running"),
                            writing=phase("writing"), extra={"driver": "path_following", "note": "test"})  # fmt: skip
    assert entered == ["running in", "running out", "writing in", "writing out"]
    assert lines and "driver path_following" in lines[0]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["note"] == "test" and summary == run.summary
    assert 0.4 - 1e-9 <= run.result.sim_time <= 0.4 + opts.chunk_time  # stops at the chunk that passes max_time
    rows = (tmp_path / "trajectory.csv").read_text().splitlines()
    assert len([r for r in rows if r and not r.startswith("#")]) > 2
