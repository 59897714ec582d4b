"""Survey data for track fitting: CSV loaders (``tum``, ``edges3d``, ``bounds3d``, ``cloud``) and input checks.

Every format is read with the strict :mod:`racesim.io.csvio` reader (header row required; the first
bad value is reported with its line and column) and converted to one :class:`Survey` in racesim's
inertial axes (x, y horizontal, z DOWN; see :mod:`racesim.surfaces.base`).

Survey frame and conversion
---------------------------
All survey files are in a right-handed **z-up** frame as surveyors and the TUM track files use
(plan view x east, y north, z elevation). racesim's inertial axes are reached by a half turn
about x: ``(x, y, z)_racesim = (x, -y, -z)_survey`` (the inverse of the plotting map of
:mod:`racesim.surfaces.mesh`). A half turn keeps handedness, so "left" and "right" of the
direction of travel are the same in both frames and a circuit anticlockwise seen from above
stays anticlockwise (``theta`` winds by ``-2 pi``).

Formats (column names exact; unknown or missing columns are ConfigErrors)
-------------------------------------------------------------------------
* ``tum``: ``x_m, y_m, w_tr_right_m, w_tr_left_m`` (centre line and the distances to the right
  and left boundaries, m, > 0), optional ``z_m`` (elevation, up) and ``banking_rad``, as the TUM
  3D racing-line tools define them (TUMRT ``online_3D_racing_line_planning``, ``Track3D``):

  - ``banking_rad`` is the roll angle of the road frame about the direction of travel in ISO 8855
    axes (x forward, y LEFT, z up): **positive raises the LEFT edge**, so an anticlockwise oval
    banked up on the outside carries negative values (TUM's Indianapolis file: -0.163 rad in the
    turns). A half turn about x maps the ISO frame onto racesim's, and a roll about the shared
    forward axis has the same angle in both: ``banking_rad`` is racesim's ``phi`` (eq. 3), the
    opposite sign of ``RoadSurface.lateral_slope_deg``.
  - the widths are plan-view distances: the width along the banked road is ``w / cos(banking)``.

  So the boundaries are ``c -+ (w / cos(phi)) n`` with ``n`` the lateral axis of
  ``R = Rz(theta) Ry(mu) Rx(phi)`` (eq. 3), ``theta, mu`` from the central-difference tangent of
  the stations. ``banking_sign="reversed"`` (``racesim fit-track --banking-sign reversed``) reads
  a file whose ``banking_rad`` has the opposite sign (positive raising the right edge, as racesim
  wrote before it followed TUM). The TUM files' commented header line ``# x_m,y_m,...`` is accepted
  as the header (in every format). :func:`racesim.fitting.generator.write_tum` writes this format.
* ``edges3d``: ``x_left, y_left, z_left, x_right, y_right, z_right``: paired boundary points;
  the centre-line stations are their midpoints.
* ``bounds3d``: ``right_bound_x, right_bound_y, right_bound_z, left_bound_x, left_bound_y,
  left_bound_z``: the TUM 3D tools' boundary file of a real 3D circuit (metres, z up), read as
  ``edges3d`` (paired points, midpoints as centre stations).
* ``cloud``: ``x, y, z`` surface points; the boundaries come from a second file (``edges3d``,
  ``bounds3d`` or ``tum``, told apart by their header).

:func:`detect_format` tells the layouts apart by the header alone: a header holding every
required column of exactly one layout is that layout (its reader then refuses unknown columns).

Checks (each a ConfigError, or a warning kept in :attr:`Survey.warnings` for the report):
consecutive duplicate stations (removed, warned), a last station repeating the first (removed),
too few stations, a survey that does not close (the gap in metres), negative widths or swapped or
crossing boundaries, a centre line or boundary crossing itself (plan view) where it is not a bridge or
tunnel (:mod:`racesim.fitting.crossings`: a crossing between parts of the lap more than 10 track
widths apart at more than 30 deg is one, kept in :attr:`Survey.crossings` and warned about by the
fit; anything else is a fold), a heading winding whose parity contradicts the crossings.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import attrs
import numpy as np

from racesim.core.errors import ConfigError
from racesim.fitting.crossings import Crossing, check_crossings, check_winding, plan_turns, station_s
from racesim.io.csvio import MAX_BYTES, CsvTable, parse_csv
from racesim.io.textfile import read_text_limited
from racesim.surfaces.centreline import rotation

FORMATS = ("tum", "edges3d", "bounds3d", "cloud")
TUM_REQUIRED = ("x_m", "y_m", "w_tr_right_m", "w_tr_left_m")
TUM_OPTIONAL = ("z_m", "banking_rad")
EDGES_REQUIRED = ("x_left", "y_left", "z_left", "x_right", "y_right", "z_right")
BOUNDS3D_REQUIRED = ("right_bound_x", "right_bound_y", "right_bound_z", "left_bound_x", "left_bound_y", "left_bound_z")
CLOUD_REQUIRED = ("x", "y", "z")
#: Required columns of each layout, the key :func:`detect_format` matches a header against.
LAYOUTS = {"tum": TUM_REQUIRED, "edges3d": EDGES_REQUIRED, "bounds3d": BOUNDS3D_REQUIRED, "cloud": CLOUD_REQUIRED}
#: Formats that can give a cloud its boundaries.
BOUNDARY_FORMATS = ("tum", "edges3d", "bounds3d")
#: Readings of the tum ``banking_rad`` column: TUM's sign (positive raises the left edge) or the reverse.
BANKING_SIGNS = ("tum", "reversed")
#: Fewest boundary stations accepted.
MIN_STATIONS = 16
#: Stations closer than this are duplicates, m.
DUPLICATE_TOL = 1e-3
_TO_RACESIM = np.array([1.0, -1.0, -1.0])


@attrs.frozen
class Survey:
    """Survey stations in racesim axes (z down), ordered in the running direction.

    ``centre``, ``left``, ``right``: (K, 3) paired stations (m); ``cloud``: (M, 3) or None;
    ``has_heights``: the data carry elevations (else the track is fitted level);
    ``centre_is_midpoint``: the centre stations are midpoints of the boundaries (edges3d, bounds3d, cloud);
    ``banking_sign``: how a tum ``banking_rad`` column was read (:data:`BANKING_SIGNS`), None without one;
    ``crossings``: where the centre line crosses a far part of the lap (bridges, tunnels;
    :mod:`racesim.fitting.crossings`), ``s`` along the centre stations' polyline.
    """

    centre: np.ndarray = attrs.field(eq=False)
    left: np.ndarray = attrs.field(eq=False)
    right: np.ndarray = attrs.field(eq=False)
    cloud: np.ndarray | None = attrs.field(eq=False, default=None)
    fmt: str = "edges3d"
    file: str | None = None
    has_heights: bool = True
    warnings: tuple[str, ...] = ()
    #: centre stations are the boundaries' midpoints: they fix the line's lateral and along-track
    #: position only (with camber the midpoint lies off the surface's centre line along m).
    centre_is_midpoint: bool = False
    banking_sign: str | None = None
    crossings: tuple[Crossing, ...] = ()

    @property
    def stations(self) -> int:
        return len(self.centre)

    @property
    def turns(self) -> int:
        """Net rotation of the centre line's plan heading over the lap, whole turns (0: a figure of eight)."""
        return plan_turns(self.centre[:, :2])

    def station_s(self) -> np.ndarray:
        """Arc length of each centre station along the closed polyline from station 0, m."""
        return station_s(self.centre)[0]

    def max_width(self) -> float:
        """Largest plan distance between paired boundary stations, m."""
        return float(np.linalg.norm((self.left - self.right)[:, :2], axis=1).max())

    def polyline_length(self) -> float:
        """Length of the closed polyline through the centre stations, m."""
        return float(np.linalg.norm(np.diff(np.vstack([self.centre, self.centre[:1]]), axis=0), axis=1).sum())

    def reversed(self) -> Survey:
        """The same survey listed in the opposite running direction (Appendix 1): left and right swap."""
        idx = np.r_[0, np.arange(self.stations - 1, 0, -1)]
        length = self.polyline_length()
        crossings = tuple(c.reversed(length) for c in self.crossings)
        return attrs.evolve(
            self, centre=self.centre[idx], left=self.right[idx], right=self.left[idx], crossings=crossings
        )


