"""Shared fixtures: paths of the shipped data files."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def root() -> Path:
    return ROOT


@pytest.fixture
def car_file() -> Path:
    return ROOT / "cars" / "nascar_cup.yaml"


@pytest.fixture
def scenario_file() -> Path:
    return ROOT / "scenarios" / "darlington.yaml"


def _hypothesis_profile() -> None:
    """CI runs the property tests with a fixed seed (a red CI must be reproducible); local runs explore."""
    import os

    from hypothesis import settings

    settings.register_profile("ci", derandomize=True, print_blob=True)
    if os.environ.get("CI"):
        settings.load_profile("ci")


_hypothesis_profile()
