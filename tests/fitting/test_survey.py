"""Survey loaders and bad-input checks (racesim.fitting.survey): each bad file is a clear ConfigError."""

from __future__ import annotations

import math
import re
from pathlib import Path

import attrs
import numpy as np
import pytest

from racesim.core.errors import ConfigError
from racesim.fitting import survey
from racesim.fitting.crossings import Crossing, check_winding
from racesim.fitting.ocp import FitOptions
from racesim.fitting.projection import initial_guess
from racesim.fitting.run import check_sufficient, default_step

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


def banked_circle(tmp_path: Path, banking_deg: float, w: float = 6.0, name: str = "b.csv") -> Path:
    """The anticlockwise circle with plan-view widths ``w`` and a constant ``banking_rad`` column."""
    rows = [f"{x:.6f},{y:.6f},{w},{w},0.0,{math.radians(banking_deg)}" for x, y in circle()]
    return write_tum(tmp_path / name, circle(), extra=",z_m,banking_rad", rows=rows)


def test_tum_banking_follows_tum_negative_raises_the_right_edge_and_widths_are_plan_view(tmp_path):
    """TUM's banking_rad is the road frame's roll in ISO axes (y left, z up): positive raises the LEFT edge,
    so an anticlockwise oval banked up on the outside (right) has negative values; widths are plan view."""
    sv = survey.read_tum(banked_circle(tmp_path, -20.0))
    beta = math.radians(20)
    up_right = -(sv.right[:, 2] - sv.centre[:, 2])  # z down
    up_left = -(sv.left[:, 2] - sv.centre[:, 2])
    assert np.allclose(up_right, 6.0 * math.tan(beta), atol=1e-6) and np.allclose(up_left, -6.0 * math.tan(beta))
    # plan view: the boundaries' plan radii are R -+ w whatever the banking
    assert np.allclose(np.linalg.norm(sv.right[:, :2], axis=1), R + 6.0, atol=1e-3)
    assert np.allclose(np.linalg.norm(sv.left[:, :2], axis=1), R - 6.0, atol=1e-3)
    assert np.allclose(np.linalg.norm(sv.right - sv.centre, axis=1), 6.0 / math.cos(beta), atol=1e-3)  # along road
    g = initial_guess(sv, 5.0)
    # banked up on the outside (right) of a left turn: phi < 0 (racesim.surfaces.base), = TUM's banking_rad
    assert np.allclose(g.phi, -beta, atol=1e-3)
    assert sv.banking_sign == "tum"


def test_banking_sign_reversed_reads_the_opposite_convention(tmp_path):
    """--banking-sign reversed: a file written with positive values raising the right edge gives the same road."""
    tum = survey.read_tum(banked_circle(tmp_path, -20.0, name="tum.csv"))
    rev = survey.read_tum(banked_circle(tmp_path, +20.0, name="rev.csv"), "reversed")
    assert np.allclose(rev.left, tum.left) and np.allclose(rev.right, tum.right)
    assert rev.banking_sign == "reversed"
    assert survey.read_tum(write_tum(tmp_path / "plain.csv", circle())).banking_sign is None
    with pytest.raises(ConfigError, match="unknown banking sign"):
        survey.read_tum(tmp_path / "tum.csv", "left")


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


def gerono(b: float, a: float = 200.0, n: int = 400) -> np.ndarray:
    """Stations of the lemniscate of Gerono ``(a sin t, b sin t cos t)``: crosses itself at 2 atan(b/a)."""
    t = 2 * np.pi * np.arange(n) / n
    return np.column_stack([a * np.sin(t), b * np.sin(t) * np.cos(t)])


def test_figure_of_eight_is_a_crossing_kept_for_the_fit(tmp_path):
    # crossing at the origin (station 1 and 201) at 2 atan(1) = 90 deg, half a lap apart
    sv = survey.read_tum(write_tum(tmp_path / "eight.csv", gerono(200.0), wr=3, wl=3))
    (c,) = sv.crossings
    length = sv.polyline_length()
    assert (c.s_a, c.s_b) == pytest.approx((0.0, length / 2), abs=1e-6)  # symmetric about the origin
    assert c.angle_deg == pytest.approx(90.0, abs=0.1)
    assert sv.turns == 0 and sv.reversed().turns == 0
    (r,) = sv.reversed().crossings
    assert (r.s_a, r.s_b) == pytest.approx((length / 2, length), abs=1e-6)  # s' = L - s
    assert (
        "crosses itself at s = 0 m and s = 1219 m, at 90 deg (a bridge or tunnel in a plan-view survey)"
        in c.warning(2.0)
    )  # s scaled to a fitted length (here twice the survey's 1219.4 m)