def _text(path: str | Path) -> str:
    """The file's text with a TUM-style commented header promoted to the header row."""
    return _promote_commented_header(read_text_limited(path, MAX_BYTES))


def _table(path: str | Path, required: tuple[str, ...], optional: tuple[str, ...]) -> CsvTable:
    p = Path(path)
    table = parse_csv(_text(p), file=p, required=required)
    unknown = [h for h in table.header if h not in required + optional]
    if unknown:
        raise ConfigError(
            f"unknown column '{unknown[0]}'",
            file=p,
            expected="columns " + ", ".join(required) + (" (optional " + ", ".join(optional) + ")" if optional else ""),
            found=list(table.header),
        )
    return table


def _promote_commented_header(text: str) -> str:
    """TUM files carry the header as the last ``#`` comment before numeric rows: make it the header."""
    lines = text.splitlines()
    last_comment = None
    for i, line in enumerate(lines):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            last_comment = i
            continue
        first = s.split(",")[0].strip()
        try:
            float(first)
        except ValueError:
            return text  # a real header row
        if last_comment is not None and "," in lines[last_comment]:
            lines[last_comment] = lines[last_comment].strip().lstrip("#").strip()
            return "\n".join(lines)
        return text
    return text


def header_columns(path: str | Path) -> tuple[str, ...]:
    """The column names of a survey file's header row (after leading ``#`` comments and blank lines)."""
    for line in _text(path).splitlines():
        if line.strip() and not line.lstrip().startswith("#"):
            try:
                return tuple(name.strip() for name in next(csv.reader([line])))
            except csv.Error as exc:
                raise ConfigError(f"bad CSV header ({exc})", file=path) from None
    raise ConfigError("no header row", file=path, expected="a header row of column names")


