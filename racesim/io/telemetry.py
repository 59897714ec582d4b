"""Measured-lap telemetry: CSV import and the lap-time delta against a reference (issue [H]).

CSV format
----------
Comma-separated, UTF-8, one header row (required), then one row per sample. Lines starting with
``#`` before or after the header and blank lines are skipped. Columns (any order, each at most once):

=============  =====  =========================================================
``distance_m``  m      centre-line distance, strictly increasing   } at least one
``time_s``      s      lap time, strictly increasing               } of the two
``speed_mps``   m/s    speed, >= 0 (> 0 when only distance is given); required
``lateral_m``   m      lateral position n from the centre line (optional)
``throttle``    -      throttle (optional; fraction or percent, not range-checked)
``brake``       -      brake (optional; as throttle)
=============  =====  =========================================================

Unknown columns are refused (the error lists the known ones). Every value must be a finite
number: the first bad one gives a :class:`~racesim.core.errors.ConfigError` naming the file, its line
(``row``, 1-based line number in the file) and column. Limits: :data:`MAX_BYTES` per file and
:data:`MAX_ROWS` samples.

Integration
-----------
A missing time is integrated from speed over distance, ``dt/ds = 1/v``, a missing distance from
``ds/dt = v``. Both use the exact rule for constant acceleration between samples,
``dt_i = 2 ds_i / (v_{i-1} + v_i)`` and ``ds_i = dt_i (v_{i-1} + v_i) / 2``, so a lap whose speed
is piecewise linear in time is integrated without error.

Delta
-----
``delta(s) = [t_m(s) - t_m(s_0)] - [t_ref(s) - t_ref(s_0)]`` on the measured distances ``s``
inside the reference's distance range, ``s_0`` the first of them; with both laps starting at
``s_0`` at ``t = 0`` this is ``t_measured(s) - t_ref(s)``. Positive: the measured lap is behind.
The reference time ``t_ref(s)`` is linearly interpolated from the reference samples (or
integrated from the reference speed first when no reference time is given).

Symbols
-------
=====  ====  ======================================
s      m     centre-line distance
t      s     lap time
v      m/s   speed
n      m     lateral position from the centre line
=====  ====  ======================================
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from racesim.core.errors import ConfigError
from racesim.io.csvio import number
from racesim.io.textfile import read_text_limited, size_text

#: Largest CSV file accepted, bytes.
MAX_BYTES = 64 * 1024 * 1024
#: Most samples (data rows) accepted: more than an hour at 200 Hz.
MAX_ROWS = 1_000_000

COLUMNS = ("distance_m", "time_s", "speed_mps", "lateral_m", "throttle", "brake")
_FIELDS = {"distance_m": "distance", "time_s": "time", "speed_mps": "speed", "lateral_m": "lateral"}


@attrs.frozen(eq=False)
class MeasuredLap:
    """One measured lap; ``distance`` and ``time`` are always filled (``derived`` says which was computed)."""

    distance: np.ndarray  # m
    time: np.ndarray  # s
    speed: np.ndarray  # m/s
    lateral: np.ndarray | None = None  # m
    throttle: np.ndarray | None = None
    brake: np.ndarray | None = None
    derived: str = ""  # "time", "distance" or "" (both measured)
    file: str | None = None

    @property
    def lap_time(self) -> float:
        """Time from the first to the last sample, s."""
        return float(self.time[-1] - self.time[0])


@attrs.frozen(eq=False)
class DeltaTrace:
    """Lap-time delta on the measured distances: ``delta = t - t_ref`` aligned at ``s[0]`` (module docstring)."""

    s: np.ndarray  # m
    t: np.ndarray  # s, measured time at s
    t_ref: np.ndarray  # s, reference time at s
    delta: np.ndarray  # s


def time_from_speed(s: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Time at each distance from ``dt/ds = 1/v``, starting at 0 (exact for constant acceleration), s."""
    s = np.asarray(s, dtype=float)
    v = np.asarray(v, dtype=float)
    dt = 2.0 * np.diff(s) / (v[:-1] + v[1:])
    return np.concatenate([[0.0], np.cumsum(dt)])


