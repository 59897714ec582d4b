"""Track files: a closed centre line, half-widths and surface variants (``flat``, ``curved``).

Layout (schema_version 1; SI units, angles in radians; conventions of :mod:`racesim.surfaces.base`,
inertial z down, ``n`` positive to the right)::

    schema_version: 1
    name: Darlington Raceway (synthetic)
    length: 2095.0                      # centre-line length L, m
    centre_line:
      s: [0.0, 2.5, ...]                # grid, 0 <= s < L (the lap closes at L)
      theta: [...]                      # Euler angles of eq. (3) on the grid ...
      mu: [...]
      phi: [...]
      # ... or curvatures of eq. (4) with the start angles:
      # Omega_x: [...], Omega_y: [...], Omega_z: [...], theta0: 0, mu0: 0, phi0: 0
      turns: -1                         # whole turns theta winds by: -1 anticlockwise, +1 clockwise,
                                        # 0 a figure of eight; default: the theta grid's; derived for curvatures
      origin: [0, 0, 0]                 # x_C(0), m
    half_width_left: [...]              # m, left boundary at n = -w_l
    half_width_right: [...]             # m, right boundary at n = +w_r
    variants:
      flat: {model: flat_ribbon}
      curved: {model: variable_camber, a2: [...], a3: [...], a4: [...]}
    landmarks: {Turn 2: 700.0, ...}     # optional, s of named places (for summaries)
    reference: {outer_elevation_range_m: 4.49, ...}   # optional published figures to print beside
    generator: {...}                    # optional provenance

``load_track(path)`` returns a :class:`Track`; ``track.surface(variant, direction, approximation)``
builds the :class:`~racesim.surfaces.road.RoadSurface` (``direction="reverse"`` is Appendix 1's
change of running direction, :func:`racesim.surfaces.transforms.reverse_params`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from racesim.core import registry
from racesim.core.errors import ConfigError
from racesim.core.params import close_matches
from racesim.io import yamlio
from racesim.io.loading import check_keys, check_schema

#: top-level keys of a track file: key -> {required, description}
TRACK_KEYS: dict[str, dict[str, Any]] = {
    "schema_version": {"required": True, "description": "file format version; must be `1`"},
    "name": {"required": False, "description": "display name (default: the file name without extension)"},
    "description": {"required": False, "description": "free text: where the data come from"},
    "length": {"required": True, "description": "centre-line length L, m (the lap closes at s = L)"},
    "centre_line": {
        "required": True,
        "description": "grid `s` (m, 0 <= s < L) with the Euler angles `theta`, `mu`, `phi` (rad) of eq. (3), or "
        "the curvatures `Omega_x`, `Omega_y`, `Omega_z` (1/m) of eq. (4) with `theta0`, `mu0`, `phi0`; optional "
        "`turns` (whole turns theta winds by: -1 anticlockwise, +1 clockwise) and `origin` (x_C(0), m)",
    },
    "half_width_left": {"required": True, "description": "left half-width w_l on the grid, m (boundary n = -w_l)"},
    "half_width_right": {"required": True, "description": "right half-width w_r on the grid, m (boundary n = +w_r)"},
    "variants": {
        "required": True,
        "description": "surface variants by name (`flat`, `curved`): a [surfaces](#surfaces) component each, "
        "`model:` plus its parameters on the grid",
    },
    "landmarks": {"required": False, "description": "named places: name -> s, m (for summaries)"},
    "reference": {
        "required": False,
        "description": "published figures printed beside the results: `lap_measured_s`, `lap_industrial_s`, "
        "`lap_optimal_flat_s`, `lap_optimal_curved_s` (s; see racesim.track.REFERENCE_LAPS) and survey facts",
    },
    "generator": {"required": False, "description": "provenance of a generated or fitted file (free mapping)"},
}
_EULER = ("theta", "mu", "phi")
_OMEGA = ("Omega_x", "Omega_y", "Omega_z")


def _number(value: Any, file: str, key: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError("wrong type", file=file, key=key, expected="a number", found=value)
    v = float(value)
    if not math.isfinite(v) or (positive and v <= 0):
        raise ConfigError("bad value", file=file, key=key, expected="a finite positive number", found=value)
    return v


def _array(value: Any, file: str, key: str, n: int | None) -> np.ndarray:
    if not isinstance(value, (list, tuple)):
        raise ConfigError("wrong type", file=file, key=key, expected="a list of numbers", found=value)
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ConfigError("wrong type", file=file, key=f"{key}[{i}]", expected="a number", found=v)
        if not math.isfinite(float(v)):
            raise ConfigError("not finite", file=file, key=f"{key}[{i}]", expected="a finite number", found=v)
    if n is not None and len(value) != n:
        raise ConfigError("grid length mismatch", file=file, key=key, expected=f"{n} values (as s)", found=len(value))
    return np.asarray(value, float)


class Track:
    """A loaded track file: ``name``, ``length``, ``landmarks`` and surfaces on demand."""

    def __init__(self, data: Mapping[str, Any], file: str) -> None:
        self.file = file
        check_keys(data, {k: v["required"] for k, v in TRACK_KEYS.items()}, file)
        self.name = str(data.get("name", Path(file).stem))
        self.length = _number(data["length"], file, "length", positive=True)
        cl = data["centre_line"]
        if not isinstance(cl, Mapping):
            raise ConfigError("wrong type", file=file, key="centre_line", expected="a mapping", found=cl)
        s = _array(cl.get("s"), file, "centre_line.s", None)
        n = len(s)
        base: dict[str, Any] = {"length": self.length, "s": s}
        if all(k in cl for k in _EULER):
            check_keys(
                cl, dict.fromkeys(("s", *_EULER), True) | {"turns": False, "origin": False}, file, "centre_line."
            )
            for k in _EULER:
                base[k] = _array(cl[k], file, f"centre_line.{k}", n)
            base["turns"] = _number(cl["turns"], file, "centre_line.turns") if "turns" in cl else self._grid_turns(base)
        elif all(k in cl for k in _OMEGA):
            allowed = dict.fromkeys(("s", *_OMEGA), True) | {k: False for k in ("theta0", "mu0", "phi0", "origin")}
            check_keys(cl, allowed, file, "centre_line.")
            base.update(self._from_curvatures(cl, s, file))
        else:
            raise ConfigError(
                "missing centre-line functions",
                file=file,
                key="centre_line",
                expected="theta, mu, phi (eq. 3) or Omega_x, Omega_y, Omega_z (eq. 4)",
            )
        origin = cl.get("origin", [0.0, 0.0, 0.0])
        base["origin"] = _array(origin, file, "centre_line.origin", 3)
        for k in ("half_width_left", "half_width_right"):
            w = _array(data[k], file, k, n)
            if np.any(w <= 0):
                i = int(np.argmax(w <= 0))
                raise ConfigError("half-width must be positive", file=file, key=f"{k}[{i}]", found=float(w[i]))
            base[k] = w
        self._base = base
        variants = data["variants"]
        if not isinstance(variants, Mapping) or not variants:
            raise ConfigError("wrong type", file=file, key="variants", expected="a mapping of variant name to model")
        self.variants: dict[str, dict[str, Any]] = {}
        for name, spec in variants.items():
            key = f"variants.{name}"
            if not isinstance(spec, Mapping) or "model" not in spec:
                raise ConfigError(
                    "missing key", file=file, key=f"{key}.model", expected="flat_ribbon | variable_camber"
                )
            extra = {}
            for k, v in spec.items():
                extra[k] = v if k == "model" else _array(v, file, f"{key}.{k}", n)
            self.variants[str(name)] = extra
        landmarks = data.get("landmarks") or {}
        if not isinstance(landmarks, dict):
            raise ConfigError(
                "wrong type", file=file, key="landmarks", expected="a mapping of name to s (m)", found=landmarks
            )
        self.landmarks = {str(k): _number(v, file, f"landmarks.{k}") for k, v in landmarks.items()}
        self.reference = _reference(data.get("reference"), file)
        self.generator = data.get("generator")
        self._cache: dict[tuple[str, str, str], Any] = {}
        for name in self.variants:  # build each once: closure and model errors surface at load time
            self.surface(name)

    @staticmethod
    def _grid_turns(base: Mapping[str, Any]) -> float:
        from racesim.surfaces.road import grid_turns

        return float(grid_turns(base["theta"]))

    def _from_curvatures(self, cl: Mapping[str, Any], s: np.ndarray, file: str) -> dict[str, Any]:
        from racesim.surfaces.centreline import euler_from_curvatures

        n = len(s)
        omega = np.vstack([_array(cl[k], file, f"centre_line.{k}", n) for k in _OMEGA])
        start = tuple(_number(cl.get(k, 0.0), file, f"centre_line.{k}") for k in ("theta0", "mu0", "phi0"))
        e, end = euler_from_curvatures(s, omega, self.length, start)
        turns = (end[0] - start[0]) / (2 * math.pi)
        dphi = (end[2] - start[2]) / (2 * math.pi)
        if abs(turns - round(turns)) > 1e-4 or abs(end[1] - start[1]) > 1e-4 or abs(dphi - round(dphi)) > 1e-4:
            raise ConfigError(
                "the curvatures do not close the circuit",
                file=file,
                key="centre_line",
                expected="theta to wind by a whole turn and mu, phi to return to their start values",
                found=f"turns {turns:.6f}, mu {end[1] - start[1]:+.2e} rad, phi {end[2] - start[2]:+.2e} rad",
                has_found=True,
            )
        return {"theta": e[0], "mu": e[1], "phi": e[2], "turns": float(round(turns))}

    def surface(self, variant: str = "curved", direction: str = "forward", approximation: str = "exact") -> Any:
        """The road surface of ``variant`` run in ``direction`` with ``approximation`` ("exact" | "paper")."""
        if variant not in self.variants:
            raise ConfigError(
                "unknown surface variant",
                file=self.file,
                key="variants",
                expected=" or ".join(self.variants),
                found=variant,
            )
        if direction not in ("forward", "reverse"):
            raise ConfigError("bad direction", file=self.file, expected="forward or reverse", found=direction)
        if approximation not in ("exact", "paper"):
            raise ConfigError("bad approximation", file=self.file, expected="exact or paper", found=approximation)
        ck = (variant, direction, approximation)
        if ck not in self._cache:
            if direction != "forward" or approximation != "exact":
                surf = self.surface(variant)
                surf = surf.reversed() if direction == "reverse" else surf
                self._cache[ck] = surf.with_approximation(approximation)
            else:
                spec = self.variants[variant]
                key = f"variants.{variant}"
                cls = registry.resolve("surfaces", spec["model"], file=self.file, key=f"{key}.model")
                mapping = {**self._base, **{k: v for k, v in spec.items() if k != "model"}}
                mapping = {k: (tuple(v) if isinstance(v, np.ndarray) else v) for k, v in mapping.items()}
                try:
                    self._cache[ck] = cls.from_mapping(mapping, file=self.file, key="")
                except ConfigError as exc:
                    head = (exc.key or "").split(".")[0].split("[")[0]
                    if head in ("s", "theta", "mu", "phi", "turns", "origin"):
                        raise exc.at(self.file, "centre_line") from None
                    if head in ("a2", "a3", "a4"):
                        raise exc.at(self.file, key) from None
                    raise
        return self._cache[ck]


def load_track(path: str | Path) -> Track:
    """Read and validate a track file (ConfigError names the file and the key on any problem)."""
    data = check_schema(yamlio.load(path), str(path), "track")
    return Track(data, str(path))


def _turns(surface: Any, ds: float = 1.0, radius_limit: float = 1000.0) -> list[tuple[float, float, float]]:
    """Contiguous stretches with plan radius below ``radius_limit``: (start, end, min radius)."""
    s = np.arange(0.0, surface.length, ds)
    r = surface.plan_radius(s)
    inside = r < radius_limit
    if inside.all() or not inside.any():
        return [(0.0, surface.length, float(r.min()))]
    start = int(np.argmin(inside))  # a straight point: scan from there so no turn is split
    idx = (np.arange(len(s)) + start) % len(s)
    out, cur = [], []
    for i in idx:
        if inside[i]:
            cur.append(i)
        elif cur:
            out.append(cur)
            cur = []
    if cur:
        out.append(cur)
    return [(float(s[c[0]]), float(s[c[-1]]), float(r[c].min())) for c in out]


#: the published figures a track's ``reference:`` may hold (printed beside the computed ones by ``check``)
REFERENCE_KEYS = {
    "length_m": "track length, m",
    "outer_elevation_range_m": "elevation range of the outer (right) boundary, m",
    "inner_elevation_range_m": "elevation range of the inner (left) boundary, m",
    "camber_variation_deg": "camber variation across the width in the turns, deg",
    "lap_measured_s": "a measured lap time (Darlington: the paper's Table 1), s",
    "lap_industrial_s": "a lap time of an industrial multibody simulation, s",
    "lap_optimal_flat_s": "a published optimal lap time on the laterally flat surface, s",
    "lap_optimal_curved_s": "a published optimal lap time on the laterally curved surface, s",
}
#: the lap-time keys of ``reference:`` and the names results use for them
REFERENCE_LAPS = {"lap_measured_s": "measured", "lap_industrial_s": "industrial",
                  "lap_optimal_flat_s": "optimal_flat", "lap_optimal_curved_s": "optimal_curved"}  # fmt: skip


def _reference(data: Any, file: Any) -> dict[str, float]:
    """The ``reference:`` mapping: known keys, finite numbers (ConfigError naming the key otherwise)."""
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError("wrong type", file=file, key="reference", expected="a mapping of published figures",
                          found=data)  # fmt: skip
    out = {}
    for key, value in data.items():
        if key not in REFERENCE_KEYS:
            raise ConfigError("unknown key" + close_matches(str(key), list(REFERENCE_KEYS)), file=file,
                              key=f"reference.{key}", expected="one of: " + ", ".join(REFERENCE_KEYS))  # fmt: skip
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ConfigError("bad value", file=file, key=f"reference.{key}", expected=f"a finite number ({REFERENCE_KEYS[key]})",
                              found=value)  # fmt: skip
        out[key] = float(value)
    return out


def reference_laps(track: Track) -> dict[str, float]:
    """The published lap times of the track's ``reference:`` (s), by case: ``measured``, ``industrial``,
    ``optimal_flat``, ``optimal_curved`` (those the file gives; none for most tracks)."""
    return {name: track.reference[key] for key, name in REFERENCE_LAPS.items() if key in track.reference}


def track_summary(track: Track) -> dict[str, Any]:
    """Closure, length, turns (min radius, mid-turn banking), camber variation, boundary elevations."""
    from racesim.surfaces.darlington import boundary_ranges, camber_variation
    from racesim.surfaces.road import heading_turns, winding_sense

    ref = track.reference
    out: dict[str, Any] = {"kind": "track", "name": track.name, "file": track.file}
    first = next(iter(track.variants))
    surf0 = track.surface("curved" if "curved" in track.variants else first)
    gap = float(np.linalg.norm(surf0.closure_error()))
    turns = heading_turns(surf0)
    out["length"] = f"{track.length:.3f} m" + (f" (paper {ref['length_m']} m)" if "length_m" in ref else "")
    out["grid"] = f"{len(surf0.centre.s)} points, step {track.length / len(surf0.centre.s):.3f} m"
    out["variants"] = ", ".join(f"{k} ({v['model']})" for k, v in track.variants.items())
    out["closure"] = (
        f"|x_C(L) - x_C(0)| = {gap:.2e} m (limit 0.01 m); heading turns {turns:+.12f} ({winding_sense(turns)})"
    )
    for k, (a, b, rmin) in enumerate(_turns(surf0), 1):
        mid = 0.5 * (a + b)
        bank = float(surf0.lateral_slope_deg(mid, 0.0)[0])
        out[f"turn {k}"] = f"s {a:.0f}-{b:.0f} m, min plan radius {rmin:.1f} m, banking at s={mid:.0f} m {bank:.2f} deg"
    for name, s in track.landmarks.items():
        bank = float(surf0.lateral_slope_deg(s, 0.0)[0])
        r = float(surf0.plan_radius(s)[0])
        radius = f"plan radius {r:.0f} m" if r < 1e5 else "straight"
        out[f"landmark {name}"] = f"s={s:.0f} m: banking {bank:.2f} deg, {radius}"
    for variant in track.variants:
        surf = track.surface(variant)
        o, i = boundary_ranges(surf)
        po = f" (paper {ref['outer_elevation_range_m']} m)" if "outer_elevation_range_m" in ref else ""
        pi_ = f" (paper {ref['inner_elevation_range_m']} m)" if "inner_elevation_range_m" in ref else ""
        out[f"{variant} elevation range"] = f"outer/right boundary {o:.2f} m{po}, inner/left boundary {i:.2f} m{pi_}"
        for name, s in track.landmarks.items():
            if name.startswith("Turn") and "-" not in name and "tight" not in name:
                out[f"{variant} camber variation {name}"] = (
                    f"{camber_variation(surf, s):.2f} deg across the width at s={s:.0f} m"
                    + (" (paper ~10 deg)" if variant == "curved" and "camber_variation_deg" in ref else "")
                )
    return out
