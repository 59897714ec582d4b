"""Synthetic oval generator; its default spec is the synthetic Darlington Raceway (MODEL_NOTES §8).

The LiDAR survey of the paper is not public. This module builds a closed, anticlockwise oval from
published facts and writes it as a track file with a ``flat`` and a ``curved`` variant::

    python -m racesim.surfaces.darlington tracks/darlington.yaml

Construction (all profiles are smooth steps ``S(x) = x^4 (35 - 84 x + 70 x^2 - 20 x^3)``, C3):

* Layout in s (m), s = 0 mid front straight: front straight (half each side of s = 0), turn
  complex 1–2 of length ``turn12_length``, back straight ``back_straight``, turn complex 3–4 of
  ``turn34_length``; the front straight takes the rest of ``length``.
* Plan-view curvature ``kappa(s) = -theta'(s)`` (left turns): in 1–2 a clothoid-like ramp of
  length ``r12`` up to ``1/radius12``, a plateau and a ramp down of length ``r12``; in 3–4 a ramp
  of length ``ramp34_in`` up to ``1/radius3_entry``, the Turn 3 tightening to ``1/radius34`` over
  ``tighten_width`` centred at ``tighten_at``, an easing to ``1/radius4`` at ``ease_at`` and an exit
  ramp ``r34``. The stated radii do not close the lap on their own, so ``r12``, ``r34`` and
  ``back_straight`` are solved for (Gauss–Newton) so that ``x_C(L) = x_C(0)`` and ``theta`` turns
  exactly once (``kappa`` is finally scaled by ``2 pi / integral``, a change of order 1e-12).
* Banking ``-phi(s)``: ``bank_front`` / ``bank_back`` on the straights, ``bank12`` / ``bank34`` in
  the turns, following the turn's curvature ramps.
* Elevation of the centre line ``h(s) = rise12 W12(s) + rise34 W34(s)`` (``W`` the turn windows),
  ``mu = asin(h')``; ``rise12, rise34`` are fitted (least squares) to the paper's elevation
  ranges of the outer (4.49 m) and inner (1.31 m) boundaries. Both cannot be met at once with a
  15 m width and the stated banks: their sum is set by ``w (sin bank_turn - sin bank_straight)``
  on both edges plus the camber lift (about 6.3 m here against the paper's 5.80 m), whatever the
  rise; the fit splits the difference (about +0.2 m on each).
* Camber (curved variant): in Turn 2 and Turn 4 windows, ``d_n m = -c (w^2 n + n^3)`` (w the
  half-width), i.e. ``a2 = -c w^2 / 2, a3 = 0, a4 = -c/4``: the slope grows monotonically
  toward the outside (``d_nn m = -c (w^2 + 3 n^2) < 0``) and its departure from the centre-line
  bank is odd in ``n``, so the flat variant is the cross-section's mean plane: the inside half of
  the curved road is flatter than the flat road and the outside half steeper (the paper's Fig. 5
  and its Table 1, where the flat road is not the slower one); ``c`` is solved so that the lateral
  slope at mid-Turn 2 varies by ``camber_variation_deg`` across the width.

Symbols: ``s`` (m), ``kappa`` plan curvature (1/m), ``h`` elevation (m, up), ``w`` half-width (m).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

import attrs
import numpy as np
from scipy.optimize import brentq, least_squares

from racesim.io import yamlio

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


def smooth_step(x: np.ndarray) -> np.ndarray:
    """``S(x)``: 0 for x <= 0, 1 for x >= 1, C3."""
    x = np.clip(x, 0.0, 1.0)
    return x**4 * (35 - 84 * x + 70 * x**2 - 20 * x**3)


def smooth_step_rate(x: np.ndarray) -> np.ndarray:
    """``dS/dx = 140 x^3 (1 - x)^3`` inside (0, 1), else 0."""
    x = np.clip(x, 0.0, 1.0)
    return 140 * x**3 * (1 - x) ** 3


def window(s: np.ndarray, a: float, b: float, r_in: float, r_out: float) -> np.ndarray:
    """1 on ``[a + r_in, b - r_out]``, 0 outside ``[a, b]``, smooth ramps between."""
    return smooth_step((s - a) / r_in) - smooth_step((s - (b - r_out)) / r_out)


def window_rate(s: np.ndarray, a: float, b: float, r_in: float, r_out: float) -> np.ndarray:
    return smooth_step_rate((s - a) / r_in) / r_in - smooth_step_rate((s - (b - r_out)) / r_out) / r_out


@attrs.frozen
class OvalSpec:
    """Parameters of a synthetic oval (defaults: Darlington, MODEL_NOTES §8). Lengths m, angles deg."""

    name: str = "Darlington Raceway (synthetic)"
    length: float = 2095.0
    ds: float = 2.5
    half_width: float = 7.5
    turn12_length: float = 690.0
    turn34_length: float = 660.0
    back_straight: float = 375.0
    radius12: float = 183.0
    ramp12: float = 110.0
    radius3_entry: float = 190.0
    radius34: float = 160.0
    radius4: float = 172.0
    ramp34_in: float = 60.0
    ramp34: float = 150.0
    tighten_at: float = 1300.0
    tighten_width: float = 60.0
    ease_at: float = 1560.0
    ease_width: float = 80.0
    bank_front: float = 3.0
    bank_back: float = 2.0
    bank12: float = 25.0
    bank34: float = 23.0
    rise12: float = 1.5
    rise34: float = 1.5
    camber_windows: tuple[tuple[float, float], ...] = ((600.0, 800.0), (1600.0, 1800.0))
    camber_ramp: float = 40.0
    camber_variation_deg: float = 10.0
    target_outer_range: float = 4.49
    target_inner_range: float = 1.31


@attrs.frozen
class Layout:
    r12: float
    r34: float
    back: float
    spec: OvalSpec

    @property
    def front(self) -> float:
        sp = self.spec
        return sp.length - sp.turn12_length - sp.turn34_length - self.back

    @property
    def t12(self) -> tuple[float, float]:
        a = self.front / 2
        return a, a + self.spec.turn12_length

    @property
    def t34(self) -> tuple[float, float]:
        a = self.t12[1] + self.back
        return a, a + self.spec.turn34_length

    def kappa(self, s: np.ndarray) -> np.ndarray:
        sp = self.spec
        a, b = self.t12
        k12 = window(s, a, b, self.r12, self.r12) / sp.radius12
        a, b = self.t34
        shape = window(s, a, b, sp.ramp34_in, self.r34)
        tight = smooth_step((s - sp.tighten_at + sp.tighten_width / 2) / sp.tighten_width)
        ease = smooth_step((s - sp.ease_at + sp.ease_width / 2) / sp.ease_width)
        k = 1 / sp.radius3_entry + tight * (1 / sp.radius34 - 1 / sp.radius3_entry)
        k = k + ease * (1 / sp.radius4 - 1 / sp.radius34)
        return k12 + shape * k

    def windows(self, s: np.ndarray, rate: bool = False) -> tuple[np.ndarray, np.ndarray]:
        f = window_rate if rate else window
        return f(s, *self.t12, self.r12, self.r12), f(s, *self.t34, self.spec.ramp34_in, self.r34)


def _cumulative(f: Any, grid: np.ndarray) -> np.ndarray:
    """Integral of ``f`` from 0 to each grid point (8-point Gauss–Legendre per interval)."""
    a, b = grid[:-1], grid[1:]
    pts = 0.5 * (a + b)[:, None] + 0.5 * (b - a)[:, None] * _GL_X[None, :]
    pieces = 0.5 * (b - a) * (f(pts.ravel()).reshape(pts.shape) @ _GL_W)
    return np.r_[0.0, np.cumsum(pieces)]


def _profiles(lay: Layout, rise: tuple[float, float], camber_c: float, s: np.ndarray) -> dict[str, np.ndarray]:
    sp = lay.spec
    grid = np.append(s, sp.length)
    total = _cumulative(lay.kappa, grid)
    scale = 2 * math.pi / total[-1]
    theta = -scale * total[:-1]
    w12, w34 = lay.windows(s)
    d12, d34 = lay.windows(s, rate=True)
    h_rate = rise[0] * d12 + rise[1] * d34
    mu = np.arcsin(h_rate)
    mid12 = 0.5 * sum(lay.t12)
    mid34 = 0.5 * sum(lay.t34)
    base = np.where((s > mid12) & (s < mid34), sp.bank_back, sp.bank_front)
    bank = base + w12 * (sp.bank12 - base) + w34 * (sp.bank34 - base)
    phi = -np.radians(bank)
    cam = np.zeros_like(s)
    for a, b in sp.camber_windows:
        cam += window(s, a - sp.camber_ramp, b + sp.camber_ramp, 2 * sp.camber_ramp, 2 * sp.camber_ramp)
    w = sp.half_width
    c = camber_c * cam
    return {
        "theta": theta,
        "mu": mu,
        "phi": phi,
        "a2": -0.5 * c * w * w,
        "a3": 0.0 * c,
        "a4": -c / 4,
    }


def _params_mapping(sp: OvalSpec, s: np.ndarray, prof: dict[str, np.ndarray]) -> dict[str, Any]:
    w = np.full_like(s, sp.half_width)
    return {
        "length": sp.length,
        "s": s,
        "theta": prof["theta"],
        "mu": prof["mu"],
        "phi": prof["phi"],
        "half_width_left": w,
        "half_width_right": w,
        "turns": -1.0,
        "a2": prof["a2"],
        "a3": prof["a3"],
        "a4": prof["a4"],
    }


def _surface(sp: OvalSpec, s: np.ndarray, prof: dict[str, np.ndarray], curved: bool = True) -> Any:
    from racesim.surfaces.camber import VariableCamber
    from racesim.surfaces.ribbon import FlatRibbon
    from racesim.surfaces.road import CamberParams, RibbonParams

    data = _params_mapping(sp, s, prof)
    if not curved:
        for k in ("a2", "a3", "a4"):
            data.pop(k)
    cls, P = (VariableCamber, CamberParams) if curved else (FlatRibbon, RibbonParams)
    data = {k: (tuple(map(float, v)) if isinstance(v, np.ndarray) else v) for k, v in data.items()}
    surf = object.__new__(cls)
    # skip the closure check while solving: build via the normal constructor with a huge tolerance
    surf.CLOSURE_TOL = math.inf
    cls.__init__(surf, P(**data))
    return surf


def boundary_ranges(surface: Any, ds: float = 1.0) -> tuple[float, float]:
    """Elevation ranges (m) of the right (outer) and left (inner) boundaries over the lap."""
    s = np.arange(0.0, surface.length, ds)
    out = -surface.position(s, surface.half_width_right(s))[:, 2]
    inn = -surface.position(s, -surface.half_width_left(s))[:, 2]
    return float(np.ptp(out)), float(np.ptp(inn))


def camber_variation(surface: Any, s: float) -> float:
    """Lateral-slope difference (deg) between the right (outer) and left (inner) boundary at ``s``."""
    wl, wr = float(surface.half_width_left(s)), float(surface.half_width_right(s))
    v = surface.lateral_slope_deg(np.array([s, s]), np.array([-wl, wr]))
    return float(v[1] - v[0])


def generate(spec: OvalSpec | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
    """Solve the oval; returns the track-file mapping and a report of the solved quantities."""
    sp = spec or OvalSpec()
    n = round(sp.length / sp.ds)
    s = np.arange(n) * (sp.length / n)
    rise = (sp.rise12, sp.rise34)
    cam_c = 0.0
    x = np.array([sp.ramp12, sp.ramp34, sp.back_straight])
    for _ in range(3):

        def closure(p: np.ndarray, rise: tuple[float, float] = rise) -> np.ndarray:
            lay = Layout(*p, spec=sp)
            surf = _surface(sp, s, _profiles(lay, rise, 0.0, s), curved=False)
            total = _cumulative(lay.kappa, np.append(s, sp.length))[-1]
            return np.r_[surf.closure_error()[:2], 1e3 * (total - 2 * math.pi)]

        x = least_squares(closure, x, xtol=1e-15, ftol=1e-15, gtol=1e-15).x
        lay = Layout(*x, spec=sp)

        def variation(c: float, lay: Layout = lay, rise: tuple[float, float] = rise) -> float:
            surf = _surface(sp, s, _profiles(lay, rise, c, s))
            mid = 0.5 * sum(sp.camber_windows[0])
            return camber_variation(surf, mid) - sp.camber_variation_deg

        cam_c = brentq(variation, 0.0, 1e-3, xtol=1e-14)

        def ranges(r: np.ndarray, lay: Layout = lay, cam_c: float = cam_c) -> np.ndarray:
            surf = _surface(sp, s, _profiles(lay, (r[0], r[1]), cam_c, s))
            out, inn = boundary_ranges(surf, ds=2.5)
            return np.array([out - sp.target_outer_range, inn - sp.target_inner_range])

        rise = tuple(least_squares(ranges, np.array(rise), diff_step=1e-3).x)
    x = least_squares(closure, x, xtol=1e-15, ftol=1e-15, gtol=1e-15, kwargs={"rise": rise}).x
    lay = Layout(*x, spec=sp)
    prof = _profiles(lay, rise, cam_c, s)
    curved = _surface(sp, s, prof)
    data = _params_mapping(sp, s, prof)
    centre = {k: data[k] for k in ("s", "theta", "mu", "phi")}
    centre.update({"turns": -1.0, "origin": [0.0, 0.0, 0.0]})
    track = {
        "schema_version": 1,
        "name": sp.name,
        "length": sp.length,
        "centre_line": centre,
        "half_width_left": data["half_width_left"],
        "half_width_right": data["half_width_right"],
        "variants": {
            "flat": {"model": "flat_ribbon"},
            "curved": {"model": "variable_camber", "a2": data["a2"], "a3": data["a3"], "a4": data["a4"]},
        },
        "landmarks": {
            "Turn 1-2 mid": round(0.5 * sum(lay.t12), 1),
            "Turn 2": 0.5 * sum(sp.camber_windows[0]),
            "Turn 3 tightening": sp.tighten_at,
            "Turn 3-4 mid": round(0.5 * sum(lay.t34), 1),
            "Turn 4": 0.5 * sum(sp.camber_windows[1]),
            "front straight": 0.0,
            "back straight": round(lay.t12[1] + 0.5 * lay.back, 1),
        },
        "reference": {
            "length_m": 2095.0,
            "outer_elevation_range_m": sp.target_outer_range,
            "inner_elevation_range_m": sp.target_inner_range,
            "camber_variation_deg": sp.camber_variation_deg,
            # the paper's Table 1 (s)
            "lap_measured_s": 30.60,
            "lap_industrial_s": 29.78,
            "lap_optimal_flat_s": 30.48,
            "lap_optimal_curved_s": 30.63,
        },
        "generator": {
            "module": "racesim.surfaces.darlington",
            "spec": {k: (list(map(list, v)) if k == "camber_windows" else v) for k, v in attrs.asdict(sp).items()},
            "solved": {
                "ramp12_m": float(lay.r12),
                "ramp34_m": float(lay.r34),
                "back_straight_m": float(lay.back),
                "front_straight_m": float(lay.front),
                "rise12_m": float(rise[0]),
                "rise34_m": float(rise[1]),
                "camber_c_per_m3": float(cam_c),
            },
        },
    }
    out, inn = boundary_ranges(curved)
    report = {"closure_m": float(np.linalg.norm(curved.closure_error())), "outer_range_m": out, "inner_range_m": inn}
    report.update(track["generator"]["solved"])
    return track, report


HEADER = (
    "# Synthetic Darlington Raceway (the paper's LiDAR survey is not public), generated by\n"
    "#   python -m racesim.surfaces.darlington tracks/darlington.yaml\n"
    "# from the facts of MODEL_NOTES §8. Inertial axes z DOWN; n positive to the right; angles rad.\n"
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("output", nargs="?", default="tracks/darlington.yaml")
    args = ap.parse_args(argv)
    track, report = generate()

    def rounded(v: Any) -> Any:
        if isinstance(v, np.ndarray):
            return [float(f"{x:.15g}") for x in v]
        if isinstance(v, dict):
            return {k: rounded(x) for k, x in v.items()}
        return v

    yamlio.dump(Path(args.output), rounded(track), header=HEADER)
    for k, v in report.items():
        print(f"{k}: {v:.6g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
