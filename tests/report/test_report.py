"""``racesim report``, the telemetry overlay and ``racesim simulate --rrd`` on real (coarse) results."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from racesim.cli import main
from racesim.io.telemetry import load_lap_csv
from racesim.lap.options import SolverOptions
from racesim.lap.solve import solve_scenario
from racesim.report.discover import find_results, load_folder
from racesim.report.overlay import comparisons
from racesim.report.pages import image_size
from racesim.report.synthetic import write_synthetic_lap
from racesim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).parent / "data"
SOLVE_PAGES = [
    "fig06_speed_power.png",
    "fig07_racing_line.png",
    "fig08_tyre_forces.png",
    "fig09_ride_heights.png",
    "fig10_sideslip_roll.png",
    "fig11_aero_forces.png",
    "figA3_aero_coefficients.png",
]
SIM_PAGES = ["sim_speed_events.png", "sim_lateral_events.png"]


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """A coarse (not converged) curved solve and a replay simulation of it with a recording, side by side."""
    base = tmp_path_factory.mktemp("report")
    results = base / "results"
    solve = results / "solve"
    solve.mkdir(parents=True)
    sc = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    opts = SolverOptions(intervals=8, max_iter=20, qss_step=25.0, output_step=5.0)
    res = solve_scenario(sc, "curved", solve, opts=opts, progress=lambda line: None)
    tel = write_synthetic_lap(load_folder(solve), base / "telemetry.csv", slower=0.01, seed=1)
    n0 = float(res.table["n"][0])
    scenario = base / "sim.yaml"
    scenario.write_text(
        f"schema_version: 1\nname: coarse\ncar: {ROOT / 'cars' / 'nascar_cup.yaml'}\n"
        f"track: {ROOT / 'tracks' / 'darlington.yaml'}\nsurface: curved\n"
        "simulation: {max_time: 2.0, jit: false, step: 0.01, output_interval: 0.05, start_speed: "
        f"{float(res.table['u'][0]):.3f}, start_n: {n0:.3f}}}\n"
    )
    rrd = base / "sim.rrd"
    argv = ["simulate", str(scenario), "--driver", "replay", "--reference", str(solve / "solution.csv")]
    code = main([*argv, "--out", str(results / "sim"), "--rrd", str(rrd), "--telemetry", str(tel)])
    assert code in (0, 130)
    return {"base": base, "results": results, "solve": solve, "lap": res.summary["lap_time_s"], "tel": tel, "rrd": rrd}


def _check_png(path: Path) -> None:
    assert path.is_file(), path
    assert path.stat().st_size > 20_000, path  # a drawn figure, not an empty canvas
    w, h = image_size(path)
    assert w >= 800 and h >= 400, (path, w, h)


def test_report_solve_simulation_and_telemetry(work, capsys):
    out = work["base"] / "rep"
    assert main(["report", str(work["results"]), "--telemetry", str(work["tel"]), "--out", str(out)]) == 0
    for name in [*SOLVE_PAGES, *SIM_PAGES, "telemetry_overlay.png"]:
        _check_png(out / name)
    _check_png(out / "simulation" / "fig08_tyre_forces.png")  # the reused figures, from the trajectory columns
    w, h = image_size(out / "index.png")
    assert w >= 1000 and h >= 1000
    md = (out / "index.md").read_text()
    html = (out / "index.html").read_text()
    for name in [*SOLVE_PAGES, *SIM_PAGES, "telemetry_overlay.png"]:
        assert f"({name})" in md and f"src='{name}'" in html
    lap = work["lap"]
    assert f"| Optimal - laterally curved | 30.63 | {lap:.2f} |" in md
    assert "| Measured | 30.60 | " in md and "| Industrial simulation | 29.78 | - |" in md
    data = json.loads((out / "report.json").read_text())
    rows = {r["case"]: r for r in data["lap_times"]}
    assert rows["Optimal - laterally curved"]["report_s"] == pytest.approx(lap, rel=1e-12)
    t = load_folder(work["solve"]).table["t"]
    assert rows["Measured"]["report_s"] == pytest.approx(1.01 * (t[-1] - t[0]), rel=1e-6)
    assert f"{lap:.3f} s (paper 30.63 s)" in capsys.readouterr().out


def test_synthetic_lap_delta_is_one_percent_of_reference_time(work):
    """The synthetic lap is the reference slowed by 1 %: its delta is 0.01 t_ref(s) at every distance."""
    results = find_results(work["results"])
    ref = results.reference()
    assert ref.kind == "solve"
    lap = load_lap_csv(work["tel"])
    t_end = ref.table["t"][-1] - ref.table["t"][0]  # the table's last row may stop short of the finish line
    assert lap.lap_time == pytest.approx(1.01 * t_end, rel=1e-8)
    (c,) = comparisons(ref, [], lap)
    t_ref = np.interp(c.delta.s, ref.table["s"], ref.table["t"])
    np.testing.assert_allclose(c.delta.delta, 0.01 * t_ref, atol=2e-6)
    assert c.delta.delta[-1] == pytest.approx(0.01 * t_end, abs=2e-6)
    # speeds are the reference's / 1.01 plus 0.2 m/s noise
    dv = lap.speed - np.interp(lap.distance, ref.table["s"], ref.speed()) / 1.01
    assert 0.1 < np.std(dv) < 0.3 and abs(np.mean(dv)) < 0.05


def test_shipped_synthetic_csv_is_labelled_and_overlays(work):
    path = DATA / "synthetic_darlington_lap.csv"
    assert path.read_text().startswith("# SYNTHETIC telemetry, not measured data")
    lap = load_lap_csv(path)
    assert 28.0 < lap.lap_time < 29.0 and lap.lateral is not None
    (c,) = comparisons(find_results(work["solve"]).reference(), [], lap)
    assert c.delta.s[-1] > 2000.0


def test_simulate_rrd_holds_solution_simulation_and_telemetry(work):
    from racesim.io.recording import summarize

    summ = summarize(work["rrd"])
    rows = len(load_folder(work["results"] / "sim").table["s"])
    assert summ["/runs/simulation/car"]["rows"] == rows
    assert summ["/runs/solution/car"]["rows"] == len(load_folder(work["solve"]).table["s"])
    assert summ["/runs/measured/series/delta"]["rows"] > 100
    assert "/track/surface" in summ


def test_simulation_only_report(work):
    out = work["base"] / "rep_sim"
    assert main(["report", str(work["results"] / "sim"), "--out", str(out)]) == 0
    for name in [*SIM_PAGES, "fig08_tyre_forces.png", "fig10_sideslip_roll.png"]:
        _check_png(out / name)
    assert not (out / "fig09_ride_heights.png").exists()  # the trajectory has no ride heights
    summary = load_folder(work["results"] / "sim").summary
    md = (out / "index.md").read_text()
    assert "Simulation - simulation" in md and "sim_speed_events.png" in md
    assert f"stop {summary['stop_reason']}" in md


@pytest.mark.parametrize("case", ["missing", "empty", "bad_telemetry", "telemetry_folder"])
def test_bad_input_exits_2_with_one_line(work, tmp_path, capsys, case):
    bad = tmp_path / "bad.csv"
    bad.write_text("distance_m,speed_mps\n0,80\n10,abc\n")
    argv = {
        "missing": ["report", str(tmp_path / "nope")],
        "empty": ["report", str(tmp_path)],
        "bad_telemetry": ["report", str(work["solve"]), "--telemetry", str(bad), "--out", str(tmp_path / "r")],
        "telemetry_folder": ["report", str(work["solve"]), "--telemetry", str(tmp_path), "--out", str(tmp_path / "r")],
    }[case]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("racesim: error:")
    assert not (tmp_path / "r").exists()  # nothing written on bad input
    if case == "bad_telemetry":
        assert "row 3" in err and "speed_mps" in err
