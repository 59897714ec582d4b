"""Rerun recordings (.rrd) of tracks, racing lines, cars and time series (issue [H]).

This is the only module of the project that imports ``rerun``. Everything it logs comes in as
plain numpy arrays, so the track surfaces, the OCP and the simulator hand over data and never
touch rerun themselves. A recording is written to a file (never a spawned viewer) under a
temporary name and renamed to its final name by :meth:`Recording.close`, so a reader never sees
half a file; open it with ``racesim view FILE`` or ``rerun FILE``.

Entity layout
-------------
======================================  =====================================================
``/``                                   view coordinates of the world frame (static)
``/track/surface``                      rr.Mesh3D, vertices coloured by camber or elevation (static)
``/track/left``, ``/track/right``       track boundaries, rr.LineStrips3D (static)
``/track/centre``                       centre line, rr.LineStrips3D (static)
``/track/legend``                       markdown text: what the colours mean (static)
``/runs/<run>/line``                    the run's racing line, rr.LineStrips3D (static)
``/runs/<run>/car``                     rr.Transform3D of the car frame, animated (send_columns)
``/runs/<run>/car/body``                body box in the car frame (static)
``/runs/<run>/car/wheels``              four wheel boxes in the car frame, order fr, fl, rr, rl (static)
``/runs/<run>/series/<name>``           rr.Scalars per sample, animated (send_columns); ``<name>`` may
                                        hold ``/``, e.g. ``loads/fr``
======================================  =====================================================

Suggested series names (units in the table; the recorder accepts any name made of letters, digits,
``_ . -`` and ``/``): ``speed`` (m/s), ``power`` (kW), ``lateral`` (m, ``n``), ``throttle``, ``brake``
(0..1), ``loads/{fr,fl,rr,rl}`` (N, signed as in the model: negative), ``forces_x/<corner>``,
``forces_y/<corner>`` (N), ``ride_height/{front,rear}`` (m), ``roll`` (deg), ``side_slip`` (deg),
``aero/{drag,downforce_front,downforce_rear}`` (N), ``delta`` (s, telemetry overlay).

Timelines
---------
``time``      rerun duration timeline; lap time in seconds (stored as nanoseconds).
``distance``  rerun *sequence* timeline in millimetres: ``round(s * 1000)`` of the centre-line
              arc length s (m). A sequence keeps the viewer from printing distances as clock
              times; divide the shown integer by :data:`DISTANCE_UNITS_PER_M` for metres.

Frames
------
The world frame is right-handed, z down by default (the paper's convention, ``world_z_down``).
The car frame follows the model's body axes: x forward, y to the right, z down, its origin on the
road surface under the centre of gravity (the point ``r(s, n)`` of the surface). Its orientation
is given per sample as a rotation matrix ``R`` (T, 3, 3) whose columns are the body x, y, z axes
in world coordinates (``v_world = R @ v_body``), as quaternions (T, 4) in rerun's ``x, y, z, w``
order, or built by :func:`body_rotation` from the road's outward normal and the heading.

Symbols
-------
==========  ====  =========================================
t           s     lap time of a sample
s           m     centre-line distance of a sample
a, b        m     CoG to front / rear axle (Table A2)
w_f, w_r    m     front / rear half-track (Table A2)
r_w         m     wheel radius (drawing only)
==========  ====  =========================================
"""

from __future__ import annotations

import os
import re
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from racesim.core.errors import ConfigError
from racesim.io.atomic import usual_permissions

#: Integer steps of the ``distance`` sequence timeline per metre (millimetres).
DISTANCE_UNITS_PER_M = 1000
#: Corner order of the wheels and of per-corner series.
CORNERS = ("fr", "fl", "rr", "rl")

_NAME_RE = re.compile(r"^[A-Za-z0-9_.\-]+(/[A-Za-z0-9_.\-]+)*$")
_RUN_RE = re.compile(r"^[A-Za-z0-9_.\-]+$")
_PALETTE = np.array(
    [
        [230, 25, 75],
        [0, 130, 200],
        [60, 180, 75],
        [245, 130, 48],
        [145, 30, 180],
        [70, 240, 240],
        [240, 50, 230],
        [128, 128, 0],
    ],
    dtype=np.uint8,
)


