"""Sweeps on a 2-worker LocalCluster, coarse mesh: results, a failing point, Ctrl-C and resume.

The nominal-value point must reproduce the nominal lap (same NLP, same parameters, warm start
from the nominal optimum); a changed spring rate must change the lap (the new parameter vector
reaches the built NLP); a negative spring rate is refused before any solve, naming the parameter.
"""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from racesim.io import yamlio
from racesim.sweep import point_id
from racesim.sweep.store import read_results

ROOT = Path(__file__).resolve().parents[2]
NOMINAL_K_RL = 50750.0  # cars/nascar_cup.yaml suspension.k_rl (N/m)
K = "car.suspension.k_rl"


def _scenario(tmp: Path) -> Path:
    path = tmp / "coarse.yaml"
    yamlio.dump(
        path,
        {
            "schema_version": 1,
            "name": "coarse sweep test",
            "car": str(ROOT / "cars" / "nascar_cup.yaml"),
            "track": str(ROOT / "tracks" / "darlington.yaml"),
            "surface": "curved",
            "solver": {"intervals": 40, "qss_step": 50.0, "max_iter": 300},
        },
    )
    return path


def _cmd(scenario: Path, out: Path, values: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "racesim.cli",
        "sweep",
        str(scenario),
        "--set",
        f"{K}={values}",
        "--out",
        str(out),
        "--workers",
        "2",
    ]


