"""Telemetry CSV import and lap-time delta (racesim.io.telemetry)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from racesim.core.errors import ConfigError
from racesim.io import telemetry
from racesim.io.telemetry import delta_trace, lap_from_arrays, load_lap_csv, parse_lap_csv

V0, ACC, LENGTH = 20.0, 1.5, 1600.0  # m/s, m/s^2, m: constant-acceleration reference


def ref_speed(s):
    return np.sqrt(V0**2 + 2 * ACC * s)


def ref_time(s):
    return (ref_speed(s) - V0) / ACC  # exact time of the constant-acceleration lap


def write_csv(tmp_path, header, rows, name="lap.csv"):
    lines = [",".join(header)] + [",".join(str(x) for x in r) for r in rows]
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def test_uniformly_one_percent_slower_lap_from_distance_only(tmp_path):
    s = np.linspace(0.0, LENGTH, 401)
    v = 0.99 * ref_speed(s)
    path = write_csv(tmp_path, ["distance_m", "speed_mps", "throttle"], zip(s, v, np.ones_like(s)))
    lap = load_lap_csv(path)
    assert lap.derived == "time"
    # at 0.99 v(s) the lap is again constant acceleration (0.99^2 a), so dt = 2 ds/(v0+v1) is exact
    np.testing.assert_allclose(lap.time, ref_time(s) / 0.99, rtol=1e-12, atol=1e-12)
    d = delta_trace(lap, s_ref=s, t_ref=ref_time(s))
    np.testing.assert_allclose(d.delta, ref_time(s) * (1 / 0.99 - 1), atol=1e-9)
    # the same against a reference given by speed only (its time integrated the same way)
    d2 = delta_trace(lap, s_ref=s, speed_ref=ref_speed(s))
    np.testing.assert_allclose(d2.t_ref, ref_time(s), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(d2.delta, ref_time(s) * (1 / 0.99 - 1), atol=1e-9)
    assert d.delta[-1] == pytest.approx(ref_time(LENGTH) * (1 / 0.99 - 1), rel=1e-12)


def test_smooth_profile_converges_to_quadrature():
    speed = lambda x: 60.0 + 12.0 * np.sin(2 * np.pi * x / 1000.0) + 5.0 * np.cos(6 * np.pi * x / 1000.0)  # noqa: E731
    s_ref = np.linspace(0.0, 2000.0, 2001)
    t_exact = np.array([0.0] + [quad(lambda x: 1 / speed(x), 0, b, limit=200)[0] for b in s_ref[1:]])
    errors = []
    for n in (101, 201, 401):
        s = np.linspace(0.0, 2000.0, n)
        lap = lap_from_arrays(1.02 * speed(s), distance=s)  # 2 % faster everywhere
        d = delta_trace(lap, s_ref=s_ref, t_ref=t_exact)
        exact = t_exact[:: 2000 // (n - 1)] * (1 / 1.02 - 1)
        errors.append(np.max(np.abs(d.delta - exact)))
    assert errors[-1] < 6e-4  # of a 0.65 s delta over a 33 s lap
    assert errors[0] / errors[1] > 3.5 and errors[1] / errors[2] > 3.5  # second order in ds


def test_time_only_and_both_columns():
    t = np.linspace(0.0, 30.0, 301)
    lap = lap_from_arrays(np.full_like(t, 50.0), time=t)
    assert lap.derived == "distance"
    np.testing.assert_allclose(lap.distance, 50.0 * t, rtol=1e-13)
    lap2 = parse_lap_csv("time_s,distance_m,speed_mps\n0,0,10\n1,10.5,11\n2,21,10\n")
    assert lap2.derived == "" and lap2.lap_time == 2.0
    np.testing.assert_array_equal(lap2.distance, [0, 10.5, 21])


def test_delta_aligned_at_first_common_distance():
    s = np.linspace(200.0, LENGTH, 300)
    lap = lap_from_arrays(ref_speed(s), distance=s)  # same speed as the reference, starts later
    d = delta_trace(lap, s_ref=np.linspace(0, LENGTH, 2001), t_ref=ref_time(np.linspace(0, LENGTH, 2001)))
    assert d.delta[0] == 0.0
    assert np.max(np.abs(d.delta)) < 1e-4  # only the interpolation of t_ref differs
    s_out = np.linspace(0.0, 2 * LENGTH, 50)
    d_out = delta_trace(lap_from_arrays(np.full(50, 30.0), distance=s_out), s_ref=s, speed_ref=ref_speed(s))
    assert d_out.s[0] >= s[0] and d_out.s[-1] <= s[-1]
    with pytest.raises(ConfigError, match="fewer than two"):
        delta_trace(lap_from_arrays(np.full(3, 30.0), distance=[5000.0, 5001, 5002]), s_ref=s, t_ref=ref_time(s))
    with pytest.raises(ConfigError, match="times or speeds"):
        delta_trace(lap, s_ref=s)


@pytest.mark.parametrize(
    "text, where, message",
    [
        ("0,10\n1,11\n", "row 1", "header row is required"),
        ("distance_m,speed_mps\n0,10\n1,nan\n", "row 3, column speed_mps", "not a finite number"),
        ("distance_m,speed_mps\n0,10\n1,11\n2,inf\n", "row 4, column speed_mps", "not a finite number"),
        ("# comment\ndistance_m,speed_mps,lateral_m\n0,10,0\n1,11,abc\n", "row 4, column lateral_m", "'abc'"),
        ("distance_m,speed_mps\n0,10\n1,\n", "row 3, column speed_mps", "not a finite number"),
        ("distance_m,speed_kph\n0,10\n", "row 1", "unknown column"),
        ("distance_m,throttle\n0,1\n", "row 1", "missing column"),
        ("speed_mps,throttle\n10,1\n", "row 1", "distance_m or time_s"),
        ("distance_m,speed_mps,speed_mps\n0,1,1\n", "row 1", "given twice"),
        ("distance_m,speed_mps\n0,10\n1,11,3\n", "row 3", "wrong number of columns"),
        ("distance_m,speed_mps\n0,10\n5,11\n4,12\n", "row 4, column distance_m", "increase strictly"),
        ("time_s,speed_mps\n0,10\n0,11\n", "row 3, column time_s", "increase strictly"),
        ("distance_m,speed_mps\n0,10\n1,0\n", "row 3, column speed_mps", "> 0"),
        ("time_s,speed_mps\n0,10\n1,-1\n", "row 3, column speed_mps", ">= 0"),
        ("distance_m,speed_mps\n0,10\n", None, "at least two samples"),
        ("distance_m,speed_mps\n", "row 1", "no data rows"),
        ("\n# only a comment\n", None, "header row is required"),
    ],
)
def test_bad_csv_refused(tmp_path, text, where, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_lap_csv(path)
    assert info.value.file == str(path)
    assert info.value.key == where
    assert message in str(info.value)


def test_size_and_row_limits(tmp_path, monkeypatch):
    path = write_csv(tmp_path, ["distance_m", "speed_mps"], [(i, 10) for i in range(20)])
    monkeypatch.setattr(telemetry, "MAX_ROWS", 10)
    with pytest.raises(ConfigError, match="more than 10 data rows") as info:
        load_lap_csv(path)
    assert info.value.key == "row 12"  # header on line 1, the 11th data row on line 12
    monkeypatch.setattr(telemetry, "MAX_BYTES", 50)
    with pytest.raises(ConfigError, match="larger than the 50 bytes limit"):
        load_lap_csv(path)
    with pytest.raises(ConfigError, match="file not found"):
        load_lap_csv(tmp_path / "missing.csv")
    with pytest.raises(ConfigError, match="folder"):
        load_lap_csv(tmp_path)
