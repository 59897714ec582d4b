"""Survey loaders and bad-input checks (racesim.fitting.survey): each bad file is a clear ConfigError."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from racesim.errors import ConfigError
from racesim.fitting import survey
from racesim.fitting.ocp import FitOptions
from racesim.fitting.projection import initial_guess
from racesim.fitting.run import check_sufficient

R = 100.0
HEADER = "x_m,y_m,w_tr_right_m,w_tr_left_m"


def circle(n: int = 200, r: float = R) -> np.ndarray:
    t = 2 * np.pi * np.arange(n) / n
    return np.column_stack([r * np.cos(t), r * np.sin(t)])  # anticlockwise seen from above (z up)


def write_tum(
    path: Path,
    xy: np.ndarray,
    wr: float = 6.0,
    wl: float = 5.0,
    extra: str = "",
    commented: bool = True,
    rows: list[str] | None = None,
) -> Path:
    head = ("# " if commented else "") + HEADER + extra
    lines = rows if rows is not None else [f"{x:.6f},{y:.6f},{wr},{wl}" for x, y in xy]
    path.write_text(head + "\n" + "\n".join(lines) + "\n")
    return path


def test_tum_commented_header_and_frame(tmp_path):
    sv = survey.read_tum(write_tum(tmp_path / "c.csv", circle()))
    # z-up survey (x, y) -> racesim (x, -y, -z); anticlockwise from above keeps theta winding -2 pi
    assert np.allclose(sv.centre[:, 1], -circle()[:, 1])
    g = initial_guess(sv, 5.0)
    assert g.turns == -1
    # right boundary (6 m) on the outside of an anticlockwise (left-turning) circle
    assert np.allclose(np.linalg.norm(sv.right[:, :2], axis=1), R + 6.0, atol=1e-3)
    assert np.allclose(np.linalg.norm(sv.left[:, :2], axis=1), R - 5.0, atol=1e-3)
    # initial guess only: the resampled polyline's chords sit up to R (1 - cos(pi/N)) inside the circle
    assert np.allclose(g.wr, 6.0, atol=0.05) and np.allclose(g.wl, 5.0, atol=0.05)
    assert not sv.has_heights


def test_tum_banked_oval_loads_with_positive_banking_raising_the_right_edge(tmp_path):
    xy = circle()
    rows = [f"{x:.6f},{y:.6f},6.0,6.0,0.0,{math.radians(20)}" for x, y in xy]
    sv = survey.read_tum(write_tum(tmp_path / "b.csv", xy, extra=",z_m,banking_rad", rows=rows))
    up_right = -(sv.right[:, 2] - sv.centre[:, 2])  # z down
    assert np.allclose(up_right, 6.0 * math.sin(math.radians(20)), atol=1e-6)
    g = initial_guess(sv, 5.0)
    # banked up on the outside (right) of a left turn: phi < 0 (racesim.surfaces.base)
    assert np.allclose(g.phi, -math.radians(20), atol=1e-3)


@pytest.mark.parametrize(
    ("row", "match"),
    [("1.0,nan,6,5", "bad value"), ("1.0,abc,6,5", "bad value"), ("1.0,2.0,-6,5", "width must be positive")],
)
def test_bad_values(tmp_path, row, match):
    rows = [f"{x:.6f},{y:.6f},6,5" for x, y in circle()]
    rows[7] = row
    with pytest.raises(ConfigError, match=match):
        survey.read_tum(write_tum(tmp_path / "bad.csv", circle(), rows=rows))


def test_missing_and_unknown_columns(tmp_path):
    p = tmp_path / "m.csv"
    p.write_text("x_m,y_m,w_tr_right_m\n1,2,3\n")
    with pytest.raises(ConfigError, match="missing column 'w_tr_left_m'"):
        survey.read_tum(p)
    rows = [f"{x:.6f},{y:.6f},6,5,1" for x, y in circle()]
    with pytest.raises(ConfigError, match="unknown column 'speed'"):
        survey.read_tum(write_tum(tmp_path / "u.csv", circle(), extra=",speed", rows=rows))
    q = tmp_path / "e.csv"
    q.write_text("x_left,y_left,z_left,x_right,y_right\n1,2,3,4,5\n")
    with pytest.raises(ConfigError, match="missing column 'z_right'"):
        survey.read_edges3d(q)


def test_open_survey_reports_gap(tmp_path):
    xy = circle()[:150]  # three quarters of a lap: last station 2 R sin(149 pi / 200) = 143.63 m from the first
    with pytest.raises(ConfigError, match=r"does not close.*gap of 143\.63 m"):
        survey.read_tum(write_tum(tmp_path / "o.csv", xy))


def test_duplicates_are_tolerated_and_reported(tmp_path):
    xy = circle()
    xy = np.insert(xy, [10, 50, 50], xy[[10, 50, 50]], axis=0)
    xy = np.vstack([xy, xy[:1]])  # closing station repeating the first
    sv = survey.read_tum(write_tum(tmp_path / "d.csv", xy))
    assert sv.stations == 200
    assert any("3 duplicate" in w for w in sv.warnings) and any("repeats the first" in w for w in sv.warnings)


def test_self_intersecting_boundary(tmp_path):
    # a figure-of-eight centre line: its boundaries cross themselves
    t = 2 * np.pi * np.arange(400) / 400
    xy = np.column_stack([200 * np.sin(t), 100 * np.sin(2 * t)])
    with pytest.raises(ConfigError, match="intersects itself"):
        survey.read_tum(write_tum(tmp_path / "eight.csv", xy, wr=3, wl=3))


def test_swapped_and_crossing_edges(tmp_path):
    c = np.column_stack([circle(), np.zeros(200)])
    n = c[:, :2] / R
    left = np.column_stack([c[:, :2] * (1 - 5 / R), np.zeros(200)])
    right = np.column_stack([c[:, :2] + 6 * n, np.zeros(200)])
    head = "x_left,y_left,z_left,x_right,y_right,z_right\n"

    def write(lft, rgt, name):
        p = tmp_path / name
        p.write_text(head + "\n".join(",".join(f"{v:.6f}" for v in np.r_[a, b]) for a, b in zip(lft, rgt)) + "\n")
        return p

    assert survey.read_edges3d(write(left, right, "ok.csv")).stations == 200
    with pytest.raises(ConfigError, match="swapped"):
        survey.read_edges3d(write(right, left, "sw.csv"))
    bad_l, bad_r = left.copy(), right.copy()
    bad_l[20], bad_r[20] = right[20], left[20]
    with pytest.raises(ConfigError, match="station 21: the boundaries cross"):
        survey.read_edges3d(write(bad_l, bad_r, "x.csv"))


def test_too_few_points_for_the_step(tmp_path):
    with pytest.raises(ConfigError, match="too few survey stations"):
        survey.read_tum(write_tum(tmp_path / "few.csv", circle(10)))
    sv = survey.read_tum(write_tum(tmp_path / "c.csv", circle(100)))  # 6.3 m spacing
    g = initial_guess(sv, 2.0)
    with pytest.raises(ConfigError, match=r"too few survey stations for the step.*at least 3\.14 m"):
        check_sufficient(sv, g.n, FitOptions(step=2.0))
    check_sufficient(sv, initial_guess(sv, 4.0).n, FitOptions(step=4.0))


def test_cloud_needs_boundaries(tmp_path):
    p = tmp_path / "c.csv"
    p.write_text("x,y,z\n1,2,3\n")
    with pytest.raises(ConfigError, match="needs boundary"):
        survey.read_survey(p, "cloud")
    with pytest.raises(ConfigError, match="unknown survey format"):
        survey.read_survey(p, "las")
