"""Sweep specifications: value parsing, grid / random / Latin hypercube points, point ids, path checks."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from racesim.cli import main
from racesim.core.errors import ConfigError
from racesim.io import yamlio
from racesim.io.outdir import finish_outputs
from racesim.sweep import load_sweep, parse_set, parse_values, point_id, points
from racesim.sweep import spec as sweep_spec
from racesim.sweep.config import SWEEP_KEYS
from racesim.sweep.runner import Progress
from racesim.sweep.store import Store, read_results

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def car():
    from racesim.car import load_car

    return load_car(ROOT / "cars" / "nascar_cup.yaml")


def test_set_grid_list_and_range():
    d = parse_set("car.suspension.k_rl=40e3:80e3:5")
    assert d.values == (40e3, 50e3, 60e3, 70e3, 80e3)
    assert parse_set("suspension.k_rl=1,2.5,3").path == "car.suspension.k_rl"
    assert parse_set("suspension.k_rl=1,2.5,3").values == (1.0, 2.5, 3.0)
    r = parse_set("car.powertrain.brake_balance=0.4:0.5")
    assert r.is_range and (r.low, r.high) == (0.4, 0.5)
    m = parse_values("car.x", {"start": 0.0, "stop": 1.0, "count": 3})
    assert m.values == (0.0, 0.5, 1.0)
    for bad in ("car.x=1:2:0", "car.x=1:2:3:4", "car.x=a,b", "car.x", "car.x=1:nan:3"):
        with pytest.raises(ConfigError, match=r"car\.x"):
            parse_set(bad)


def test_grid_is_the_product_with_fixed_values_and_no_duplicates():
    dims = [parse_set("car.a=1,2,3"), parse_set("car.b=10,20"), parse_set("car.c=7")]
    pts = points(dims, "grid")
    assert len(pts) == 6
    assert {(p["car.a"], p["car.b"]) for p in pts} == {(a, b) for a in (1, 2, 3) for b in (10, 20)}
    assert all(p["car.c"] == 7.0 for p in pts)
    assert len(points([parse_set("car.a=1,1,2")], "grid")) == 2
    with pytest.raises(ConfigError, match=r"car\.a"):
        points([parse_set("car.a=1:2")], "grid")


def test_random_within_bounds_and_seeded():
    dims = [parse_set("car.a=0.4:0.5"), parse_set("car.b=-3:2")]
    pts = points(dims, "random", count=50, seed=3)
    a = np.array([p["car.a"] for p in pts])
    b = np.array([p["car.b"] for p in pts])
    assert len(pts) == 50 and a.min() >= 0.4 and a.max() < 0.5 and b.min() >= -3 and b.max() < 2
    assert pts == points(dims, "random", count=50, seed=3)
    assert pts != points(dims, "random", count=50, seed=4)
    with pytest.raises(ConfigError, match="count"):
        points(dims, "random")


def test_latin_hypercube_one_point_per_stratum():
    n = 17
    dims = [parse_set("car.a=0:1"), parse_set("car.b=100:300"), parse_set("car.c=-1:-0.5")]
    pts = points(dims, "lhs", count=n, seed=11)
    for d in dims:
        v = np.array([p[d.path] for p in pts])
        strata = np.floor((v - d.low) / (d.high - d.low) * n).astype(int)
        assert sorted(strata) == list(range(n)), d.path


def test_point_id_depends_on_values_not_order():
    assert point_id({"car.a": 1.0, "car.b": 2.0}) == point_id({"car.b": 2.0, "car.a": 1.0})
    assert point_id({"car.a": 1.0}) != point_id({"car.a": 1.0 + 1e-12})
    assert point_id({"car.a": 1}) == point_id({"car.a": 1.0})


def test_paths_are_checked_with_close_matches(car):
    sweep_spec.check_paths(car, ["car.suspension.k_rl", "car.tyres.fr.mu_x1", "car.powertrain.brake_balance"])
    with pytest.raises(ConfigError, match=r"car\.suspension\.krl.*did you mean 'car\.suspension\.k_rl'"):
        sweep_spec.check_paths(car, ["car.suspension.krl"])
    with pytest.raises(ConfigError, match="not a scalar"):
        sweep_spec.check_paths(car, ["car.aero.input_scale"])


def test_parameter_vector_matches_the_model(car):
    """The cheap vector of a changed car is the model's own vector, changed in exactly one entry."""
    from racesim.model import CarOnTrack
    from racesim.track import load_track

    nominal = sweep_spec.parameter_vector(car)
    changed_car = sweep_spec.apply(car, {"car.suspension.k_rl": 61234.5})
    changed = sweep_spec.parameter_vector(changed_car)
    surface = load_track(ROOT / "tracks" / "darlington.yaml").surface("flat", direction="forward")
    np.testing.assert_array_equal(changed, CarOnTrack(changed_car, surface).parameters)
    diff = np.flatnonzero(changed != nominal)
    assert diff.size == 1 and changed[diff[0]] == 61234.5 and nominal[diff[0]] == car.suspension.params.k_rl
    with pytest.raises(ConfigError, match="k_rl"):
        sweep_spec.apply(car, {"car.suspension.k_rl": -1.0})


