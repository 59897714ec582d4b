"""Hardening suite: prints how many fuzz inputs were tried (none escaped, or a test failed)."""

from __future__ import annotations

import pytest

from racesim import registry
from tests.hardening.fuzzcount import TRIED


@pytest.fixture(autouse=True)
def _module_paths_allowed():
    """Each test starts with the default registry mode (module paths allowed unless the env says no)."""
    registry.set_registry_only(None)  # type: ignore[arg-type]
    yield
    registry.set_registry_only(None)  # type: ignore[arg-type]


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if not TRIED:
        return
    total = sum(TRIED.values())
    parts = ", ".join(f"{k} {v}" for k, v in sorted(TRIED.items()))
    verdict = "none escaped" if exitstatus == 0 else "SOME TESTS FAILED"
    terminalreporter.write_line(f"racesim hardening: {total} fuzz inputs tried ({parts}); {verdict}")