@pytest.fixture(scope="module")
def first(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("sweep")
    sc = _scenario(tmp)
    out = tmp / "out"
    proc = subprocess.run(_cmd(sc, out, "50750,55e3"), capture_output=True, text=True, timeout=400)
    return sc, out, proc


def _rows(out: Path) -> dict[float, dict]:
    return {r[K]: r for r in read_results(out)}


def test_sweep_results_table_best_and_plot(first):
    _, out, proc = first
    assert proc.returncode == 0, proc.stderr
    assert "sweep 2/2 done, 0 failed" in proc.stderr  # progress line
    nominal = json.loads((out / "nominal.json").read_text())
    assert nominal["converged"]
    rows = _rows(out)
    assert set(rows) == {NOMINAL_K_RL, 55e3}
    same = rows[NOMINAL_K_RL]
    assert same["converged"] and same["error"] == ""
    # same NLP and parameters, started at the nominal optimum: the same lap (IPOPT acceptable-level stop)
    assert abs(same["lap_time_s"] - nominal["lap_time_s"]) < 5e-4
    changed = rows[55e3]
    assert changed["converged"]
    assert 1e-5 < abs(changed["delta_lap_s"]) < 0.5  # the new k_rl reached the NLP, and moved the lap a little
    assert changed["delta_lap_s"] == pytest.approx(changed["lap_time_s"] - nominal["lap_time_s"], abs=1e-12)
    for r in rows.values():
        assert r["worker"] and r["point"] == point_id({K: r[K]})
    best = (out / "best.csv").read_text().splitlines()
    fastest = min((same, changed), key=lambda r: r["lap_time_s"])
    assert len(best) == 3 and best[1].startswith(fastest["point"])
    assert (out / "sensitivity.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((out / "state.json").read_text())["state"] == "complete"


def test_a_value_out_of_range_is_refused_before_any_solve(tmp_path):
    """A negative spring rate among the values: exit 2 naming the parameter and its range, before the
    nominal solve (it was found only after it, as one failed point)."""
    sc = _scenario(tmp_path)
    out = tmp_path / "out"
    proc = subprocess.run(_cmd(sc, out, "50750,-1000,55e3"), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert "car.suspension.k_rl" in proc.stderr and "out of the parameter's range" in proc.stderr
    assert "> 0.0 N/m" in proc.stderr and "-1000" in proc.stderr
    assert "nominal" not in proc.stdout and not (out / "nominal.json").exists()


def test_ctrl_c_keeps_finished_points_and_rerun_solves_only_the_missing(first, tmp_path):
    sc, done_out, _ = first
    out = tmp_path / "out"
    shutil.copytree(done_out, out)  # the earlier points and the nominal are there already
    old_parts = {p.name: p.read_bytes() for p in (out / "parts").glob("*.json")}
    values = "50750,55e3,50.5e3,51e3,51.5e3,52e3"
    proc = subprocess.Popen(_cmd(sc, out, values), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 200
    while len(list((out / "parts").glob("*.json"))) < 3 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.2)
    assert proc.poll() is None, "the sweep ended before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    t0 = time.monotonic()
    stdout, stderr = proc.communicate(timeout=60)
    assert time.monotonic() - t0 < 10, "Ctrl-C took too long"
    assert proc.returncode == 130, stderr
    assert "2 already done, 4 to solve" in stdout
    assert "quasi-steady" not in stdout  # the nominal was re-used from nominal.npz
    state = json.loads((out / "state.json").read_text())
    assert (
        state["state"] == "interrupted" and state["missing"] >= 1 and state["done"] == state["total"] - state["missing"]
    )
    kept = len(read_results(out))
    assert 3 <= kept < 6 and kept == state["done"]
    parts_after_interrupt = {p.name: p.read_bytes() for p in (out / "parts").glob("*.json")}
    # re-run: only the missing points are solved; finished ones are untouched
    again = subprocess.run(_cmd(sc, out, values), capture_output=True, text=True, timeout=400)
    assert again.returncode == 0, again.stderr
    assert f"{kept} already done, {6 - kept} to solve" in again.stdout
    assert f"{6 - kept} solved in this run" in again.stdout
    final = {p.name: p.read_bytes() for p in (out / "parts").glob("*.json")}
    for name, data in {**old_parts, **parts_after_interrupt}.items():
        assert final[name] == data
    rows = _rows(out)
    assert len(rows) == 6 and json.loads((out / "state.json").read_text())["state"] == "complete"
    assert all(rows[k]["converged"] for k in (50.5e3, 51e3, 51.5e3, 52e3))


def test_point_iteration_limit_gives_unconverged_rows_and_keeps_other_parts(first, tmp_path):
    sc, done_out, _ = first
    out = tmp_path / "out"
    shutil.copytree(done_out, out)
    before = {p.name for p in (out / "parts").glob("*.json")}
    proc = subprocess.run(
        [*_cmd(sc, out, "50750,55e3"), "--point-max-iter", "1"], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    assert "0 already done, 2 to solve" in proc.stdout  # other point settings: the earlier rows do not count
    rows = _rows(out)
    assert len(rows) == 2
    assert not rows[55e3]["converged"] and rows[55e3]["iterations"] == 1
    assert rows[55e3]["status"] == "Maximum_Iterations_Exceeded"
    # the nominal point starts at its own optimum: IPOPT either accepts it in its one iteration or stops there
    nominal = rows[NOMINAL_K_RL]
    assert nominal["iterations"] <= 1
    assert nominal["converged"] == (nominal["status"] == "Solve_Succeeded")
    assert {p.name for p in (out / "parts").glob("*.json")} == before  # same point ids, rewritten under the new key
    best = (out / "best.csv").read_text().splitlines()
    assert best[0] == "point,car.suspension.k_rl,lap_time_s,delta_lap_s,iterations"
    # only converged points are ranked: the nominal when IPOPT accepted it, never the other one
    assert [line.split(",")[1] for line in best[1:]] == (["50750"] if nominal["converged"] else [])


def test_chained_points_start_from_their_neighbours_and_reach_the_nominal_starts_optima(tmp_path):
    """``warm_start: nearest`` (the default): of three spring rates above the nominal, the nearest starts
    from the nominal and each other from the one before it (``warm_start`` names it); the laps agree with
    a sweep of the same points all started from the nominal (``sweep.warm_start: nominal``) to 1e-4 s. A
    point that does not converge (one iteration a point) hands nothing on: its child starts from the
    nominal."""
    sc = _scenario(tmp_path)
    laps = {}
    for mode in ("nearest", "nominal"):
        scenario = sc
        if mode == "nominal":
            data = yamlio.load(sc)
            data["sweep"] = {"warm_start": "nominal"}
            scenario = tmp_path / "nominal_starts.yaml"
            yamlio.dump(scenario, data)
        out = tmp_path / mode
        proc = subprocess.run(_cmd(scenario, out, "53e3,56e3,59e3"), capture_output=True, text=True, timeout=400)
        assert proc.returncode == 0, proc.stderr
        rows = _rows(out)
        assert all(r["converged"] for r in rows.values())
        laps[mode] = {k: r["lap_time_s"] for k, r in rows.items()}
        starts = {k: r["warm_start"] for k, r in rows.items()}
        if mode == "nearest":
            assert starts == {53e3: "nominal", 56e3: point_id({K: 53e3}), 59e3: point_id({K: 56e3})}
            assert "2 points from a solved neighbour, 1 from the nominal" in proc.stdout
        else:
            assert set(starts.values()) == {"nominal"}
    for k, lap in laps["nominal"].items():
        assert laps["nearest"][k] == pytest.approx(lap, abs=1e-4)
    # a point that does not converge hands nothing on: with one iteration a point, every one starts from the nominal
    out = tmp_path / "nearest"
    proc = subprocess.run([*_cmd(sc, out, "53e3,56e3,59e3"), "--point-max-iter", "1"], capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    rows = _rows(out)
    assert not any(r["converged"] for r in rows.values())
    assert {r["warm_start"] for r in rows.values()} == {"nominal"}
