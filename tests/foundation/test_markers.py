"""The fast lane's module list (tests/conftest.py SOLVE_MODULES) names real modules."""

from __future__ import annotations

from tests.conftest import ROOT, SOLVE_MODULES


def test_every_solve_module_exists() -> None:
    """A renamed module must not silently drop out of the list (and so into the fast lane)."""
    missing = sorted(m for m in SOLVE_MODULES if not (ROOT / m).exists())
    assert not missing, f"SOLVE_MODULES names modules that do not exist: {missing}"


def test_solve_modules_are_marked(request) -> None:
    """Collected tests of a listed module carry the ``solve`` marker (the hook ran)."""
    session = request.session
    marked = [i for i in session.items if i.get_closest_marker("solve")]
    listed = [i for i in session.items if any(str(i.fspath).endswith(m) for m in SOLVE_MODULES)]
    assert {i.nodeid for i in marked} == {i.nodeid for i in listed}
