"""CLI: exit codes, JSON output, output-folder safety."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from racesim.cli import main
from racesim.core.errors import ConfigError
from racesim.io.outdir import finish_outputs, prepare_output_dir


def _run(*args):
    return subprocess.run([sys.executable, "-m", "racesim.cli", *args], capture_output=True, text=True)


def test_check_car_json_has_static_setup(car_file):
    proc = _run("check", str(car_file), "--json")
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    setup = summary["static_setup"]
    assert setup["order"] == ["fr", "fl", "rr", "rl"]
    assert setup["d"] == pytest.approx(-0.0105, abs=5e-5)
    assert setup["X"][3] == pytest.approx(0.0490871, rel=2e-4)


def test_check_scenario(scenario_file, capsys):
    assert main(["check", str(scenario_file)]) == 0
    assert "scenario:" in capsys.readouterr().out


def test_missing_file_exit_2(tmp_path):
    proc = _run("check", str(tmp_path / "nope.yaml"))
    assert proc.returncode == 2
    assert "file not found" in proc.stderr and "Traceback" not in proc.stderr


def test_unknown_file_kind_exit_2(tmp_path):
    p = tmp_path / "x.yaml"
    p.write_text("schema_version: 1\nfoo: 1\n")
    proc = _run("check", str(p))
    assert proc.returncode == 2 and "cannot tell what this file is" in proc.stderr


def test_bad_arguments_exit_2():
    assert _run("check").returncode == 2
    assert _run("no-such-command").returncode == 2


def test_output_folder_needs_force_and_keeps_foreign_files(tmp_path):
    out = prepare_output_dir(tmp_path / "run", force=False)
    (out / "result.json").write_text("{}")
    finish_outputs()
    with pytest.raises(ConfigError, match="--force"):
        prepare_output_dir(out, force=False)
    fresh = prepare_output_dir(out, force=True)
    finish_outputs()
    assert not (fresh / "result.json").exists()
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    with pytest.raises(ConfigError, match="did not create"):
        prepare_output_dir(foreign, force=True)
    assert (foreign / "thesis.tex").read_text() == "precious"