@attrs.frozen
class CarShape:
    """Dimensions used to draw the car (m). Defaults: Table A2 axle and track, a Cup-car body."""

    a: float = 1.325  # CoG to front axle (Table A2)
    b: float = 1.465  # CoG to rear axle (Table A2)
    w_f: float = 0.778  # front half-track (Table A2)
    w_r: float = 0.783  # rear half-track (Table A2)
    body_length: float = 5.0
    body_width: float = 1.95
    body_height: float = 1.1
    body_clearance: float = 0.12  # road to the underside of the body box
    wheel_radius: float = 0.33
    wheel_width: float = 0.28

    @classmethod
    def from_chassis(cls, chassis: Any, **overrides: float) -> CarShape:
        """Axle positions and half-tracks from any object with ``a, b, w_f, w_r`` (e.g. the chassis params)."""
        base = {k: float(getattr(chassis, k)) for k in ("a", "b", "w_f", "w_r") if hasattr(chassis, k)}
        base.update(overrides)
        return cls(**base)

    def body(self) -> tuple[np.ndarray, np.ndarray]:
        """Centre (1, 3) and half size (1, 3) of the body box in the car frame (z down)."""
        centre_x = 0.5 * (self.a - self.b)
        centre_z = -(self.body_clearance + 0.5 * self.body_height)
        half = [0.5 * self.body_length, 0.5 * self.body_width, 0.5 * self.body_height]
        return np.array([[centre_x, 0.0, centre_z]]), np.array([half])

    def wheels(self) -> tuple[np.ndarray, np.ndarray]:
        """Centres (4, 3) and half sizes (4, 3) of the wheels fr, fl, rr, rl in the car frame."""
        z = -self.wheel_radius
        centres = np.array(
            [[self.a, self.w_f, z], [self.a, -self.w_f, z], [-self.b, self.w_r, z], [-self.b, -self.w_r, z]]
        )
        half = np.tile([self.wheel_radius, 0.5 * self.wheel_width, self.wheel_radius], (4, 1))
        return centres, half


# ----------------------------------------------------------------------------- array checks


def _get(obj: Any, name: str) -> Any:
    if isinstance(obj, Mapping):
        return obj.get(name)
    return getattr(obj, name, None)


def _array(
    value: Any, name: str, shape: tuple[int | None, ...], *, finite: bool = True, dtype: Any = float
) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        raise ConfigError("not a numeric array", key=name) from None
    ok = arr.ndim == len(shape) and all(want is None or got == want for got, want in zip(arr.shape, shape))
    if not ok:
        want = "(" + ", ".join("n" if d is None else str(d) for d in shape) + ")"
        raise ConfigError("wrong array shape", key=name, expected=want, found=arr.shape)
    if finite and arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise ConfigError("array holds NaN or infinity", key=name)
    return arr


def _check_name(name: str, what: str) -> str:
    """Series names may hold ``/`` (sub-entities); run and track names are one path segment."""
    nested = what == "series"
    pattern = _NAME_RE if nested else _RUN_RE
    if not isinstance(name, str) or not pattern.match(name) or name in (".", ".."):
        expected = "letters, digits, '_', '.', '-'" + (" separated by '/'" if nested else "")
        raise ConfigError(f"bad {what} name", key=what, expected=expected, found=name)
    return name


# ----------------------------------------------------------------------------- geometry and colour