def detect_format(path: str | Path, allowed: tuple[str, ...] = FORMATS) -> str:
    """The one layout of ``allowed`` whose required columns all appear in the header of ``path``."""
    header = header_columns(path)
    matches = [fmt for fmt in allowed if set(LAYOUTS[fmt]) <= set(header)]
    if len(matches) == 1:
        return matches[0]
    layouts = "; ".join(f"{fmt}: {', '.join(LAYOUTS[fmt])}" for fmt in allowed)
    problem = "the header matches no known survey layout" if not matches else "the header matches several layouts"
    raise ConfigError(problem, file=path, key="header", expected=f"the columns of one of {layouts}", found=list(header))


def _xyz(table: CsvTable, names: tuple[str, str, str]) -> np.ndarray:
    return np.column_stack([table.column(n) for n in names]) * _TO_RACESIM


def _drop_duplicates(arrays: list[np.ndarray], warnings: list[str], file: str | None) -> list[np.ndarray]:
    c = arrays[0]
    step = np.linalg.norm(np.diff(c, axis=0), axis=1)
    keep = np.r_[True, step > DUPLICATE_TOL]
    dropped = int((~keep).sum())
    if len(c) > 1 and np.linalg.norm(c[-1] - c[0]) <= DUPLICATE_TOL and keep[-1]:
        keep[-1] = False
        warnings.append("the last station repeats the first: dropped (the circuit closes by construction)")
    if dropped:
        warnings.append(f"{dropped} duplicate consecutive station(s) removed")
    return [a[keep] for a in arrays]


def _central_tangents(c: np.ndarray) -> np.ndarray:
    """Unit central-difference tangents of the closed polyline ``c`` (K, 3)."""
    d = np.roll(c, -1, axis=0) - np.roll(c, 1, axis=0)
    return d / np.linalg.norm(d, axis=1)[:, None]


def _plan_normals(c: np.ndarray) -> np.ndarray:
    """Horizontal unit normals to the right of the closed polyline's central-difference tangent."""
    d = np.roll(c, -1, axis=0) - np.roll(c, 1, axis=0)
    t = d[:, :2] / np.linalg.norm(d[:, :2], axis=1)[:, None]
    return np.column_stack([-t[:, 1], t[:, 0], np.zeros(len(c))])


def _check_banking_sign(banking_sign: str) -> None:
    if banking_sign not in BANKING_SIGNS:
        raise ConfigError(
            "unknown banking sign", key="--banking-sign", expected=" | ".join(BANKING_SIGNS), found=banking_sign
        )


def _positive_widths(file: str, columns: dict[str, np.ndarray]) -> None:
    for name, w in columns.items():
        if np.any(w <= 0):
            i = int(np.argmax(w <= 0))
            raise ConfigError(
                f"data row {i + 1}: width must be positive", file=file, key=name, expected="> 0 m", found=float(w[i])
            )


