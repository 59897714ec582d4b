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


def pytest_sessionfinish(session) -> None:
    """A pytest-xdist worker hands its fuzz-input count to the controller (``workeroutput``)."""
    out = getattr(session.config, "workeroutput", None)
    if out is not None:
        from tests.hardening.fuzzcount import TRIED

        out["fuzz_tried"] = dict(TRIED)


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error) -> None:
    """The controller adds up the workers' fuzz-input counts (pytest-xdist's hook)."""
    from tests.hardening.fuzzcount import TRIED

    TRIED.update(getattr(node, "workeroutput", {}).get("fuzz_tried", {}))


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:
    """How many fuzz inputs the hardening suite tried; none escaped unless a test failed."""
    from tests.hardening.fuzzcount import TRIED

    if not TRIED:
        return
    total = sum(TRIED.values())
    parts = ", ".join(f"{k} {v}" for k, v in sorted(TRIED.items()))
    from tests.hardening.strategies import nightly_factor

    verdict = "none escaped" if exitstatus == 0 else "SOME TESTS FAILED"
    factor = nightly_factor()
    mode = f" (nightly mode: {factor}x the examples, randomised)" if factor > 1 else ""
    terminalreporter.write_line(f"racesim hardening{mode}: {total} fuzz inputs tried ({parts}); {verdict}")


#: test modules that run optimal-control solves, simulations, sweeps or whole commands that do: the
#: fast lane (``make test-fast``) leaves them out; ``make test`` (what CI runs) runs everything
SOLVE_MODULES = frozenset(
    {
        "tests/examples/test_backend_plugin.py",
        "tests/examples/test_examples.py",
        "tests/fitting/test_fitted_lap.py",
        "tests/hardening/test_interrupt_setup.py",
        "tests/hardening/test_interrupt_solve.py",
        "tests/hardening/test_interrupts.py",
        "tests/lap/test_camber_line.py",
        "tests/lap/test_corpus.py",
        "tests/lap/test_sliding.py",
        "tests/lap/test_solve_cli.py",
        "tests/model/test_multibody_car.py",
        "tests/model/test_qss.py",
        "tests/model/test_qss_cli.py",
        "tests/ocp/test_casadi_lgr.py",
        "tests/ocp/test_duals.py",
        "tests/ocp/test_refine.py",
        "tests/recording/test_view.py",
        "tests/report/test_report.py",
        "tests/sim/test_replay_optimal.py",
        "tests/sim/test_sim.py",
        "tests/sim/test_sim_run.py",
        "tests/sweep/test_sweep_run.py",
    }
)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark every test of :data:`SOLVE_MODULES` ``solve`` (``-m "not solve"`` is the fast lane)."""
    for item in items:
        if Path(item.fspath).resolve().relative_to(ROOT).as_posix() in SOLVE_MODULES:
            item.add_marker(pytest.mark.solve)