def body_rotation(forward: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Rotation matrices (T, 3, 3) of the car frame (x forward, y right, z down) in world coordinates.

    ``normal`` (T, 3) is the road's outward unit normal (pointing away from the road, "up");
    ``forward`` (T, 3) is any vector along the heading (it is projected onto the road plane).
    Columns: x = forward projected and normalised, z = -normal, y = z x x (right-handed).
    """
    f = np.asarray(forward, dtype=float).reshape(-1, 3)
    n = np.asarray(normal, dtype=float).reshape(-1, 3)
    z = -n / np.linalg.norm(n, axis=1, keepdims=True)
    x = f - np.sum(f * z, axis=1, keepdims=True) * z
    norm = np.linalg.norm(x, axis=1, keepdims=True)
    if np.any(norm < 1e-12):
        raise ConfigError("heading parallel to the road normal", key="forward")
    x = x / norm
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=2)


def rotation_to_quaternion(R: np.ndarray) -> np.ndarray:
    """Quaternions (T, 4) in rerun's ``x, y, z, w`` order of rotation matrices (T, 3, 3) (Shepperd's method)."""
    R = np.asarray(R, dtype=float).reshape(-1, 3, 3)
    tr = R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2]
    diag = np.stack([R[:, 0, 0], R[:, 1, 1], R[:, 2, 2], tr], axis=1)
    pick = np.argmax(diag, axis=1)
    q = np.empty((R.shape[0], 4))
    for k in range(4):
        m = pick == k
        if not np.any(m):
            continue
        r = R[m]
        if k == 3:
            w = 0.5 * np.sqrt(1.0 + tr[m])
            q[m] = np.stack(
                [
                    (r[:, 2, 1] - r[:, 1, 2]) / (4 * w),
                    (r[:, 0, 2] - r[:, 2, 0]) / (4 * w),
                    (r[:, 1, 0] - r[:, 0, 1]) / (4 * w),
                    w,
                ],
                axis=1,
            )
        else:
            i, j, l = k, (k + 1) % 3, (k + 2) % 3
            v = 0.5 * np.sqrt(1.0 + r[:, i, i] - r[:, j, j] - r[:, l, l])
            out = np.empty((r.shape[0], 4))
            out[:, i] = v
            out[:, j] = (r[:, j, i] + r[:, i, j]) / (4 * v)
            out[:, l] = (r[:, l, i] + r[:, i, l]) / (4 * v)
            out[:, 3] = (r[:, l, j] - r[:, j, l]) / (4 * v)
            q[m] = out
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _lerp_colours(u: np.ndarray, stops: np.ndarray) -> np.ndarray:
    u = np.clip(np.nan_to_num(u, nan=0.5), 0.0, 1.0) * (len(stops) - 1)
    i = np.minimum(u.astype(int), len(stops) - 2)
    f = (u - i)[:, None]
    return np.round(stops[i] * (1 - f) + stops[i + 1] * f).astype(np.uint8)


_DIVERGING = np.array([[59, 76, 192], [221, 221, 221], [180, 4, 38]], dtype=float)  # blue - grey - red
_SEQUENTIAL = np.array([[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], dtype=float)


def surface_colours(values: np.ndarray, *, diverging: bool) -> tuple[np.ndarray, float, float]:
    """RGB (N, 3) uint8 colours of ``values`` and the (low, high) range mapped onto the colour map.

    Diverging (camber): symmetric about zero, blue negative, red positive. Sequential (elevation):
    low purple to high yellow.
    """
    v = np.asarray(values, dtype=float)
    if diverging:
        hi = float(np.max(np.abs(v))) if v.size else 0.0
        hi = hi if hi > 0 else 1.0
        lo = -hi
        stops = _DIVERGING
    else:
        lo, hi = (float(np.min(v)), float(np.max(v))) if v.size else (0.0, 1.0)
        hi = hi if hi > lo else lo + 1.0
        stops = _SEQUENTIAL
    return _lerp_colours((v - lo) / (hi - lo), stops), lo, hi


# ----------------------------------------------------------------------------- the recording


class Recording:
    """An .rrd file being written; use as a context manager or call :meth:`close`.

    >>> with Recording("out/lap.rrd") as rec:            # doctest: +SKIP
    ...     rec.log_track(surface_export)
    ...     rec.log_run("curved", t=t, s=s, position=p, rotation=R, series={"speed": v})
    """

    def __init__(
        self,
        path: str | Path,
        *,
        application_id: str = "racesim",
        recording_name: str | None = None,
        world_z_down: bool = True,
        blueprint: bool = True,
    ) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=".tmp", dir=self.path.parent)
        os.close(fd)
        self._tmp = Path(tmp)
        self._rec = rr.RecordingStream(application_id)
        self._rec.save(str(self._tmp))
        if recording_name:
            self._rec.send_recording_name(recording_name)
        self._blueprint = blueprint
        self._runs: dict[str, dict[str, Any]] = {}
        self._series_names: dict[str, list[str]] = {}
        self._closed = False
        coords = rr.ViewCoordinates.RIGHT_HAND_Z_DOWN if world_z_down else rr.ViewCoordinates.RIGHT_HAND_Z_UP
        self._rec.log("/", coords, static=True)

    # -- context manager
    def __enter__(self) -> Recording:
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    # -- helpers
    def _register(self, run: str, colour: Any = None) -> np.ndarray:
        _check_name(run, "run")
        if run not in self._runs:
            self._runs[run] = {"colour": _PALETTE[len(self._runs) % len(_PALETTE)]}
        if colour is not None:
            self._runs[run]["colour"] = np.asarray(colour, dtype=np.uint8).reshape(-1)[:4]
        return self._runs[run]["colour"]

    @staticmethod
    def _indexes(t: Any, s: Any) -> tuple[list[rr.TimeColumn], int]:
        t = _array(t, "t", (None,))
        s = _array(s, "s", (t.shape[0],))
        distance = np.round(s * DISTANCE_UNITS_PER_M).astype(np.int64)
        return [rr.TimeColumn("time", duration=t), rr.TimeColumn("distance", sequence=distance)], t.shape[0]

    # -- track
    def log_track(self, surface: Any, *, colour_by: str = "camber", name: str = "track") -> None:
        """Log a surface export (static).

        ``surface``: object or mapping with ``vertices`` (N, 3) m, ``faces`` (M, 3) vertex indices,
        optional ``normals`` (N, 3), ``camber_deg`` (N,) deg, ``elevation`` (N,) m, and polylines
        ``left``, ``right``, ``centre`` (K, 3) m. ``colour_by``: ``"camber"`` or ``"elevation"``.
        """
        _check_name(name, "track")
        if colour_by not in ("camber", "elevation"):
            raise ConfigError("unknown colouring", key="colour_by", expected="camber or elevation", found=colour_by)
        vertices = _array(_get(surface, "vertices"), "vertices", (None, 3))
        n = vertices.shape[0]
        faces = _array(_get(surface, "faces"), "faces", (None, 3), dtype=np.int64)
        if faces.size and (faces.min() < 0 or faces.max() >= n):
            raise ConfigError("face index out of range", key="faces", expected=f"0..{n - 1}", found=int(faces.max()))
        normals = _get(surface, "normals")
        normals = None if normals is None else _array(normals, "normals", (n, 3))
        key = "camber_deg" if colour_by == "camber" else "elevation"
        values = _get(surface, key)
        if values is None:
            raise ConfigError(f"surface export has no '{key}' to colour by", key=key)
        values = _array(values, key, (n,))
        colours, lo, hi = surface_colours(values, diverging=colour_by == "camber")
        self._rec.log(
            f"{name}/surface",
            rr.Mesh3D(
                vertex_positions=vertices.astype(np.float32),
                triangle_indices=faces.astype(np.uint32),
                vertex_normals=None if normals is None else normals.astype(np.float32),
                vertex_colors=colours,
            ),
            static=True,
        )
        styles = {"left": ([255, 255, 255], 0.15), "right": ([255, 255, 255], 0.15), "centre": ([255, 220, 0], 0.05)}
        for line, (colour, radius) in styles.items():
            pts = _get(surface, line)
            if pts is None:
                continue
            pts = _array(pts, line, (None, 3))
            self._rec.log(f"{name}/{line}", rr.LineStrips3D([pts], colors=[colour], radii=[radius]), static=True)
        unit = "deg" if colour_by == "camber" else "m"
        low_name, high_name = ("blue", "red") if colour_by == "camber" else ("purple", "yellow")
        legend = f"Surface coloured by **{colour_by}**: {low_name} {lo:+.2f} {unit} to {high_name} {hi:+.2f} {unit}."
        self._rec.log(f"{name}/legend", rr.TextDocument(legend, media_type=rr.MediaType.MARKDOWN), static=True)

    # -- runs
    def log_line(self, run: str, position: Any, *, colour: Any = None, radius: float = 0.12) -> None:
        """Log the racing line of ``run`` (static): ``position`` (T, 3) m in the world frame."""
        colour = self._register(run, colour)
        pts = _array(position, "position", (None, 3))
        self._rec.log(f"runs/{run}/line", rr.LineStrips3D([pts], colors=[colour], radii=[radius]), static=True)

    def log_car(
        self,
        run: str,
        *,
        t: Any,
        s: Any,
        position: Any,
        rotation: Any = None,
        quaternion: Any = None,
        normal: Any = None,
        forward: Any = None,
        shape: CarShape | None = None,
        colour: Any = None,
    ) -> None:
        """Log the car of ``run`` animated on the time and distance timelines (one send_columns call).

        ``position`` (T, 3) m: car-frame origin on the road under the CoG. Orientation: ``rotation``
        (T, 3, 3), or ``quaternion`` (T, 4) x, y, z, w, or ``normal`` (T, 3) road outward normal with
        optional ``forward`` (T, 3) heading (default: the direction of travel, from ``position``).
        """
        colour = self._register(run, colour)
        indexes, T = self._indexes(t, s)
        pos = _array(position, "position", (T, 3))
        if quaternion is not None:
            quat = _array(quaternion, "quaternion", (T, 4))
            quat = quat / np.linalg.norm(quat, axis=1, keepdims=True)
        elif rotation is not None:
            quat = rotation_to_quaternion(_array(rotation, "rotation", (T, 3, 3)))
        elif normal is not None:
            nrm = _array(normal, "normal", (T, 3))
            fwd = np.gradient(pos, axis=0) if forward is None else _array(forward, "forward", (T, 3))
            quat = rotation_to_quaternion(body_rotation(fwd, nrm))
        else:
            raise ConfigError("the car needs an orientation", key="rotation", expected="rotation, quaternion or normal")
        shape = shape or CarShape()
        base = f"runs/{run}/car"
        self._rec.send_columns(
            base,
            indexes=indexes,
            columns=rr.Transform3D.columns(translation=pos.astype(np.float32), quaternion=quat.astype(np.float32)),
        )
        centre, half = shape.body()
        body_colour = np.append(colour[:3], 200).astype(np.uint8)
        self._rec.log(
            f"{base}/body",
            rr.Boxes3D(centers=centre, half_sizes=half, colors=[body_colour], fill_mode="solid"),
            static=True,
        )
        centres, halves = shape.wheels()
        self._rec.log(
            f"{base}/wheels",
            rr.Boxes3D(
                centers=centres, half_sizes=halves, colors=[[30, 30, 30]], labels=list(CORNERS), fill_mode="solid"
            ),
            static=True,
        )

    def log_bodies(self, run: str, *, t: Any, s: Any, bodies: Mapping[str, Any], colour: Any = None) -> None:
        """Log every rigid body of a multibody ``run`` as its own animated entity ``runs/<run>/bodies/<name>``:
        ``bodies`` maps a name to ``(position (T, 3) m, rotation (T, 3, 3), half_sizes (3,) m)``, a box drawn
        in the body's frame (one send_columns call per body)."""
        colour = self._register(run, colour)
        indexes, T = self._indexes(t, s)
        for name, (position, rotation, half_sizes) in bodies.items():
            _check_name(name, "body")
            pos = _array(position, f"bodies.{name}.position", (T, 3))
            quat = rotation_to_quaternion(_array(rotation, f"bodies.{name}.rotation", (T, 3, 3)))
            base = f"runs/{run}/bodies/{name}"
            self._rec.send_columns(
                base,
                indexes=indexes,
                columns=rr.Transform3D.columns(translation=pos.astype(np.float32), quaternion=quat.astype(np.float32)),
            )
            box_colour = np.append(colour[:3], 200).astype(np.uint8) if name == "chassis" else [30, 30, 30, 255]
            self._rec.log(
                f"{base}/shape",
                rr.Boxes3D(
                    half_sizes=[np.asarray(half_sizes, dtype=np.float32)], colors=[box_colour], fill_mode="solid"
                ),
                static=True,
            )

    def log_series(self, run: str, *, t: Any, s: Any, series: Mapping[str, Any], colour: Any = None) -> None:
        """Log scalar series of ``run``: ``series`` maps a name (e.g. ``speed``, ``loads/fr``) to (T,) values.

        NaN values are kept (they show as gaps); lengths must match ``t``.
        """
        colour = self._register(run, colour)
        indexes, T = self._indexes(t, s)
        names = self._series_names.setdefault(run, [])
        for name, values in series.items():
            _check_name(name, "series")
            arr = _array(values, f"series.{name}", (T,), finite=False)
            path = f"runs/{run}/series/{name}"
            self._rec.log(path, rr.SeriesLines(colors=[colour], names=[f"{run} {name}"]), static=True)
            self._rec.send_columns(path, indexes=indexes, columns=rr.Scalars.columns(scalars=arr))
            if name not in names:
                names.append(name)

    def log_run(
        self,
        run: str,
        *,
        t: Any,
        s: Any,
        position: Any = None,
        rotation: Any = None,
        quaternion: Any = None,
        normal: Any = None,
        forward: Any = None,
        series: Mapping[str, Any] | None = None,
        shape: CarShape | None = None,
        colour: Any = None,
    ) -> None:
        """Log one run: racing line (with ``position``), car (with ``position`` and an orientation), series."""
        self._register(run, colour)
        if position is not None:
            self.log_line(run, position)
            if rotation is not None or quaternion is not None or normal is not None:
                self.log_car(
                    run, t=t, s=s, position=position, rotation=rotation, quaternion=quaternion, normal=normal,
                    forward=forward, shape=shape,
                )  # fmt: skip
        if series:
            self.log_series(run, t=t, s=s, series=series)

    def log_telemetry(self, run: str, lap: Any, delta: Any = None, *, colour: Any = None) -> None:
        """Log a measured lap as an overlay run: its speed (and lateral, throttle, brake) and the delta.

        ``lap``: a :class:`racesim.io.telemetry.MeasuredLap` (``distance``, ``time``, ``speed`` and
        optional ``lateral``, ``throttle``, ``brake`` arrays). ``delta``: a
        :class:`racesim.io.telemetry.DeltaTrace` (``s``, ``t``, ``delta``), logged as ``series/delta`` (s).
        """
        series = {"speed": lap.speed}
        for name in ("lateral", "throttle", "brake"):
            values = getattr(lap, name, None)
            if values is not None:
                series[name] = values
        self.log_series(run, t=lap.time, s=lap.distance, series=series, colour=colour)
        if delta is not None:
            self.log_series(run, t=delta.t, s=delta.s, series={"delta": delta.delta}, colour=colour)

    # -- closing
    def _send_blueprint(self) -> None:
        views: list[Any] = [rrb.Spatial3DView(origin="/", name="3D")]
        compare = []
        for name in ("speed", "delta", "lateral", "power"):
            paths = [f"/runs/{r}/series/{name}" for r, names in self._series_names.items() if name in names]
            if paths:
                compare.append(rrb.TimeSeriesView(origin="/runs", contents=paths, name=name))
        per_run = [rrb.TimeSeriesView(origin=f"/runs/{r}/series", name=r) for r in self._series_names]
        right = compare + per_run
        if right:
            views.append(rrb.Tabs(*right))
        self._rec.send_blueprint(rrb.Blueprint(rrb.Horizontal(*views, column_shares=[3, 2][: len(views)])))

    def close(self) -> Path:
        """Flush, finish the file and rename it to :attr:`path`; returns the path."""
        if self._closed:
            return self.path
        if self._blueprint:
            self._send_blueprint()
        self._rec.flush()
        self._rec.disconnect()
        self._closed = True
        usual_permissions(self._tmp)
        os.replace(self._tmp, self.path)
        return self.path

    def abort(self) -> None:
        """Stop writing and remove the temporary file (no output file appears)."""
        if self._closed:
            return
        self._closed = True
        try:
            self._rec.disconnect()
        finally:
            try:
                self._tmp.unlink()
            except OSError:
                pass


