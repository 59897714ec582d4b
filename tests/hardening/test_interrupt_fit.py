"""Ctrl-C during `racesim fit-track`: IPOPT stops at its next iteration, the last iterate is written
(track YAML, fit report, residual PNG) marked incomplete, the YAML loads, and the exit code is 130."""

from __future__ import annotations

import json
import signal

import pytest

from racesim.fitting import generator
from racesim.io import yamlio
from racesim.track import load_track
from tests.hardening.strategies import TRACK
from tests.hardening.test_interrupts import Run


@pytest.fixture(scope="module")
def survey(tmp_path_factory):
    folder = tmp_path_factory.mktemp("survey")
    spec = generator.SurveySpec(boundary_step=4.0, cloud_density=0.03, seed=5)  # small: a 6 m step fits in ~5 s
    return generator.write(generator.sample(load_track(TRACK).surface("curved"), spec), folder, "dar")


@pytest.mark.slow
def test_sigint_during_fit_track_writes_the_last_iterate(tmp_path, survey):
    edges, cloud = survey
    out = tmp_path / "dar.yaml"
    args = ["fit-track", str(cloud), "--format", "cloud", "--boundaries", str(edges), "--step", "6", "--out", str(out)]
    run = Run(args, ready="   2  ")  # IPOPT's iteration 2 of the first stage
    run.signal_when_ready(signal.SIGINT)
    err = run.proc.stderr.read()
    assert run.proc.returncode == 130, err
    assert "Traceback" not in err and "incomplete" in err
    assert "Stopping optimization at current point as requested by user" in "".join(run.lines)
    rep = json.loads(out.with_name("dar_fit_report.json").read_text())
    assert rep["incomplete"] is True and rep["ipopt"]["status"] == "interrupted" and not rep["ipopt"]["success"]
    assert rep["track"] == "dar.yaml" and 2 <= rep["ipopt"]["iterations"] < 20
    assert any("INCOMPLETE" in w for w in rep["warnings"])
    text = out.read_text()
    assert "# INCOMPLETE" in text
    track = load_track(out)  # the last iterate is a valid, closed track file
    assert yamlio.load(out)["generator"]["incomplete"] is True
    assert rep["closure"]["position_gap_m"] < 1e-2 and "curved" in track.variants
    assert abs(track.length - rep["length_m"]) < 1e-6 and abs(track.length - 2094.9) < 5.0
    assert out.with_name("dar_fit_residuals.png").stat().st_size > 1000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dar.yaml", "dar_fit_report.json", "dar_fit_residuals.png"]
