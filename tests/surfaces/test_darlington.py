"""The shipped synthetic Darlington (MODEL_NOTES §8), the track loader's errors, and the mesh export."""

from __future__ import annotations

import copy
import math
import re

import numpy as np
import pytest
from conftest import DARLINGTON

from racesim.core.errors import ConfigError
from racesim.io import yamlio
from racesim.surfaces.darlington import boundary_ranges, camber_variation
from racesim.surfaces.mesh import track_mesh
from racesim.surfaces.road import heading_turns
from racesim.track import Track, reference_laps, track_summary


def test_closure_length_direction(darlington):
    for variant in ("flat", "curved"):
        surf = darlington.surface(variant)
        assert np.linalg.norm(surf.closure_error()) < 0.01
        assert heading_turns(surf) == pytest.approx(-1.0, abs=1e-12)  # one turn, anticlockwise
    assert darlington.length == 2095.0
    surf = darlington.surface("curved")
    s = np.linspace(0, surf.length, 2000, endpoint=False)
    p = surf.position(s, 0.0 * s)
    x, y = p[:, 0], -p[:, 1]  # plotting axes, z up
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area > 0  # anticlockwise seen from above
    seg = np.linalg.norm(np.diff(np.vstack([p, p[:1]]), axis=0), axis=1)
    assert seg.sum() == pytest.approx(2095.0, abs=0.01)


def test_bankings_radii_camber(darlington):
    surf = darlington.surface("curved")
    bank = {s: float(surf.lateral_slope_deg(s, 0.0)[0]) for s in (0.0, 1062.0, 506.0, 1604.0)}
    assert bank[0.0] == pytest.approx(3.0, abs=1e-6) and bank[1062.0] == pytest.approx(2.0, abs=1e-6)
    assert bank[506.0] == pytest.approx(25.0, abs=1e-6) and bank[1604.0] == pytest.approx(23.0, abs=1e-6)
    s = np.arange(0.0, surf.length, 1.0)
    r = surf.plan_radius(s)
    first, second = s < surf.length / 2, s >= surf.length / 2
    assert r[first].min() == pytest.approx(183.0, abs=1.0)
    assert r[second].min() == pytest.approx(160.0, abs=1.0)
    assert 1250 < s[second][np.argmin(r[second])] < 1450  # Turn 3 is where it is tightest
    assert camber_variation(surf, 700.0) == pytest.approx(10.0, abs=0.01)
    assert camber_variation(surf, 1700.0) == pytest.approx(10.0, abs=0.3)
    assert abs(camber_variation(surf, 300.0)) < 1e-9  # no variable camber outside Turns 2 and 4
    assert abs(camber_variation(darlington.surface("flat"), 700.0)) < 1e-9
    # camber grows toward the outside: monotone lateral slope across Turn 2
    slope = surf.lateral_slope_deg(np.full(16, 700.0), np.linspace(-7.5, 7.5, 16))
    assert np.all(np.diff(slope) > 0)


def test_boundary_elevations_beside_paper(darlington):
    out, inn = boundary_ranges(darlington.surface("curved"))
    print(f"\nouter boundary elevation range {out:.2f} m (paper 4.49), inner {inn:.2f} m (paper 1.31)")
    # the fit splits a fixed excess of about 0.46 m between the two (see racesim.surfaces.darlington)
    assert out == pytest.approx(4.49, abs=0.25) and inn == pytest.approx(1.31, abs=0.25)
    assert out > inn


def test_summary_mentions_everything(darlington):
    text = "\n".join(f"{k}: {v}" for k, v in track_summary(darlington).items())
    for word in ("closure", "heading turns -1.0000", "183.0 m", "160.0 m", "25.00 deg", "23.00 deg", "4.49", "1.31"):
        assert word in text
    assert "curved camber variation Turn 2: 10.00 deg" in text


@pytest.fixture(scope="module")
def raw():
    return yamlio.load(DARLINGTON)


@pytest.mark.parametrize(
    "edit,key",
    [
        (lambda d: d["centre_line"]["mu"].pop(), "centre_line.mu"),
        (lambda d: d["half_width_left"].__setitem__(5, -1.0), "half_width_left[5]"),
        (lambda d: d["variants"]["curved"]["a3"].__setitem__(3, float("nan")), "variants.curved.a3[3]"),
        (
            lambda d: d["centre_line"]["theta"].__setitem__(400, d["centre_line"]["theta"][400] + 0.05),
            "centre_line.theta",
        ),
        (lambda d: d.__setitem__("lenght", 3), "lenght"),
        (lambda d: d["centre_line"]["s"].__setitem__(7, 1.0), "centre_line.s[7]"),
        (lambda d: d["variants"]["curved"].__setitem__("model", "no_such_model"), "variants.curved.model"),
        (lambda d: d["reference"].__setitem__("lap_optimal_curved_s", "fast"), "reference.lap_optimal_curved_s"),
        (lambda d: d["reference"].__setitem__("lap_best_s", 30.0), "reference.lap_best_s"),
    ],
)
def test_loader_errors(raw, edit, key):
    data = copy.deepcopy(raw)
    edit(data)
    with pytest.raises(ConfigError) as exc:
        Track(data, "darlington.yaml")
    assert exc.value.file == "darlington.yaml"
    assert exc.value.key == key


