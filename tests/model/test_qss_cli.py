"""``racesim qss`` end to end on the Darlington scenario (coarse: stations every 40 m)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_qss_cli_darlington_writes_summary_and_profile(tmp_path):
    out = tmp_path / "qss"
    scenario = str(ROOT / "scenarios" / "darlington.yaml")
    r = subprocess.run(
        [sys.executable, "-m", "racesim.cli", "qss", scenario, "--out", str(out), "--step", "40"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] is True
    assert summary["stations"] == round(summary_length() / 40.0)
    # a NASCAR Cup lap of the ~2.1 km synthetic Darlington: 25-35 s, speeds between 40 and 100 m/s
    assert 25.0 < summary["lap_time_s"] < 35.0
    assert 40.0 < summary["min_speed_mps"] < summary["max_speed_mps"] < 100.0
    assert summary["wall_s"] > 0.0
    assert (out / "speed_profile.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = np.genfromtxt(out / "speed_profile.csv", delimiter=",", names=True)
    assert len(table) == summary["stations"]
    assert np.all(table["speed"] <= table["apex_speed"] + 1e-9)
    # lap time = closed integral of ds / s_dot, and s_dot ~ u on the centre line (|chi|, |v| small)
    L = summary_length()
    s, v = np.append(table["s"], L), np.append(table["speed"], table["speed"][0])
    assert summary["lap_time_s"] == pytest.approx(np.trapezoid(1.0 / v, s), rel=2e-3)


def summary_length() -> float:
    from racesim.track import load_track

    return load_track(ROOT / "tracks" / "darlington.yaml").surface("curved").length