def tum_boundaries(
    c: np.ndarray, w_left: np.ndarray, w_right: np.ndarray, banking: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Left and right boundaries (racesim axes, m) of TUM stations ``c`` with plan-view widths (m) and
    banking = ``phi`` (rad): ``c -+ (w / cos(phi)) n``, ``n`` the lateral axis of eq. (3)."""
    t = _central_tangents(c)
    theta = np.arctan2(t[:, 1], t[:, 0])
    mu = np.arcsin(np.clip(-t[:, 2], -1.0, 1.0))
    n = rotation(theta, mu, banking)[:, :, 1]
    along_road = 1.0 / np.cos(banking)
    return c - (w_left * along_road)[:, None] * n, c + (w_right * along_road)[:, None] * n


def read_tum(path: str | Path, banking_sign: str = "tum") -> Survey:
    """TUM centre line and plan-view widths, optional ``z_m`` and ``banking_rad`` (module docstring)."""
    _check_banking_sign(banking_sign)
    file = str(path)
    table = _table(path, TUM_REQUIRED, TUM_OPTIONAL)
    x, y = table.column("x_m"), table.column("y_m")
    z = table.column("z_m") if "z_m" in table.header else np.zeros_like(x)
    wr, wl = table.column("w_tr_right_m"), table.column("w_tr_left_m")
    has_bank = "banking_rad" in table.header
    bank = table.column("banking_rad") if has_bank else np.zeros_like(x)
    _positive_widths(file, {"w_tr_right_m": wr, "w_tr_left_m": wl})
    if np.any(np.abs(bank) >= math.pi / 2):
        i = int(np.argmax(np.abs(bank) >= math.pi / 2))
        raise ConfigError(
            f"data row {i + 1}: banking out of range",
            file=file,
            key="banking_rad",
            expected="|banking| < pi/2 rad",
            found=float(bank[i]),
        )
    if banking_sign == "reversed":
        bank = -bank
    c = np.column_stack([x, y, z]) * _TO_RACESIM
    warnings: list[str] = []
    c, wl, wr, bank = _drop_duplicates([c, wl, wr, bank], warnings, file)
    _check_count(c, file)
    left, right = tum_boundaries(c, wl, wr, bank)
    has_z = "z_m" in table.header or has_bank
    sign = banking_sign if has_bank else None
    return _finish(Survey(c, left, right, None, "tum", file, has_z, tuple(warnings), banking_sign=sign))


def _read_paired(path: str | Path, fmt: str, left_cols: tuple[str, ...], right_cols: tuple[str, ...]) -> Survey:
    """Paired boundary points (columns ``left_cols``, ``right_cols``: x, y, z); centre stations are the midpoints."""
    file = str(path)
    table = _table(path, LAYOUTS[fmt], ())
    left = _xyz(table, left_cols)
    right = _xyz(table, right_cols)
    warnings: list[str] = []
    c = 0.5 * (left + right)
    c, left, right = _drop_duplicates([c, left, right], warnings, file)
    _check_count(c, file)
    has_z = bool(np.ptp(np.r_[left[:, 2], right[:, 2]]) > 0.0)
    return _finish(Survey(c, left, right, None, fmt, file, has_z, tuple(warnings), centre_is_midpoint=True))


def read_edges3d(path: str | Path) -> Survey:
    """Paired boundary points ``x_left, ..., z_right``; centre stations are the midpoints."""
    return _read_paired(path, "edges3d", EDGES_REQUIRED[:3], EDGES_REQUIRED[3:])


def read_bounds3d(path: str | Path) -> Survey:
    """The TUM 3D tools' boundary file ``right_bound_x, ..., left_bound_z``; centre stations are the midpoints."""
    return _read_paired(path, "bounds3d", BOUNDS3D_REQUIRED[3:], BOUNDS3D_REQUIRED[:3])


def read_boundaries(path: str | Path, fmt: str | None = None, banking_sign: str = "tum") -> Survey:
    """Boundary stations in format ``fmt`` (``tum | edges3d | bounds3d``; None: told by the header)."""
    fmt = fmt or detect_format(path, BOUNDARY_FORMATS)
    if fmt == "tum":
        return read_tum(path, banking_sign)
    _check_banking_sign(banking_sign)
    if banking_sign != "tum":
        raise ConfigError(
            f"the {fmt} format has no banking column to reverse",
            file=path,
            key="--banking-sign",
            expected="tum (the default) or a tum file with banking_rad",
            found=banking_sign,
        )
    return read_edges3d(path) if fmt == "edges3d" else read_bounds3d(path)


def read_cloud(path: str | Path, boundaries: str | Path | None, banking_sign: str = "tum") -> Survey:
    """Point cloud ``x, y, z`` plus a boundary file (tum, edges3d or bounds3d, told apart by its header)."""
    if boundaries is None:
        raise ConfigError(
            "a point cloud needs boundary polylines",
            file=path,
            expected="--boundaries FILE (" + ", ".join(BOUNDARY_FORMATS) + ")",
        )
    table = _table(path, CLOUD_REQUIRED, ())
    pts = _xyz(table, CLOUD_REQUIRED)
    base = read_boundaries(boundaries, banking_sign=banking_sign)
    sv = attrs.evolve(base, cloud=pts, fmt="cloud", file=str(path), has_heights=True)
    check_magnitudes(sv)
    return sv


def read_survey(
    path: str | Path, fmt: str | None = None, boundaries: str | Path | None = None, banking_sign: str = "tum"
) -> Survey:
    """Read ``path`` in format ``fmt`` (``tum | edges3d | bounds3d | cloud``; None: :func:`detect_format`)."""
    fmt = fmt or detect_format(path)
    if fmt == "cloud":
        return read_cloud(path, boundaries, banking_sign)
    if fmt in BOUNDARY_FORMATS:
        return read_boundaries(path, fmt, banking_sign)
    raise ConfigError("unknown survey format", key="--format", expected=" | ".join(FORMATS), found=fmt)


def _check_count(c: np.ndarray, file: str | None) -> None:
    if len(c) < MIN_STATIONS:
        raise ConfigError(
            "too few survey stations", file=file, expected=f"at least {MIN_STATIONS} (after duplicates)", found=len(c)
        )


#: largest coordinate magnitude of a survey, m (10 000 km: any projected or local frame of a real circuit)
MAX_COORDINATE_M = 1e7
#: longest circuit a survey may describe, m (the Nordschleife is 20.8 km)
MAX_LENGTH_M = 100e3


def check_magnitudes(sv: Survey) -> None:
    """ConfigError when a coordinate is beyond :data:`MAX_COORDINATE_M` or the circuit longer than
    :data:`MAX_LENGTH_M` (coordinates near 1.5e14 m made the fit try to allocate hundreds of TiB)."""
    for name, pts in (("centre", sv.centre), ("left boundary", sv.left), ("right boundary", sv.right),
                      ("cloud", sv.cloud)):  # fmt: skip
        if pts is not None and pts.size and float(np.abs(pts).max()) > MAX_COORDINATE_M:
            raise ConfigError(f"a {name} coordinate is beyond {MAX_COORDINATE_M:.0e} m", file=sv.file,
                              expected="coordinates in metres of a local or projected frame",
                              found=f"{float(np.abs(pts).max()):.3g} m", has_found=True)  # fmt: skip
    length = sv.polyline_length()
    if length > MAX_LENGTH_M:
        raise ConfigError("the circuit is longer than a circuit can be", file=sv.file,
                          expected=f"at most {MAX_LENGTH_M / 1e3:.0f} km (are the coordinates in metres?)",
                          found=f"{length / 1e3:.3g} km", has_found=True)  # fmt: skip


def _finish(sv: Survey) -> Survey:
    check_magnitudes(sv)
    check_closure(sv)
    check_sides(sv)
    found = check_crossings(sv.centre, sv.left, sv.right, sv.file)
    check_winding(sv.centre, found, sv.file)
    return attrs.evolve(sv, crossings=found)


def check_closure(sv: Survey) -> None:
    """ConfigError (with the gap in metres) when the last station is far from the first."""
    c = sv.centre
    spacing = float(np.median(np.linalg.norm(np.diff(c, axis=0), axis=1)))
    gap = float(np.linalg.norm(c[-1] - c[0]))
    limit = max(3.0 * spacing, 1.0)
    if gap > limit:
        raise ConfigError(
            "the circuit survey does not close",
            file=sv.file,
            expected=f"the last station within {limit:.2f} m of the first (3 station spacings)",
            found=f"a gap of {gap:.2f} m",
            has_found=True,
        )


def check_sides(sv: Survey) -> None:
    """Left boundary must lie left (n < 0) of the centre line and the right one right, at every station."""
    n_h = _plan_normals(sv.centre)
    dl = np.einsum("ij,ij->i", sv.left - sv.centre, n_h)
    dr = np.einsum("ij,ij->i", sv.right - sv.centre, n_h)
    bad = (dl >= 0) | (dr <= 0)
    if bad.mean() > 0.5:
        raise ConfigError(
            "the left and right boundaries are swapped (the left one lies to the right of the direction of travel)",
            file=sv.file,
            expected="left boundary columns on the left of the running direction",
        )
    if bad.any():
        i = int(np.argmax(bad))
        raise ConfigError(
            f"station {i + 1}: the boundaries cross (negative width)",
            file=sv.file,
            expected="left boundary left of the centre line and right boundary right of it",
            found=f"lateral offsets left {dl[i]:+.3f} m, right {dr[i]:+.3f} m",
            has_found=True,
        )
