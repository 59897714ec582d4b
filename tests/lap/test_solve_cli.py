"""``racesim solve``: outputs, a failed solve saving its last iterate, warm start, bad options."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from racesim.io import yamlio

ROOT = Path(__file__).resolve().parents[2]


def _scenario(tmp_path: Path, **solver) -> Path:
    data = {
        "schema_version": 1,
        "name": "coarse test",
        "car": str(ROOT / "cars" / "nascar_cup.yaml"),
        "track": str(ROOT / "tracks" / "darlington.yaml"),
        "surface": "curved",
        "solver": {"intervals": 40, "qss_step": 50.0, "output_step": 5.0, **solver},
    }
    path = tmp_path / "scenario.yaml"
    yamlio.dump(path, data)
    return path


def _solve(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "racesim.cli", "solve", *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def failed_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("solve")
    sc = _scenario(tmp, max_iter=3)
    out = tmp / "out"
    proc = _solve(str(sc), "--out", str(out))
    return sc, out, proc


def test_failed_solve_saves_last_iterate_and_exits_3(failed_run):
    _, out, proc = failed_run
    assert proc.returncode == 3, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] is False
    assert summary["status"] == "Maximum_Iterations_Exceeded"
    assert summary["iterations"] == 3
    assert summary["iterations"] == sum(p["iterations"] for p in summary["passes"])
    assert summary["passes"][-1]["intervals"] == summary["intervals"]
    for key in (
        "lap_time_s",
        "J",
        "intervals",
        "degree",
        "build_wall_s",
        "solve_wall_s",
        "max_constraint_violation",
        "mesh_error",
        "surface",
        "track",
        "car",
    ):
        assert key in summary
    text = (out / "solution.csv").read_text()
    assert "NOT CONVERGED" in text
    header = next(line for line in text.splitlines() if not line.startswith("#")).split(",")
    for col in ("s", "t", "u", "v", "n", "chi", "omega_z", "delta", "kappa_rr", "delta_acc", "fz_fr", "fy_rl", "fx_rr"):
        assert col in header
    for col in (
        "front_ride_height",
        "rear_ride_height",
        "roll",
        "sideslip",
        "drag",
        "downforce",
        "engine_power",
        "x",
        "y",
        "z",
    ):
        assert col in header
    assert (out / "fig06_speed_power.png").stat().st_size > 10_000
    assert (out / "fig08_tyre_forces.png").exists()


def test_progress_lines_per_iteration(failed_run):
    _, _, proc = failed_run
    iteration_lines = [line for line in proc.stdout.splitlines() if line.strip()[:3].strip().isdigit()]
    assert len(iteration_lines) >= 4  # iterations 0..3


def test_warm_start_from_earlier_solution(failed_run, tmp_path):
    sc, out, _ = failed_run
    proc = _solve(str(sc), "--out", str(tmp_path / "warm"), "--warm-start", str(out))
    assert proc.returncode == 3
    assert "warm start from" in proc.stdout
    assert "quasi-steady" not in proc.stdout


def test_existing_output_needs_force(failed_run):
    sc, out, _ = failed_run
    proc = _solve(str(sc), "--out", str(out))
    assert proc.returncode == 2 and "--force" in proc.stderr


def test_bad_solver_option_exit_2(tmp_path):
    sc = _scenario(tmp_path, intervalz=10)
    proc = _solve(str(sc), "--out", str(tmp_path / "o"))
    assert proc.returncode == 2
    assert "solver.intervalz" in proc.stderr and "did you mean 'intervals'" in proc.stderr


def test_demo_hands_refine_and_intervals_to_the_solve(tmp_path, monkeypatch):
    import argparse

    import racesim.cli as cli
    from racesim.commands import demo

    parser = cli.build_parser()
    seen: dict = {}

    class Recorder:
        def parse_args(self, argv):
            seen["argv"] = argv
            return argparse.Namespace(_run=lambda args: 0)

    monkeypatch.setattr(cli, "build_parser", lambda: Recorder())
    args = parser.parse_args(["demo", str(ROOT / "scenarios" / "darlington.yaml"), "--out", str(tmp_path / "d"),
                              "--refine", "--intervals", "20"])  # fmt: skip
    assert demo.run(args) == 0
    argv = seen["argv"]
    assert argv[:4] == ["solve", str(ROOT / "scenarios" / "darlington.yaml"), "--surface", "both"]
    assert "--refine" in argv and argv[argv.index("--intervals") + 1] == "20"
    plain = parser.parse_args(["demo", str(ROOT / "scenarios" / "darlington.yaml"), "--out", str(tmp_path / "e")])
    assert demo.run(plain) == 0 and "--refine" not in seen["argv"]


def test_demo_drives_the_multibody_car_after_the_optimal_curved_lap(tmp_path, capsys):
    """The demo's last step: the multibody car follows the curved solution; Table 1 is printed beside it."""
    import json
    import shutil

    from racesim.commands import demo

    curved = tmp_path / "solutions" / "curved"
    curved.mkdir(parents=True)
    shutil.copy(ROOT / "tests" / "sim" / "data" / "darlington_curved_refined.csv", curved / "solution.csv")
    reference = {"measured": 30.6, "industrial": 29.78, "optimal_flat": 30.48, "optimal_curved": 30.63}
    (tmp_path / "solutions" / "comparison.json").write_text(json.dumps({"curved": 29.0, "reference": reference}))
    assert demo._multibody_lap(str(ROOT / "scenarios" / "darlington.yaml"), tmp_path) == 0
    compare = json.loads((tmp_path / "solutions" / "comparison.json").read_text())
    assert compare["multibody"]["stop_reason"] == "lap" and compare["curved"] == 29.0
    printed = capsys.readouterr().out
    assert "paper: industrial multibody" in printed and "29.780 s" in printed
    assert f"{compare['multibody']['lap_time_s']:.3f} s" in printed


def test_both_surfaces_solve_the_second_from_the_first(tmp_path):
    """``--surface both``: curved cold, then flat from the curved solution, to an optimum at least as good as
    the flat lap's own cold start, in fewer iterations (40 intervals: J 29.133 in 97 against 29.141 in 157)."""
    sc = _scenario(tmp_path)
    both = _solve(str(sc), "--surface", "both", "--out", str(tmp_path / "both"))
    assert both.returncode == 0, both.stdout[-2000:]
    assert f"warm start from {tmp_path / 'both' / 'curved' / 'solution.csv'}" in both.stdout
    cold = _solve(str(sc), "--surface", "flat", "--out", str(tmp_path / "cold"))
    assert cold.returncode == 0, cold.stdout[-2000:]
    warm = json.loads((tmp_path / "both" / "flat" / "summary.json").read_text())
    alone = json.loads((tmp_path / "cold" / "summary.json").read_text())
    curved = json.loads((tmp_path / "both" / "curved" / "summary.json").read_text())
    assert curved["warm_start"] is None and alone["warm_start"] is None
    assert warm["warm_start"] == str(tmp_path / "both" / "curved" / "solution.csv")
    assert warm["converged"] and warm["J"] <= alone["J"] * (1 + 1e-6)
    assert warm["iterations"] < alone["iterations"]
