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