def test_shallow_crossing_far_along_the_lap_is_refused(tmp_path):
    # 2 atan(30/200) = 17 deg: two passes sharing road over W / sin(17 deg) = 20 m, not a bridge
    with pytest.raises(
        ConfigError, match=r"the centre line intersects itself \(plan view\) between stations 1 and 201"
    ) as exc:
        survey.read_tum(write_tum(tmp_path / "shallow.csv", gerono(30.0), wr=3, wl=3))
    assert "at 17 deg (a fold or bad data)" in str(exc.value)


def rounded_square(side: float, radius: float, step: float) -> np.ndarray:
    """Stations every ``step`` (m) of an anticlockwise square with corners of ``radius`` (z-up survey frame)."""
    straight = side - 2 * radius
    start, pieces = np.array([radius, 0.0]), []
    for k in range(4):
        heading = k * np.pi / 2
        d = np.array([np.cos(heading), np.sin(heading)])
        centre = start + straight * d + radius * np.array([-d[1], d[0]])
        a = heading - np.pi / 2 + np.arange(0.0, np.pi / 2, step / radius)
        pieces += [
            start + np.arange(0.0, straight, step)[:, None] * d,
            centre + radius * np.column_stack([np.cos(a), np.sin(a)]),
        ]
        start = centre + radius * np.array([np.cos(heading), np.sin(heading)])
    return np.vstack(pieces)


def test_fold_at_a_tight_corner_is_refused_naming_the_stations(tmp_path):
    """A 4 m corner with a 10 m inner half-width: the inner edge folds, its offsets crossing at 90 deg
    2 (w - R) + R pi / 2 = 18.3 m apart along the lap (crossings' module docstring), far below 10 widths."""
    w, r = 10.0, 4.0
    xy = rounded_square(200.0, r, 1.0)
    with pytest.raises(ConfigError, match=r"the left boundary intersects itself \(plan view\) between stations") as exc:
        survey.read_tum(write_tum(tmp_path / "fold.csv", xy, wr=5.0, wl=w))
    m = re.search(
        r"between stations (\d+) and (\d+).*'([\d.]+) m apart along the lap at (\d+) deg \(a fold", str(exc.value)
    )
    i, j, sep, angle = int(m[1]), int(m[2]), float(m[3]), float(m[4])
    assert sep == pytest.approx(2 * (w - r) + r * math.pi / 2, abs=1.0)  # one station spacing
    assert angle == pytest.approx(90.0, abs=5.0)
    assert min(j - i, len(xy) - (j - i)) < 25  # the stations of one corner (here the one across the start)


def test_winding_parity_must_match_the_crossings():
    c = np.column_stack([circle(), np.zeros(200)])
    assert check_winding(c, ()) == 1  # anticlockwise in the axes given
    with pytest.raises(ConfigError, match="winds by 1 turns but it crosses itself 1 times"):
        check_winding(c, (Crossing(0.0, 300.0, 90.0),))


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


