"""Track-file mapping of a fit (the layout of :mod:`racesim.track`, as ``tracks/darlington.yaml``).

The fitted node values become the grid ``s_k = k h`` (``k = 0..N-1``, ``L = N h``) with
``theta, mu, phi`` (theta unwrapped, ``turns`` the winding), ``origin = x_C(0)``, the half-widths
and, for the curved variant, ``a2, a3, a4`` (eq. 40). The ``flat`` variant is always written;
``curved`` when the fit was curved.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from racesim.fitting.ocp import FitOptions, FitResult

_OPTION_KEYS = ("step", "surface", "w_centre", "w_edge", "w_cloud", "reg_euler", "reg_bank", "reg_width")
_OPTION_KEYS += ("reg_camber", "ridge_camber", "huber_delta", "reproject")


def _r(v: np.ndarray) -> list[float]:
    return [float(f"{x:.12g}") for x in np.asarray(v, float)]


def track_mapping(res: FitResult, opt: FitOptions, *, name: str, source: dict[str, Any]) -> dict[str, Any]:
    """The track-file mapping (schema_version 1) of ``res``."""
    s = np.arange(res.n) * res.h
    variants: dict[str, Any] = {"flat": {"model": "flat_ribbon"}}
    if opt.surface == "curved":
        variants["curved"] = {"model": "variable_camber", "a2": _r(res.a[0]), "a3": _r(res.a[1]), "a4": _r(res.a[2])}
    return {
        "schema_version": 1,
        "name": name,
        "description": "fitted to survey data by 'racesim fit-track' (racesim.fitting.ocp)",
        "length": float(f"{res.length:.12g}"),
        "centre_line": {
            "s": _r(s),
            "theta": _r(res.theta),
            "mu": _r(res.mu),
            "phi": _r(res.phi),
            "turns": float(res.turns),
            "origin": _r(res.p[0]),
        },
        "half_width_left": _r(res.wl),
        "half_width_right": _r(res.wr),
        "variants": variants,
        "generator": {
            "module": "racesim.fitting",
            **source,
            "options": {k: getattr(opt, k) for k in _OPTION_KEYS},
            "ipopt": {"status": res.status, "iterations": res.iterations},
        },
    }
