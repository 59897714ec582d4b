"""Survey data for track fitting: CSV loaders (``tum``, ``edges3d``, ``cloud``) and input checks.

Every format is read with the strict :mod:`racesim.csvio` reader (header row required; the first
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
  and left boundaries, m, > 0), optional ``z_m`` (elevation, up) and ``banking_rad`` (lateral
  slope of the road, rad, positive when the road rises toward the right boundary, the sign of
  ``RoadSurface.lateral_slope_deg``; an anticlockwise oval banked up on the outside has positive
  values). The TUM files' commented header line ``# x_m,y_m,...`` is accepted as the header. The
  widths are taken along the (banked) road, so the boundaries are
  ``c +- w (cos(beta) n_h) + w sin(beta) (up on the right, down on the left)`` with ``n_h`` the
  horizontal unit normal to the right of the plan tangent (central differences).
* ``edges3d``: ``x_left, y_left, z_left, x_right, y_right, z_right``: paired boundary points;
  the centre-line stations are their midpoints.
* ``cloud``: ``x, y, z`` surface points; the boundaries come from a second file (``edges3d`` or
  ``tum``, told apart by their columns).

Checks (each a ConfigError, or a warning kept in :attr:`Survey.warnings` for the report):
consecutive duplicate stations (removed, warned), a last station repeating the first (removed),
too few stations, a survey that does not close (the gap in metres), negative widths or swapped or
crossing boundaries, self-intersecting boundaries (plan view).
"""

from __future__ import annotations

import math
from pathlib import Path

import attrs
import numpy as np

from racesim.csvio import CsvTable, parse_csv
from racesim.errors import ConfigError

FORMATS = ("tum", "edges3d", "cloud")
TUM_REQUIRED = ("x_m", "y_m", "w_tr_right_m", "w_tr_left_m")
TUM_OPTIONAL = ("z_m", "banking_rad")
EDGES_REQUIRED = ("x_left", "y_left", "z_left", "x_right", "y_right", "z_right")
CLOUD_REQUIRED = ("x", "y", "z")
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
    ``centre_is_midpoint``: the centre stations are midpoints of the boundaries (edges3d, cloud).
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

    @property
    def stations(self) -> int:
        return len(self.centre)

    def polyline_length(self) -> float:
        """Length of the closed polyline through the centre stations, m."""
        return float(np.linalg.norm(np.diff(np.vstack([self.centre, self.centre[:1]]), axis=0), axis=1).sum())

    def reversed(self) -> Survey:
        """The same survey listed in the opposite running direction (Appendix 1): left and right swap."""
        idx = np.r_[0, np.arange(self.stations - 1, 0, -1)]
        return attrs.evolve(self, centre=self.centre[idx], left=self.right[idx], right=self.left[idx])


def _table(path: str | Path, required: tuple[str, ...], optional: tuple[str, ...], promote: bool) -> CsvTable:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError("file not found", file=p) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read file ({exc})", file=p) from None
    if promote:
        text = _promote_commented_header(text)
    table = parse_csv(text, file=p, required=required)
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


def _plan_normals(c: np.ndarray) -> np.ndarray:
    """Horizontal unit normals to the right of the closed polyline's central-difference tangent."""
    d = np.roll(c, -1, axis=0) - np.roll(c, 1, axis=0)
    t = d[:, :2] / np.linalg.norm(d[:, :2], axis=1)[:, None]
    return np.column_stack([-t[:, 1], t[:, 0], np.zeros(len(c))])


def read_tum(path: str | Path) -> Survey:
    """TUM centre line and widths (module docstring), optional ``z_m`` and ``banking_rad``."""
    file = str(path)
    table = _table(path, TUM_REQUIRED, TUM_OPTIONAL, promote=True)
    x, y = table.column("x_m"), table.column("y_m")
    z = table.column("z_m") if "z_m" in table.header else np.zeros_like(x)
    wr, wl = table.column("w_tr_right_m"), table.column("w_tr_left_m")
    bank = table.column("banking_rad") if "banking_rad" in table.header else np.zeros_like(x)
    for name, w in (("w_tr_right_m", wr), ("w_tr_left_m", wl)):
        if np.any(w <= 0):
            i = int(np.argmax(w <= 0))
            raise ConfigError(
                f"data row {i + 1}: width must be positive", file=file, key=name, expected="> 0 m", found=float(w[i])
            )
    if np.any(np.abs(bank) >= math.pi / 2):
        i = int(np.argmax(np.abs(bank) >= math.pi / 2))
        raise ConfigError(f"data row {i + 1}: banking out of range", file=file, key="banking_rad", found=bank[i])
    c = np.column_stack([x, y, z]) * _TO_RACESIM
    warnings: list[str] = []
    c, wl, wr, bank = _drop_duplicates([c, wl, wr, bank], warnings, file)
    _check_count(c, file)
    n_h = _plan_normals(c)
    up = np.array([0.0, 0.0, -1.0])
    left = c - (wl * np.cos(bank))[:, None] * n_h - (wl * np.sin(bank))[:, None] * up
    right = c + (wr * np.cos(bank))[:, None] * n_h + (wr * np.sin(bank))[:, None] * up
    has_z = "z_m" in table.header or "banking_rad" in table.header
    return _finish(Survey(c, left, right, None, "tum", file, has_z, tuple(warnings)))


