"""The committed references (docs/yaml_reference.md, docs/cli_reference.md) match the code."""

from __future__ import annotations

import difflib
from pathlib import Path

import pytest

from racesim import docgen
from racesim.core import registry

DOCS = Path(__file__).resolve().parents[2] / "docs"


@pytest.fixture(autouse=True)
def _fresh_registry():
    registry.clear_cache()
    yield
    registry.clear_cache()


def _assert_current(name: str, text: str) -> None:
    path = DOCS / name
    committed = path.read_text(encoding="utf-8") if path.is_file() else ""
    if committed == text:
        return
    diff = "".join(
        list(
            difflib.unified_diff(
                committed.splitlines(True), text.splitlines(True), f"docs/{name} (committed)", "generated"
            )
        )[:60]
    )
    pytest.fail(
        f"docs/{name} is out of date with the code: run `racesim docs` (or `.venv/bin/racesim docs`) "
        f"and commit the result.\n{diff}",
        pytrace=False,
    )


def test_yaml_reference_is_current():
    _assert_current(docgen.YAML_REFERENCE, docgen.yaml_reference())


def test_cli_reference_is_current():
    _assert_current(docgen.CLI_REFERENCE, docgen.cli_reference())
