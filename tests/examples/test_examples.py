"""Every example in small mode, as a subprocess: exit 0, its pictures written, its printed figures sane.

The examples run once per session (module fixture) into a temporary ``RACESIM_EXAMPLES_OUT``, in
two chains side by side (example 6 replays example 5's solution, so they share a chain). An
example whose dependency module does not exist yet is skipped with the reason.
"""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
CHAINS = (
    ("05_min_lap_darlington", "06_replay_in_simulator", "01_static_setup", "02_tyre_rig"),
    ("08_setup_sweep", "03_build_track", "04_fit_track", "07_custom_component"),
)
NEEDS = {"04_fit_track": ("racesim.fitting.run", "fit_survey"), "08_setup_sweep": ("racesim.sweep.runner", "run_sweep")}
PICTURES = {
    "01_static_setup": ["posture.png", "suspension_ride_heights.png"],
    "02_tyre_rig": [f"{c}_{k}.png" for c in ("fr", "fl", "rr", "rl") for k in ("curves", "ellipse")]
    + ["corners_at_6kN.png"],
    "03_build_track": ["darlington_mesh.png", "camber_map.png", "my_oval_camber.png", "my_oval.yaml"],
    "04_fit_track": ["darlington_banking.png", "darlington_fit_fit_residuals.png", "darlington_fit.yaml"],
    "05_min_lap_darlington": ["fig06_speed_power.png", "fig07_racing_line.png", "fig08_tyre_forces.png",
                              "fig09_ride_heights.png", "fig10_sideslip_roll.png", "fig11_aero_forces.png",
                              "figA3_aero_coefficients.png", "curved/solution.csv", "flat/solution.csv"],
    "06_replay_in_simulator": ["speed_trace.png", "trajectory.csv", "summary.json"],
    "07_custom_component": ["tanh_fr_curves.png", "tanh_fr_ellipse.png", "cautious_drive.png", "car_tanh.yaml"],
    "08_setup_sweep": ["sweep/sensitivity.png", "sweep/best.csv"],
}  # fmt: skip


def missing(name: str) -> str | None:
    """Why ``name`` cannot run yet (its dependency module or function does not exist), else None."""
    if name not in NEEDS:
        return None
    module, attr = NEEDS[name]
    try:
        mod = importlib.import_module(module)
    except ImportError as exc:
        return f"{module} does not exist yet ({exc})"
    return None if hasattr(mod, attr) else f"{module}.{attr} does not exist yet"


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> tuple[Path, dict[str, subprocess.CompletedProcess]]:
    out = tmp_path_factory.mktemp("examples")
    env = {**os.environ, "RACESIM_EXAMPLE_SMALL": "1", "RACESIM_EXAMPLES_OUT": str(out), "MPLBACKEND": "Agg"}

    def chain(names: tuple[str, ...]) -> dict[str, subprocess.CompletedProcess]:
        done = {}
        for name in names:
            if missing(name) is None:
                done[name] = subprocess.run([sys.executable, str(EXAMPLES / f"{name}.py")], capture_output=True,
                                            text=True, env=env, cwd=ROOT, timeout=600)  # fmt: skip
        return done

    with ThreadPoolExecutor(len(CHAINS)) as pool:
        results = {}
        for part in pool.map(chain, CHAINS):
            results.update(part)
    return out, results


@pytest.mark.parametrize("name", sorted(PICTURES))
def test_example_runs_and_writes_its_pictures(runs, name: str) -> None:
    why = missing(name)
    if why:
        pytest.skip(why)
    out, results = runs
    proc = results[name]
    assert proc.returncode == 0, proc.stderr[-3000:]
    for rel in PICTURES[name]:
        path = out / name / rel
        assert path.is_file() and path.stat().st_size > 0, f"{name} did not write {rel}"
        if rel.endswith(".png"):
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _numbers(pattern: str, text: str) -> list[tuple[str, ...]]:
    return re.findall(pattern, text, flags=re.MULTILINE)


def test_static_setup_matches_appendix_5(runs) -> None:
    """Printed X within 2e-4 and p within 3e-4 relative of the paper (the tolerances of
    tests/components/test_suspension_posture.py, plus the 1e-7 m print rounding), d within 5e-5 m,
    c = -0.00025 m (MODEL_NOTES section 5; the paper prints 0.0); (A13) holds in every load case."""
    text = runs[1]["01_static_setup"].stdout
    rows = _numbers(r"^\s+([Xpd]) \((A\d\d)\)(?: (\w\w))?, m\s+(\S+)\s+(\S+)\s+\S+$", text)
    assert len(rows) == 9
    for sym, _, _, ours, paper in rows:
        a, b = float(ours), float(paper)
        tol = {"d": 5e-5, "X": 2e-4 * abs(b) + 1e-7, "p": 3e-4 * abs(b) + 1e-7}[sym]
        assert abs(a - b) <= tol, (sym, a, b)
    (c,) = _numbers(r"^\s+c \(A38\), m\s+(\S+)\s", text)
    assert abs(float(c) + 0.00025) < 5e-6
    cases = _numbers(r"^  (garage|\+\d kN downforce|left turn.*?|8 kN.*?)\s{2,}.*\s(\S+)$", text)
    assert len(cases) == 5 and all(abs(float(c[1])) < 1e-3 for c in cases)  # (A13) in mm^2


def test_tyre_peaks_sit_on_table_a3(runs) -> None:
    """Swept peak force / load equals the load-interpolated mu within 1e-3; combined slip stays in the ellipse."""
    text = runs[1]["02_tyre_rig"].stdout
    rows = _numbers(r"^(fr|fl|rr|rl)\s+(\S+) \|\s+(\S+)\s+(\S+)\s+\S+\s+\S+ \|\s+(\S+)\s+(\S+)\s.*\|\s+(\S+)$", text)
    assert len(rows) == 12
    for _, _, px, mx, py, my, ell in rows:
        assert abs(float(px) - float(mx)) < 1e-3 and abs(float(py) - float(my)) < 1e-3
        assert float(ell) <= 1.0 + 1e-6


def test_min_lap_prints_status_and_paper_times(runs) -> None:
    text = runs[1]["05_min_lap_darlington"].stdout
    laps = _numbers(r"optimal lap (\d+\.\d+) s \(paper (\d+\.\d+) s\).*; (converged|NOT CONVERGED)", text)
    assert [p for _, p, _ in laps] == ["30.63", "30.48"]
    assert all(20.0 < float(t) < 40.0 for t, _, _ in laps)