def read_edges3d(path: str | Path) -> Survey:
    """Paired boundary points; centre stations are the midpoints."""
    file = str(path)
    table = _table(path, EDGES_REQUIRED, (), promote=False)
    left = _xyz(table, ("x_left", "y_left", "z_left"))
    right = _xyz(table, ("x_right", "y_right", "z_right"))
    warnings: list[str] = []
    c = 0.5 * (left + right)
    c, left, right = _drop_duplicates([c, left, right], warnings, file)
    _check_count(c, file)
    has_z = bool(np.ptp(np.r_[left[:, 2], right[:, 2]]) > 0.0)
    return _finish(Survey(c, left, right, None, "edges3d", file, has_z, tuple(warnings), centre_is_midpoint=True))


def read_cloud(path: str | Path, boundaries: str | Path | None) -> Survey:
    """Point cloud ``x, y, z`` plus a boundary file (edges3d or tum, told apart by its columns)."""
    if boundaries is None:
        raise ConfigError(
            "a point cloud needs boundary polylines", file=path, expected="--boundaries FILE (edges3d or tum)"
        )
    table = _table(path, CLOUD_REQUIRED, (), promote=False)
    pts = _xyz(table, CLOUD_REQUIRED)
    head = Path(boundaries).read_text(encoding="utf-8", errors="replace")[:2000] if Path(boundaries).is_file() else ""
    base = read_tum(boundaries) if "x_m" in head and "x_left" not in head else read_edges3d(boundaries)
    return attrs.evolve(base, cloud=pts, fmt="cloud", file=str(path), has_heights=True)


def read_survey(path: str | Path, fmt: str, boundaries: str | Path | None = None) -> Survey:
    """Read ``path`` in format ``fmt`` (``tum | edges3d | cloud``)."""
    if fmt == "tum":
        return read_tum(path)
    if fmt == "edges3d":
        return read_edges3d(path)
    if fmt == "cloud":
        return read_cloud(path, boundaries)
    raise ConfigError("unknown survey format", key="--format", expected=" | ".join(FORMATS), found=fmt)


def _check_count(c: np.ndarray, file: str | None) -> None:
    if len(c) < MIN_STATIONS:
        raise ConfigError(
            "too few survey stations", file=file, expected=f"at least {MIN_STATIONS} (after duplicates)", found=len(c)
        )


def _finish(sv: Survey) -> Survey:
    check_closure(sv)
    check_sides(sv)
    for name, line in (("left", sv.left), ("right", sv.right)):
        hit = self_intersection(line[:, :2])
        if hit is not None:
            raise ConfigError(
                f"the {name} boundary intersects itself (plan view) between stations {hit[0]} and {hit[1]}",
                file=sv.file,
                expected="a simple closed boundary",
            )
    return sv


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


def self_intersection(xy: np.ndarray, chunk: int = 256) -> tuple[int, int] | None:
    """First pair of non-adjacent crossing segments of the closed plan polyline ``xy`` (1-based stations)."""
    a = xy
    b = np.roll(xy, -1, axis=0)
    n = len(a)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    idx = np.arange(n)
    for i0 in range(0, n, chunk):
        i = idx[i0 : i0 + chunk]
        ov = (lo[i, None, 0] <= hi[None, :, 0]) & (hi[i, None, 0] >= lo[None, :, 0])
        ov &= (lo[i, None, 1] <= hi[None, :, 1]) & (hi[i, None, 1] >= lo[None, :, 1])
        gap = np.abs(i[:, None] - idx[None, :])
        ov &= (gap > 1) & (gap < n - 1) & (idx[None, :] > i[:, None])
        ii, jj = np.nonzero(ov)
        if len(ii) == 0:
            continue
        p, r = a[i[ii]], b[i[ii]] - a[i[ii]]
        q, sv = a[jj], b[jj] - a[jj]
        den = r[:, 0] * sv[:, 1] - r[:, 1] * sv[:, 0]
        qp = q - p
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (qp[:, 0] * sv[:, 1] - qp[:, 1] * sv[:, 0]) / den
            u = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / den
        hit = (np.abs(den) > 1e-12) & (t > 0) & (t < 1) & (u > 0) & (u < 1)
        if hit.any():
            k = int(np.argmax(hit))
            return int(i[ii[k]]) + 1, int(jj[k]) + 1
    return None