def test_shipped_sweep_files_are_valid(car):
    springs = load_sweep(ROOT / "scenarios" / "darlington_springs_sweep.yaml")
    assert len(points(springs.dims, springs.method)) == 15
    lhs = load_sweep(ROOT / "scenarios" / "darlington_setup_lhs.yaml")
    assert len(points(lhs.dims, lhs.method, count=lhs.count, seed=lhs.seed)) == 24
    for cfg in (springs, lhs):
        sweep_spec.check_paths(car, [d.path for d in cfg.dims], file=cfg.file)
    assert set(SWEEP_KEYS) >= {"schema_version", "scenario", "parameters", "method", "count", "seed"}


def test_bad_sweep_file_names_the_key(tmp_path):
    path = tmp_path / "s.yaml"
    yamlio.dump(
        path,
        {
            "schema_version": 1,
            "scenario": str(ROOT / "scenarios" / "darlington.yaml"),
            "parameters": {"car.suspension.k_rl": "1:2:3"},
            "metod": "grid",
        },
    )
    with pytest.raises(ConfigError, match=r"metod.*did you mean 'method'"):
        load_sweep(path)
    yamlio.dump(path, {"schema_version": 1, "scenario": str(ROOT / "scenarios" / "darlington.yaml")})
    with pytest.raises(ConfigError, match="parameters"):
        load_sweep(path)
    for empty in ("", " , "):  # a values string with no number in it: no points, so refused
        yamlio.dump(path, {"schema_version": 1, "scenario": str(ROOT / "scenarios" / "darlington.yaml"),
                           "parameters": {"car.suspension.k_rl": empty}})  # fmt: skip
        with pytest.raises(ConfigError, match="no values") as err:
            load_sweep(path)
        assert err.value.key.endswith("car.suspension.k_rl")