# ----------------------------------------------------------------------------- reading back


def summarize(path: str | Path) -> dict[str, dict[str, Any]]:
    """Per entity path: rows, whether static, component names and ``[min, max]`` of each timeline.

    Uses rerun's own reader (``rerun.chunk.RrdReader``); timeline ``time`` is in seconds,
    ``distance`` in metres (already divided by :data:`DISTANCE_UNITS_PER_M`).
    """
    from rerun.chunk import RrdReader

    p = Path(path)
    if not p.is_file():
        raise ConfigError("file not found", file=p)
    out: dict[str, dict[str, Any]] = {}
    for chunk in RrdReader(p).stream():
        entry = out.setdefault(
            str(chunk.entity_path), {"rows": 0, "static_rows": 0, "components": set(), "timelines": {}}
        )
        batch = chunk.to_record_batch()
        if chunk.is_static:
            entry["static_rows"] += chunk.num_rows
        else:
            entry["rows"] += chunk.num_rows
        for field in batch.schema:
            meta = field.metadata or {}
            kind = meta.get(b"rerun:kind", b"").decode()
            if kind == "data":
                entry["components"].add(field.name)
            elif kind == "index":
                col = batch.column(field.name)
                values = np.asarray(col.cast("int64").to_numpy(zero_copy_only=False), dtype=float)
                if field.name == "time":
                    values = values * 1e-9
                elif field.name == "distance":
                    values = values / DISTANCE_UNITS_PER_M
                lo, hi = float(values.min()), float(values.max())
                old = entry["timelines"].get(field.name)
                entry["timelines"][field.name] = [min(lo, old[0]), max(hi, old[1])] if old else [lo, hi]
    for entry in out.values():
        entry["components"] = sorted(entry["components"])
    return out


def mesh_vertex_count(path: str | Path, entity: str = "/track/surface") -> int:
    """Number of mesh vertices stored at ``entity`` in an .rrd file (0 when there is none)."""
    from rerun.chunk import RrdReader

    count = 0
    for chunk in RrdReader(Path(path)).stream():
        if str(chunk.entity_path) != entity:
            continue
        batch = chunk.to_record_batch()
        if "Mesh3D:vertex_positions" in batch.schema.names:
            col = batch.column("Mesh3D:vertex_positions")
            for row in col.to_pylist():
                count = max(count, len(row or []))
    return count
