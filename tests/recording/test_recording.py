"""Round trip of racesim.io.recording through rerun's own reader (rerun.chunk.RrdReader)."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest
from recording_synth import banked_ring, ring_lap
from rerun.chunk import RrdReader

from racesim.core.errors import ConfigError
from racesim.io import recording
from racesim.io.recording import CORNERS, DISTANCE_UNITS_PER_M, Recording, body_rotation, rotation_to_quaternion
from racesim.io.telemetry import delta_trace, lap_from_arrays


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of unit quaternions x, y, z, w (independent of the code under test)."""
    x, y, z, w = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1),
        ],
        axis=1,
    )


def series_for(lap: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    T = lap["t"].shape[0]
    out = {"speed": lap["speed"], "lateral": lap["lateral"], "power": np.linspace(0, 500, T)}
    for c in CORNERS:
        out[f"loads/{c}"] = -4000 + 100 * np.sin(lap["s"] / 50)
    return out


def column(path, entity: str, name: str) -> list:
    rows = []
    for chunk in RrdReader(path).stream():
        if str(chunk.entity_path) == entity and not chunk.is_static:
            batch = chunk.to_record_batch()
            if name in batch.schema.names:
                rows += batch.column(name).to_pylist()
    return rows


@pytest.fixture
def lap_file(tmp_path):
    ring = banked_ring()
    flat = ring_lap(0.0, 50.0)
    curved = ring_lap(3.0, 52.0)
    path = tmp_path / "lap.rrd"
    with Recording(path) as rec:
        assert not path.exists()  # written under a temporary name until closed
        rec.log_track(ring)
        rec.log_run("flat", t=flat["t"], s=flat["s"], position=flat["position"], normal=flat["normal"],
                    forward=flat["forward"], series=series_for(flat))  # fmt: skip
        R = body_rotation(curved["forward"], curved["normal"])
        rec.log_run("curved", t=curved["t"], s=curved["s"], position=curved["position"], rotation=R,
                    series=series_for(curved))  # fmt: skip
        s = np.linspace(0.0, 2 * np.pi * 150.0, 500)
        measured = lap_from_arrays(np.full_like(s, 0.99 * 52.0), distance=s, lateral=np.full_like(s, 3.0))
        rec.log_telemetry("measured", measured, delta_trace(measured, s_ref=curved["s"], t_ref=curved["t"]))
    return path, ring, flat, curved


def test_entities_rows_and_timelines(lap_file):
    path, ring, flat, curved = lap_file
    assert sorted(p.name for p in path.parent.iterdir()) == ["lap.rrd"]  # no temporary left behind
    summary = recording.summarize(path)
    for entity in ("/track/surface", "/track/left", "/track/right", "/track/centre", "/track/legend"):
        assert summary[entity]["static_rows"] == 1 and summary[entity]["rows"] == 0
    assert recording.mesh_vertex_count(path) == ring["vertices"].shape[0] == 290 * 6
    for run, lap in (("flat", flat), ("curved", curved)):
        T = lap["t"].shape[0]
        car = summary[f"/runs/{run}/car"]
        assert car["rows"] == T
        assert {"Transform3D:translation", "Transform3D:quaternion"} <= set(car["components"])
        assert summary[f"/runs/{run}/car/body"]["static_rows"] == 1
        assert summary[f"/runs/{run}/car/wheels"]["static_rows"] == 1
        assert summary[f"/runs/{run}/line"]["static_rows"] == 1
        for name in series_for(lap):
            entry = summary[f"/runs/{run}/series/{name}"]
            assert entry["rows"] == T, name
            t0, t1 = entry["timelines"]["time"]
            s0, s1 = entry["timelines"]["distance"]
            assert t0 == pytest.approx(0.0, abs=1e-9) and t1 == pytest.approx(lap["t"][-1], abs=1e-9)
            assert s0 == 0.0 and s1 == pytest.approx(2 * np.pi * 150.0, abs=0.5 / DISTANCE_UNITS_PER_M)
        assert car["timelines"]["time"][1] == pytest.approx(lap["t"][-1], abs=1e-9)


def test_mesh_and_pose_values_round_trip(lap_file):
    path, ring, flat, curved = lap_file
    verts = column(path, "/track/surface", "Mesh3D:vertex_positions")
    assert verts == []  # the mesh is static, not on a timeline
    for chunk in RrdReader(path).stream():
        if str(chunk.entity_path) == "/track/surface":
            stored = np.array(chunk.to_record_batch().column("Mesh3D:vertex_positions").to_pylist()[0])
    np.testing.assert_allclose(stored, ring["vertices"], atol=1e-4)
    trans = np.array([r[0] for r in column(path, "/runs/curved/car", "Transform3D:translation")])
    np.testing.assert_allclose(trans, curved["position"], atol=1e-4 * 150)
    quat = np.array([r[0] for r in column(path, "/runs/flat/car", "Transform3D:quaternion")], dtype=float)
    R = quat_to_matrix(quat / np.linalg.norm(quat, axis=1, keepdims=True))
    np.testing.assert_allclose(R[:, :, 2], -flat["normal"], atol=1e-5)  # body z (down) is minus the road normal
    np.testing.assert_allclose(R[:, :, 0], flat["forward"], atol=1e-5)  # the ring's heading lies in the road plane


def test_rerun_cli_verifies_file(lap_file):
    exe = shutil.which("rerun") or str(__import__("pathlib").Path(__import__("sys").executable).parent / "rerun")
    if not __import__("os").path.exists(exe):
        pytest.skip("no rerun executable")
    res = subprocess.run([exe, "rrd", "verify", str(lap_file[0])], capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr


def test_quaternion_matches_rotation_on_every_branch():
    rng = np.random.default_rng(3)
    q = rng.normal(size=(400, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    # rotations of 180 deg about each axis force the x, y and z branches of Shepperd's method
    q = np.vstack([q, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]])
    R = quat_to_matrix(q)
    back = rotation_to_quaternion(R)
    np.testing.assert_allclose(quat_to_matrix(back), R, atol=1e-12)
    assert np.all(np.abs(np.abs(np.sum(back * q, axis=1)) - 1) < 1e-12)  # same rotation up to sign


def test_body_rotation_is_proper_and_road_aligned():
    theta = np.linspace(0, 6, 50)
    normal = np.stack([0.2 * np.cos(theta), 0.2 * np.sin(theta), -np.ones_like(theta)], axis=1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    forward = np.stack([-np.sin(theta), np.cos(theta), 0.3 * np.ones_like(theta)], axis=1)
    R = body_rotation(forward, normal)
    np.testing.assert_allclose(np.einsum("tji,tjk->tik", R, R), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    np.testing.assert_allclose(R[:, :, 2], -normal, atol=1e-12)
    # x lies in the plane spanned by forward and the normal, on the forward side
    assert np.all(np.einsum("ti,ti->t", np.cross(forward, normal), R[:, :, 0]) ** 2 < 1e-20)
    assert np.all(np.einsum("ti,ti->t", forward, R[:, :, 0]) > 0)


def test_camber_colours_diverge_about_zero():
    colours, lo, hi = recording.surface_colours(np.array([-5.0, 0.0, 2.5, 5.0]), diverging=True)
    assert (lo, hi) == (-5.0, 5.0)
    assert colours[0, 2] > colours[0, 0]  # negative camber blue
    assert colours[3, 0] > colours[3, 2]  # positive camber red
    assert colours[1, 0] == colours[1, 1] == colours[1, 2]  # zero grey
    assert colours[3, 0] < colours[2, 0] or colours[3, 1] < colours[2, 1]  # 2.5 deg is between grey and red


def test_error_in_block_leaves_no_file(tmp_path):
    path = tmp_path / "x.rrd"
    with pytest.raises(RuntimeError), Recording(path) as rec:
        rec.log_track(banked_ring())
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "change, key",
    [
        (lambda r: r.update(faces=r["faces"] + 1), "faces"),
        (lambda r: r.update(normals=r["normals"][:-1]), "normals"),
        (lambda r: r.__setitem__("camber_deg", np.full(r["camber_deg"].shape, np.nan)), "camber_deg"),
        (lambda r: r.pop("camber_deg"), "camber_deg"),
    ],
)
def test_bad_surface_refused(tmp_path, change, key):
    ring = banked_ring()
    change(ring)
    rec = Recording(tmp_path / "bad.rrd")
    with pytest.raises(ConfigError) as info:
        rec.log_track(ring)
    rec.abort()
    assert info.value.key == key
    assert list(tmp_path.iterdir()) == []


def test_bad_run_inputs_refused(tmp_path):
    lap = ring_lap(0.0, 50.0)
    with Recording(tmp_path / "r.rrd", blueprint=False) as rec:
        with pytest.raises(ConfigError, match=r"series\.speed"):
            rec.log_series("a", t=lap["t"], s=lap["s"], series={"speed": lap["speed"][:-1]})
        with pytest.raises(ConfigError, match="bad run name"):
            rec.log_series("a b", t=lap["t"], s=lap["s"], series={"speed": lap["speed"]})
        with pytest.raises(ConfigError, match="bad run name"):
            rec.log_line("flat/ocp", lap["position"])
        with pytest.raises(ConfigError, match="bad series name"):
            rec.log_series("a", t=lap["t"], s=lap["s"], series={"loads//fr": lap["speed"]})
        with pytest.raises(ConfigError, match="orientation"):
            rec.log_car("a", t=lap["t"], s=lap["s"], position=lap["position"])
        with pytest.raises(ConfigError, match="NaN"):
            rec.log_car("a", t=lap["t"] * np.nan, s=lap["s"], position=lap["position"], normal=lap["normal"])


def test_telemetry_overlay_run(lap_file):
    path, _, _, curved = lap_file
    summary = recording.summarize(path)
    lap = 2 * np.pi * 150.0
    for name in ("speed", "lateral", "delta"):
        entry = summary[f"/runs/measured/series/{name}"]
        assert entry["rows"] == 500
        assert entry["timelines"]["distance"] == [0.0, pytest.approx(lap, abs=1e-3)]
        assert entry["timelines"]["time"][1] == pytest.approx(lap / (0.99 * 52.0), rel=1e-9)
    assert "/runs/measured/car" not in summary  # no pose in a speed-only telemetry file
    delta = np.array(column(path, "/runs/measured/series/delta", "Scalars:scalars"), dtype=float).ravel()
    assert delta[-1] == pytest.approx(curved["t"][-1] * (1 / 0.99 - 1), rel=1e-9)
