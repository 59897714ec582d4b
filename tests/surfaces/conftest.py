"""Shared fixtures: the shipped synthetic Darlington and small analytic circuits."""

from __future__ import annotations

from pathlib import Path

import pytest

from racesim.track import load_track

ROOT = Path(__file__).resolve().parents[2]
DARLINGTON = ROOT / "tracks" / "darlington.yaml"


@pytest.fixture(scope="session")
def darlington():
    return load_track(DARLINGTON)