def test_cli_unknown_path_exits_2_with_close_matches(capsys, tmp_path):
    code = main(
        [
            "sweep",
            str(ROOT / "scenarios" / "darlington.yaml"),
            "--set",
            "car.suspension.k_rll=1:2:3",
            "--out",
            str(tmp_path / "out"),
        ]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert "car.suspension.k_rll" in err and "'car.suspension.k_rl'" in err
    assert not (tmp_path / "out").exists()


def test_store_resumes_only_its_own_parts(tmp_path):
    store = Store(tmp_path / "out")
    plan = {"key": "k1", "model_key": "m1", "points": []}
    assert store.open(plan, force=False) == {}
    row = {"point": "abc", "car.a": 1.0, "lap_time_s": 30.0, "converged": True, "status": "ok", "iterations": 3}
    store.write_part("k1", row)
    store.write_part("other", {**row, "point": "def"})
    finish_outputs()  # each open below is a run of its own
    assert set(store.open(plan, force=False)) == {"abc"}
    finish_outputs()
    with pytest.raises(ConfigError, match="another model"):
        store.open({**plan, "model_key": "m2"}, force=False)
    assert store.open({**plan, "model_key": "m2"}, force=True) == {}
    store.write_table([row], ["car.a"])
    finish_outputs()
    back = read_results(tmp_path / "out")
    assert back[0]["point"] == "abc" and back[0]["lap_time_s"] == 30.0 and back[0]["converged"] is True


def test_progress_line_counts_and_eta():
    import io

    p = Progress(total=10, done=2, failed=1, stream=io.StringIO())
    p.t0 -= 60.0  # one minute ago
    p.update(failed=False)
    p.update(failed=True)
    line = p.line()
    assert line.startswith("sweep 4/10 done, 2 failed")
    rate = float(line.split(", ")[2].split()[0])
    assert rate == pytest.approx(2.0, rel=0.05)  # 2 solves in about a minute
    assert "ETA 3m" in line  # 6 left at 2 per minute


def test_scenario_sweep_section(tmp_path):
    from racesim.scenario import load_scenario

    path = tmp_path / "sc.yaml"
    data = {
        "schema_version": 1,
        "car": str(ROOT / "cars" / "nascar_cup.yaml"),
        "track": str(ROOT / "tracks" / "darlington.yaml"),
        "sweep": {"method": "lhs", "count": 4, "parameters": {"suspension.k_rl": "40e3:80e3"}},
    }
    yamlio.dump(path, data)
    cfg = load_sweep(path)
    assert cfg.method == "lhs" and cfg.count == 4 and cfg.dims[0].path == "car.suspension.k_rl"
    assert load_scenario(path).section("sweep").count == 4
    data["sweep"]["cuont"] = 3
    yamlio.dump(path, data)
    with pytest.raises(ConfigError, match=r"sweep\.cuont.*did you mean 'count'"):
        load_scenario(path)


def test_table_falls_back_to_csv_without_pyarrow(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # import pyarrow -> ImportError
    store = Store(tmp_path / "out")
    store.open({"key": "k", "model_key": "m", "points": []}, force=False)
    rows = [
        {
            "point": "p1",
            "car.a": 0.5,
            "lap_time_s": 29.25,
            "converged": False,
            "status": "error",
            "error": 'ConfigError: bad, "quoted"',
        }
    ]
    target = store.write_table(rows, ["car.a"])
    assert target.name == "results.csv" and not (tmp_path / "out" / "results.parquet").exists()
    back = read_results(tmp_path / "out")
    assert back[0]["point"] == "p1" and float(back[0]["lap_time_s"]) == 29.25
    assert back[0]["converged"] == "false" and back[0]["error"] == 'ConfigError: bad, "quoted"'


def test_a_point_whose_solve_raises_is_a_row_carrying_the_error(monkeypatch):
    """A point never takes the sweep down: whatever its solve raises becomes its row's ``error``
    (with a short traceback), ``converged: false`` and a NaN lap, and the next point runs."""
    import math

    from racesim.sweep import worker

    def broken(spec):
        raise RuntimeError("a stand-in for a failure in native code")

    monkeypatch.setattr(worker, "_entry", broken)
    row = worker.solve_point(None, None, {"suspension.k_rl": 50750.0}, "p7")  # type: ignore[arg-type]
    assert row["point"] == "p7" and row["suspension.k_rl"] == 50750.0
    assert row["error"] == "RuntimeError: a stand-in for a failure in native code"
    assert row["status"] == "error" and row["converged"] is False and math.isnan(row["lap_time_s"])
    assert "broken" in row["traceback"] and row["wall_s"] >= 0.0