def distance_from_speed(t: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Distance at each time from ``ds/dt = v``, starting at 0 (trapezoidal, exact for constant acceleration), m."""
    t = np.asarray(t, dtype=float)
    v = np.asarray(v, dtype=float)
    ds = 0.5 * np.diff(t) * (v[:-1] + v[1:])
    return np.concatenate([[0.0], np.cumsum(ds)])


def _increasing(values: np.ndarray, name: str, file: Any, rows: list[int] | None) -> None:
    bad = np.nonzero(np.diff(values) <= 0)[0]
    if bad.size:
        i = int(bad[0]) + 1
        where = f"row {rows[i]}, column {name}" if rows else f"{name}[{i}]"
        raise ConfigError(
            "values must increase strictly", file=file, key=where, expected=f"> {values[i - 1]!r}", found=values[i]
        )


def lap_from_arrays(
    speed: Any,
    *,
    distance: Any = None,
    time: Any = None,
    lateral: Any = None,
    throttle: Any = None,
    brake: Any = None,
    file: str | Path | None = None,
    _rows: list[int] | None = None,
) -> MeasuredLap:
    """Check measured arrays and fill the missing one of ``distance`` (m) or ``time`` (s) from ``speed`` (m/s)."""
    cols: dict[str, np.ndarray | None] = {}
    for name, value in {
        "speed_mps": speed,
        "distance_m": distance,
        "time_s": time,
        "lateral_m": lateral,
        "throttle": throttle,
        "brake": brake,
    }.items():
        if value is None:
            cols[name] = None
            continue
        arr = np.asarray(value, dtype=float)
        if arr.ndim != 1:
            raise ConfigError("not a 1-D array", file=file, key=name, found=arr.shape)
        bad = np.nonzero(~np.isfinite(arr))[0]
        if bad.size:
            i = int(bad[0])
            where = f"row {_rows[i]}, column {name}" if _rows else f"{name}[{i}]"
            raise ConfigError("not a finite number", file=file, key=where, found=float(arr[i]))
        cols[name] = arr
    v = cols["speed_mps"]
    if v is None:
        raise ConfigError("speed is required", file=file, key="speed_mps")
    n = v.shape[0]
    if n < 2:
        raise ConfigError("a lap needs at least two samples", file=file, found=n)
    for name, arr in cols.items():
        if arr is not None and arr.shape[0] != n:
            raise ConfigError("length differs from speed", file=file, key=name, expected=str(n), found=arr.shape[0])
    s, t = cols["distance_m"], cols["time_s"]
    if s is None and t is None:
        raise ConfigError("need a distance or a time column", file=file, expected="distance_m or time_s")
    strict = t is None  # time comes from dt/ds = 1/v
    bad = np.nonzero(v <= 0.0 if strict else v < 0.0)[0]
    if bad.size:
        i = int(bad[0])
        where = f"row {_rows[i]}, column speed_mps" if _rows else f"speed_mps[{i}]"
        expected = "> 0 (time is integrated from 1/speed)" if strict else ">= 0"
        raise ConfigError("bad speed", file=file, key=where, expected=expected, found=float(v[i]))
    derived = ""
    if s is not None:
        _increasing(s, "distance_m", file, _rows)
    if t is not None:
        _increasing(t, "time_s", file, _rows)
    if t is None:
        t = time_from_speed(s, v)
        derived = "time"
    elif s is None:
        s = distance_from_speed(t, v)
        derived = "distance"
        _increasing(s, "distance (integrated from speed_mps)", file, _rows)
    return MeasuredLap(
        distance=s,
        time=t,
        speed=v,
        lateral=cols["lateral_m"],
        throttle=cols["throttle"],
        brake=cols["brake"],
        derived=derived,
        file=None if file is None else str(file),
    )


def parse_lap_csv(text: str, *, file: str | Path | None = None) -> MeasuredLap:
    """Parse CSV text in the format of the module docstring."""
    if len(text) > MAX_BYTES:
        raise ConfigError(f"file larger than the {size_text(MAX_BYTES)} limit", file=file)
    reader = csv.reader(io.StringIO(text))
    header: list[str] | None = None
    header_line = 0
    values: list[list[float]] = []
    rows: list[int] = []
    try:
        for record in reader:
            line = reader.line_num
            if not record or all(not cell.strip() for cell in record) or record[0].lstrip().startswith("#"):
                continue
            if header is None:
                header = [cell.strip() for cell in record]
                header_line = line
                _check_header(header, file, line)
                continue
            if len(record) != len(header):
                raise ConfigError(
                    "wrong number of columns",
                    file=file,
                    key=f"row {line}",
                    expected=str(len(header)),
                    found=len(record),
                )
            if len(values) >= MAX_ROWS:
                raise ConfigError(f"more than {MAX_ROWS} data rows", file=file, key=f"row {line}")
            out = []
            for name, cell in zip(header, record):
                x = number(cell)
                if not math.isfinite(x):
                    raise ConfigError(
                        "not a finite number", file=file, key=f"row {line}, column {name}", found=cell.strip()
                    )
                out.append(x)
            values.append(out)
            rows.append(line)
    except csv.Error as exc:
        raise ConfigError(f"not valid CSV: {exc}", file=file, key=f"row {reader.line_num}") from None
    if header is None:
        raise ConfigError("empty file: a header row is required", file=file, expected=", ".join(COLUMNS))
    if not values:
        raise ConfigError("no data rows after the header", file=file, key=f"row {header_line}")
    data = np.array(values, dtype=float)
    cols = {name: data[:, j] for j, name in enumerate(header)}
    return lap_from_arrays(
        cols["speed_mps"],
        distance=cols.get("distance_m"),
        time=cols.get("time_s"),
        lateral=cols.get("lateral_m"),
        throttle=cols.get("throttle"),
        brake=cols.get("brake"),
        file=file,
        _rows=rows,
    )


def _check_header(header: list[str], file: Any, line: int) -> None:
    key = f"row {line}"
    for name in header:
        try:
            float(name)
        except ValueError:
            pass
        else:
            raise ConfigError("a header row is required", file=file, key=key, expected=", ".join(COLUMNS), found=name)
        if name not in COLUMNS:
            raise ConfigError("unknown column", file=file, key=key, expected="one of " + ", ".join(COLUMNS), found=name)
    seen: set[str] = set()
    for name in header:
        if name in seen:
            raise ConfigError("column given twice", file=file, key=key, found=name)
        seen.add(name)
    if "speed_mps" not in seen:
        raise ConfigError("missing column", file=file, key=key, expected="speed_mps")
    if "distance_m" not in seen and "time_s" not in seen:
        raise ConfigError("missing column", file=file, key=key, expected="distance_m or time_s")


def load_lap_csv(path: str | Path) -> MeasuredLap:
    """Read a measured lap CSV file (format in the module docstring)."""
    p = Path(path)
    text = read_text_limited(p, MAX_BYTES, encoding="utf-8-sig")
    return parse_lap_csv(text, file=p)


def delta_trace(lap: MeasuredLap, s_ref: Any, t_ref: Any = None, speed_ref: Any = None) -> DeltaTrace:
    """Lap-time delta of ``lap`` against a reference given by distances ``s_ref`` (m, strictly increasing)
    and either times ``t_ref`` (s) or speeds ``speed_ref`` (m/s, > 0; time integrated as for the CSV).

    Only measured samples inside ``[s_ref[0], s_ref[-1]]`` are kept; see the module docstring.
    """
    if t_ref is None and speed_ref is None:
        raise ConfigError("the reference needs times or speeds", key="reference", expected="t_ref or speed_ref")
    ref = lap_from_arrays(
        speed_ref if speed_ref is not None else np.ones_like(np.asarray(s_ref, dtype=float)),
        distance=s_ref,
        time=t_ref,
        file="reference",
    )
    inside = (lap.distance >= ref.distance[0]) & (lap.distance <= ref.distance[-1])
    if np.count_nonzero(inside) < 2:
        raise ConfigError(
            "measured lap and reference share fewer than two distances",
            key="distance_m",
            expected=f"within [{ref.distance[0]:g}, {ref.distance[-1]:g}] m",
            found=f"[{lap.distance[0]:g}, {lap.distance[-1]:g}] m",
        )
    s = lap.distance[inside]
    t = lap.time[inside]
    tr = np.interp(s, ref.distance, ref.time)
    delta = (t - t[0]) - (tr - tr[0])
    return DeltaTrace(s=s, t=t, t_ref=tr, delta=delta)
