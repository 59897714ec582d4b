"""The import rules of docs/architecture.md, checked on the source (every import, lazy ones included)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "racesim"

#: car components: the physics of one part of the car, written once in CasADi symbols
CAR_COMPONENTS = ("surfaces", "tyres", "aero", "suspensions", "powertrains")
#: what each layer may import of racesim (its own unit always)
ALLOWED: dict[str, set[str]] = {
    "core": {"core", "io.atomic"},
    "io": {"core", "io"},
    **{c: {"core", "io", "chassis", *CAR_COMPONENTS} for c in CAR_COMPONENTS},
    # a driver also reads the car-on-track model it drives (its linearisation, the actuator layer)
    "drivers": {"core", "io", "chassis", "model", *CAR_COMPONENTS},
    "ocp": {"core", "io"},
    # the multibody layer: bodies, joints, trees and force elements, for any mechanism (no car, no track)
    "multibody": {"core"},
}
#: the only module that imports rerun
RERUN_MODULE = "racesim.io.recording"


def module_name(path: Path) -> str:
    return ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")


def imports_of(source: str) -> list[str]:
    """Every module named by an import statement in ``source`` (``from racesim import x`` gives ``racesim.x``)."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module in ("racesim", "racesim.io", "racesim.core"):
                found += [f"{node.module}.{a.name}" for a in node.names]
            else:
                found.append(node.module)
    return found


def unit_of(module: str) -> str:
    """``racesim.io.atomic`` -> ``io.atomic`` for the io and core modules, else the first package level."""
    parts = module.split(".")[1:]
    if not parts:
        return ""
    return ".".join(parts[:2]) if parts[0] in ("io", "core") and len(parts) > 1 else parts[0]


def allowed(layer: str, target: str) -> bool:
    unit = unit_of(target)
    return any(unit == a or unit.startswith(a + ".") for a in ALLOWED[layer] | {layer})


def violations(module: str, source: str) -> list[str]:
    """The imports of ``module`` that break its layer's rule, and any rerun import outside the recording."""
    layer = module.split(".")[1] if module.count(".") else ""
    bad = []
    for target in imports_of(source):
        if target.split(".")[0] == "rerun" and module != RERUN_MODULE:
            bad.append(f"{module} imports {target} (only {RERUN_MODULE} imports rerun)")
        if target.startswith("racesim.") and layer in ALLOWED and not allowed(layer, target):
            bad.append(f"{module} imports {target} (the {layer} layer may import {sorted(ALLOWED[layer])})")
    return bad


def sources() -> list[tuple[str, str]]:
    files = sorted(PACKAGE.rglob("*.py")) + sorted((ROOT / "plugins").rglob("*.py"))
    return [(module_name(f) if f.is_relative_to(PACKAGE) else str(f.relative_to(ROOT)), f.read_text()) for f in files]


def test_every_module_keeps_its_layers_import_rule() -> None:
    bad = [line for module, text in sources() for line in violations(module, text)]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize(
    ("module", "source", "expected"),
    [
        ("racesim.tyres.fancy", "from racesim.ocp.mesh import Mesh\n", "the tyres layer"),
        ("racesim.aero.fancy", "def f():\n    import racesim.sim.simulator\n", "the aero layer"),
        ("racesim.drivers.fancy", "from racesim import lap\n", "the drivers layer"),
        ("racesim.core.fancy", "from racesim.io.yamlio import load\n", "the core layer"),
        ("racesim.ocp.fancy", "from racesim.model import CarOnTrack\n", "the ocp layer"),
        ("racesim.multibody.fancy", "from racesim.chassis import CORNERS\n", "the multibody layer"),
        ("racesim.lap.fancy", "import rerun as rr\n", "only racesim.io.recording imports rerun"),
    ],
)
def test_the_rule_checker_reports_a_forbidden_import(module: str, source: str, expected: str) -> None:
    found = violations(module, source)
    assert found and expected in found[0]


@pytest.mark.parametrize(
    ("module", "source"),
    [
        ("racesim.core.fancy", "from racesim.io.atomic import atomic_write\n"),
        ("racesim.drivers.fancy", "from racesim.model.actuator import Actuator\n"),
        ("racesim.io.recording", "import rerun as rr\n"),
        ("racesim.lap.fancy", "from racesim.ocp.mesh import Mesh\n"),
    ],
)
def test_the_rule_checker_lets_an_allowed_import_pass(module: str, source: str) -> None:
    assert violations(module, source) == []
