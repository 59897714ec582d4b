"""Public circuits nobody here wrote, fitted and solved as a new user would: default car, default settings.

Two circuits of the TUM racetrack database in ``../shared/data/tracks`` (plan view, 5 m stations):
Brands Hatch (3.9 km GP road course) and the Indianapolis oval (4.0 km, its banking not in the file).
Each is fitted with ``racesim fit-track`` (format detected, step from the survey) and solved flat with
``racesim solve --intervals 100`` (a coarse uniform mesh, to keep the test to about a minute a circuit)
and nothing else but the car and the track in the scenario, so every other solver setting is its
track-derived default. The lap must converge from the cold start without a slide warning, faster than
the quasi-steady lap on its guess line, at a mean speed a 410 kW, 1.55 t car can hold there: 35-60 m/s
on the road course; on the flat oval between the apex speed of its 250 m turns unbanked (about 40 m/s)
and the drag-limited top speed (about 95 m/s). ``bench/track_corpus.py`` runs all 24 circuits with
the default (graded) mesh.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from racesim.cli import main

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT.parent / "shared" / "data" / "tracks"

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not CORPUS.is_dir(), reason=f"the public-circuit corpus {CORPUS} is absent on this machine"),
]


@pytest.mark.parametrize(("circuit", "speeds"), [("BrandsHatch", (35.0, 60.0)), ("IMS", (40.0, 95.0))])
def test_a_public_circuit_fits_and_solves_with_the_defaults(circuit, speeds, tmp_path, capsys):
    track = tmp_path / f"{circuit}.yaml"
    assert main(["fit-track", str(CORPUS / f"{circuit}.csv"), "--out", str(track), "--quiet"]) == 0
    fit = json.loads((tmp_path / f"{circuit}_fit_report.json").read_text())
    assert fit["ipopt"]["success"]
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(
        f"schema_version: 1\nname: {circuit}\ncar: {ROOT / 'cars' / 'nascar_cup.yaml'}\ntrack: {track.name}\n"
        "direction: forward\nsurface: flat\n"
    )
    code = main(["solve", str(scenario), "--out", str(tmp_path / "out"), "--intervals", "100"])
    text = capsys.readouterr().out
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert code == 0 and summary["converged"], text[-2000:]
    assert summary["sliding"] == [] and summary["warnings"] == []
    assert "solver settings from the track" in text and "guess stations every" in text
    mean_speed = fit["length_m"] / summary["lap_time_s"]
    assert speeds[0] < mean_speed < speeds[1]
    assert summary["lap_time_s"] < summary["qss_lap_time_s"]