def ring_boundaries(n: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """Left (inside, 5 m) and right (outside, 6 m, 0.5 m higher) boundaries of the anticlockwise circle, z up."""
    c = circle(n)
    left = np.column_stack([c * (1 - 5 / R), np.zeros(n)])
    right = np.column_stack([c * (1 + 6 / R), np.full(n, 0.5)])
    return left, right


def write_columns(path: Path, header: tuple[str, ...], data: np.ndarray, comment: str = "") -> Path:
    body = "\n".join(",".join(f"{v:.6f}" for v in row) for row in data)
    path.write_text(comment + ",".join(header) + "\n" + body + "\n")
    return path


def test_bounds3d_reads_as_the_same_road_as_edges3d(tmp_path):
    """TUM's boundary layout (right boundary first) and edges3d give identical stations, racesim axes."""
    left, right = ring_boundaries()
    b = survey.read_bounds3d(write_columns(tmp_path / "b.csv", survey.BOUNDS3D_REQUIRED, np.hstack([right, left])))
    e = survey.read_edges3d(write_columns(tmp_path / "e.csv", survey.EDGES_REQUIRED, np.hstack([left, right])))
    assert b.fmt == "bounds3d" and b.centre_is_midpoint and b.has_heights
    assert np.array_equal(b.left, e.left) and np.array_equal(b.right, e.right)
    assert np.allclose(b.right[:, 2], -0.5)  # z up 0.5 m -> racesim z down -0.5 m
    with pytest.raises(ConfigError, match="swapped"):  # columns of the two sides exchanged
        survey.read_bounds3d(write_columns(tmp_path / "s.csv", survey.BOUNDS3D_REQUIRED, np.hstack([left, right])))


def test_formats_are_told_apart_by_their_header(tmp_path):
    left, right = ring_boundaries(20)
    files = {
        "tum": write_tum(tmp_path / "t.csv", circle(20)),  # commented TUM header
        "edges3d": write_columns(tmp_path / "e.csv", survey.EDGES_REQUIRED, np.hstack([left, right])),
        "bounds3d": write_columns(
            tmp_path / "b.csv", survey.BOUNDS3D_REQUIRED, np.hstack([right, left]), comment="# from a 3D tool\n"
        ),
        "cloud": write_columns(tmp_path / "c.csv", survey.CLOUD_REQUIRED, left),
    }
    for fmt, path in files.items():
        assert survey.detect_format(path) == fmt
    assert survey.read_survey(files["bounds3d"]).fmt == "bounds3d"
    assert survey.read_survey(files["cloud"], boundaries=files["bounds3d"]).stations == 20
    # an extra column still names the layout, and its reader then refuses the column
    p = write_tum(tmp_path / "x.csv", circle(20), extra=",speed", rows=[f"{x},{y},6,5,1" for x, y in circle(20)])
    assert survey.detect_format(p) == "tum"
    with pytest.raises(ConfigError, match="unknown column 'speed'"):
        survey.read_survey(p)


def test_unknown_header_names_the_file_and_lists_the_layouts(tmp_path):
    p = tmp_path / "odd.csv"
    p.write_text("east,north,width\n1,2,3\n")
    with pytest.raises(ConfigError) as exc:
        survey.read_survey(p)
    text = str(exc.value)
    assert "odd.csv" in text and "matches no known survey layout" in text
    for fmt, cols in survey.LAYOUTS.items():
        assert f"{fmt}: {', '.join(cols)}" in text
    both = tmp_path / "both.csv"
    both.write_text(",".join(survey.TUM_REQUIRED + survey.CLOUD_REQUIRED) + "\n" + ",".join(["1"] * 7) + "\n")
    with pytest.raises(ConfigError, match="matches several layouts"):
        survey.detect_format(both)
    with pytest.raises(ConfigError, match="no header row"):
        (tmp_path / "empty.csv").write_text("# nothing\n")
        survey.detect_format(tmp_path / "empty.csv")


def test_banking_sign_needs_a_banking_column(tmp_path):
    left, right = ring_boundaries()
    p = write_columns(tmp_path / "b.csv", survey.BOUNDS3D_REQUIRED, np.hstack([right, left]))
    with pytest.raises(ConfigError, match="bounds3d format has no banking column"):
        survey.read_survey(p, banking_sign="reversed")


def test_default_step_is_the_station_spacing(tmp_path):
    """One grid node per station (here 2 pi R / 100 = 6.28 m), at least 2 m; a cloud can make it coarser."""
    sv = survey.read_tum(write_tum(tmp_path / "c.csv", circle(100)))
    h = default_step(sv)
    assert h == pytest.approx(sv.polyline_length() / 100, rel=1e-12)
    assert initial_guess(sv, h).n == 100
    check_sufficient(sv, initial_guess(sv, h).n, FitOptions(step=h))
    dense = survey.read_tum(write_tum(tmp_path / "d.csv", circle(1000)))  # 0.63 m spacing
    assert default_step(dense) == pytest.approx(dense.polyline_length() / math.floor(dense.polyline_length() / 2))
    cloud = attrs.evolve(sv, cloud=np.zeros((61, 3)))  # 61 points: 30 nodes, 2 points each
    assert initial_guess(cloud, default_step(cloud)).n == 30
    check_sufficient(cloud, 30, FitOptions(step=default_step(cloud)))