@pytest.mark.parametrize(
    "turns,match",
    [
        (-0.5, "a whole number of turns over a closed lap; expected a whole number: -1 anticlockwise, +1 clockwise"),
        (1.0, "the heading grid does not wind by 'turns'; expected -1 "),
        (0.0, "the heading grid does not wind by 'turns'; expected -1 "),
    ],
)
def test_turns_must_be_whole_and_the_grids(raw, turns, match):
    """Darlington's theta grid winds by -1 turn: any other declared winding is refused, naming the key."""
    data = copy.deepcopy(raw)
    data["centre_line"]["turns"] = turns
    with pytest.raises(ConfigError, match=re.escape(match)) as exc:
        Track(data, "darlington.yaml")
    assert exc.value.key == "centre_line.turns"


def test_turns_default_to_the_grids_winding(raw):
    data = copy.deepcopy(raw)
    del data["centre_line"]["turns"]
    surf = Track(data, "darlington.yaml").surface("flat")
    assert surf.params.turns == -1.0 and heading_turns(surf) == pytest.approx(-1.0, abs=1e-12)


def test_curvature_form_round_trip(darlington, raw):
    surf = darlington.surface("flat")
    s = np.asarray(raw["centre_line"]["s"])
    q = surf.local_data_grid(s)
    e0 = surf.centre.euler(0.0)[0]
    data = copy.deepcopy(raw)
    data["centre_line"] = {
        "s": list(s),
        "Omega_x": list(q[0]),
        "Omega_y": list(q[1]),
        "Omega_z": list(q[2]),
        "theta0": float(e0[0]),
        "mu0": float(e0[1]),
        "phi0": float(e0[2]),
    }
    track = Track(data, "omega.yaml")
    other = track.surface("flat")
    pts = np.linspace(0, surf.length, 50, endpoint=False)
    assert np.abs(other.position(pts, 5.0) - surf.position(pts, 5.0)).max() < 0.02
    assert np.abs(other.local_data_grid(pts)[:3] - surf.local_data_grid(pts)[:3]).max() < 1e-6


def test_mesh_export(darlington):
    surf = darlington.surface("curved")
    mesh = track_mesh(surf, ds=10.0, n_lat=5)
    N = len(mesh.vertices)
    assert mesh.vertices.shape == (N, 3) and mesh.normals.shape == (N, 3)
    assert mesh.faces.dtype.kind == "i" and mesh.faces.min() == 0 and mesh.faces.max() == N - 1
    assert mesh.faces.shape == (2 * (N // 5) * 4, 3)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-12)
    assert mesh.normals[:, 2].min() > math.cos(math.radians(40))  # up, never steeper than ~35 deg
    v = mesh.vertices[mesh.faces]
    face_n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    assert np.all(face_n[:, 2] > 0)  # wound anticlockwise from above
    assert mesh.camber_deg.shape == (N,) and 1.0 < mesh.camber_deg.min() and mesh.camber_deg.max() < 36.0
    np.testing.assert_array_equal(mesh.elevation, mesh.vertices[:, 2])
    for line in (mesh.left, mesh.right, mesh.centre):
        np.testing.assert_array_equal(line[0], line[-1])
    assert np.ptp(mesh.right[:, 2]) > np.ptp(mesh.left[:, 2])


def test_published_lap_times_come_from_the_track_file(raw):
    """The lap times results are set beside are the track file's ``reference:``: none, some or all four cases."""
    data = copy.deepcopy(raw)
    data["reference"] = {k: v for k, v in raw["reference"].items() if not k.startswith("lap_")}
    assert reference_laps(Track(data, "plain.yaml")) == {}
    data["reference"]["lap_optimal_flat_s"] = 41.5
    assert reference_laps(Track(data, "one.yaml")) == {"optimal_flat": 41.5}
    shipped = reference_laps(Track(copy.deepcopy(raw), "darlington.yaml"))
    assert set(shipped) == {"measured", "industrial", "optimal_flat", "optimal_curved"}
    # the paper's Table 1 orders them: industrial < optimal flat < measured < optimal curved
    assert shipped["industrial"] < shipped["optimal_flat"] < shipped["measured"] < shipped["optimal_curved"]
