"""Hardening suite: each test starts with the default registry mode (the fuzz-input count is printed by
tests/conftest.py)."""

from __future__ import annotations

import pytest

from racesim.core import registry


@pytest.fixture(autouse=True)
def _module_paths_allowed():
    """Each test starts with the default registry mode (module paths allowed unless the env says no)."""
    registry.set_registry_only(None)  # type: ignore[arg-type]
    yield
    registry.set_registry_only(None)  # type: ignore[arg-type]
