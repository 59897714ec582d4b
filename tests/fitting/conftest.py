"""Fixtures of the fitting tests: the generating track and one full synthetic Darlington fit shared by the files."""

from __future__ import annotations

from pathlib import Path

import pytest

from racesim.fitting import generator, ocp, survey
from racesim.fitting.run import fit_survey
from racesim.track import load_track

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def truth():
    """The generating track: ``tracks/darlington.yaml``, curved variant."""
    return load_track(ROOT / "tracks" / "darlington.yaml").surface("curved")


@pytest.fixture(scope="session")
def darlington_fit(truth, tmp_path_factory):
    """The issue's survey (``SurveySpec()``: 1 m boundaries, 2 cm noise, 1 % 1 m outliers) fitted at a 2 m step
    with the default options (about 25 s): ``(survey, report, track path)``."""
    tmp = tmp_path_factory.mktemp("darlington_fit")
    e, c = generator.write(generator.sample(truth, generator.SurveySpec()), tmp, "dar")
    sv = survey.read_cloud(c, e)
    rep = fit_survey(sv, ocp.FitOptions(step=2.0), tmp / "dar.yaml", log=lambda s: None)
    return sv, rep, tmp / "dar.yaml"
