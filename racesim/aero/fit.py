"""Least-squares fit of the polynomial aero map to wind-tunnel data (paper Appendix 3, (A1)-(A6)).

Symbols: ``k`` samples, ``q = 35`` monomials, ``Phi`` (k x q) the design matrix (A2) in the
normalised inputs ``z = (x - c) / s``, ``f`` one measured coefficient (k-vector), ``p`` its
monomial coefficients, ``e = f - Phi p`` (A3).

Conditioning: ride heights are O(0.05 m) and angles O(0.05 rad), so raw cubic monomials span
about five decades; the fitter centres and scales each input to [-1, 1] over the data
(``c`` = mid-range, ``s`` = half-range) and stores ``c`` and ``s`` with the coefficients
(:class:`~racesim.aero.polynomial.PolynomialAeroParams`), so the stored map evaluates the fit
exactly. ``p_opt = (Phi^T Phi)^{-1} Phi^T f`` (A5) is computed with a QR factorisation
``Phi = Q R`` (same solution, no squared condition number), and the residual norm (A6)
``sqrt(f^T (I - Phi (Phi^T Phi)^{-1} Phi^T) f)`` as ``||f - Q Q^T f||``, the projection
(A6) names. The paper calls (A6) the "RMS estimation error"; it is the 2-norm of ``e``. We
report both the norm (A6) and the RMS ``||e||_2 / sqrt(k)``.

CSV input: columns ``front_ride_height_m, rear_ride_height_m, roll_rad, sideslip_rad`` and
``CD_x, CD_y, CD_z, CM_x, CM_y, CM_z`` (any order, other columns ignored), read with
:mod:`racesim.io.csvio`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from racesim.aero.polynomial import COEFFICIENTS, PolynomialAero, PolynomialAeroParams, design_matrix, exponents
from racesim.core.errors import ConfigError
from racesim.io import csvio

#: CSV column names of the inputs and outputs.
INPUT_COLUMNS: tuple[str, ...] = ("front_ride_height_m", "rear_ride_height_m", "roll_rad", "sideslip_rad")
OUTPUT_COLUMNS: tuple[str, ...] = ("CD_x", "CD_y", "CD_z", "CM_x", "CM_y", "CM_z")


@attrs.frozen
class PolynomialFit:
    """One fitted coefficient: monomial coefficients ``p``, residual norm (A6) and RMS."""

    coefficients: tuple[float, ...]
    residual_norm: float
    rms: float


@attrs.frozen
class AeroFit:
    """The six fits, the normalisation used and the sample count."""

    offset: tuple[float, ...]
    scale: tuple[float, ...]
    fits: dict[str, PolynomialFit] = attrs.field(eq=False)
    samples: int

    def params(self, rho: float = 1.156, area: float = 2.24, moment_arm: float = 2.794) -> PolynomialAeroParams:
        """The map as parameters (Table A2 ``rho, A_f, M_arm`` by default)."""
        return PolynomialAeroParams(
            **{name: self.fits[name].coefficients for name in COEFFICIENTS},
            rho=rho,
            area=area,
            moment_arm=moment_arm,
            input_offset=self.offset,
            input_scale=self.scale,
            fit_rms=tuple(self.fits[name].rms for name in COEFFICIENTS),
            fit_samples=self.samples,
            min_front_ride_height=self.offset[0] - self.scale[0],  # the lowest splitter height sampled
        )

    def aero(self, **kwargs: Any) -> PolynomialAero:
        return PolynomialAero(self.params(**kwargs))


def normalisation(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mid-range offsets and half-range scales of each column of ``x`` (scale 1 for a constant column)."""
    lo, hi = x.min(axis=0), x.max(axis=0)
    offset = 0.5 * (lo + hi)
    scale = 0.5 * (hi - lo)
    scale = np.where(scale > 0, scale, 1.0)
    return offset, scale


def fit_polynomial(z: np.ndarray, f: np.ndarray) -> PolynomialFit:
    """Least-squares monomial coefficients (A5) and residual norm (A6) for normalised inputs ``z``."""
    phi = design_matrix(z)
    k, q = phi.shape
    if k < q:
        raise ConfigError(f"too few samples for a {q}-term polynomial", expected=f">= {q} samples", found=k)
    Q, R = np.linalg.qr(phi)  # (A5) via QR
    diag = np.abs(np.diag(R))
    if diag.min() <= 1e-12 * diag.max():
        raise ConfigError(
            "the samples do not determine the polynomial (rank-deficient design: vary every input "
            "over at least four distinct values)"
        )
    p = np.linalg.solve(R, Q.T @ f)
    projected = f - Q @ (Q.T @ f)  # (I - Phi (Phi^T Phi)^-1 Phi^T) f
    norm = float(np.sqrt(projected @ projected))  # (A6)
    return PolynomialFit(coefficients=tuple(float(v) for v in p), residual_norm=norm, rms=norm / np.sqrt(k))


def fit_aero(
    inputs: np.ndarray,
    outputs: np.ndarray,
    *,
    offset: Sequence[float] | None = None,
    scale: Sequence[float] | None = None,
) -> AeroFit:
    """Fit the six coefficients: ``inputs`` (k x 4: f_rh m, r_rh m, roll rad, side-slip rad), ``outputs`` (k x 6).

    ``offset``/``scale`` override the automatic normalisation (``offset=0, scale=1`` fits raw monomials).
    """
    x = np.asarray(inputs, dtype=float)
    y = np.asarray(outputs, dtype=float)
    if x.ndim != 2 or x.shape[1] != 4 or y.shape != (x.shape[0], 6):
        raise ValueError("inputs must be k x 4 and outputs k x 6")
    auto_off, auto_scale = normalisation(x)
    off = auto_off if offset is None else np.asarray(offset, dtype=float)
    sc = auto_scale if scale is None else np.asarray(scale, dtype=float)
    z = (x - off) / sc
    fits = {name: fit_polynomial(z, y[:, j]) for j, name in enumerate(COEFFICIENTS)}
    return AeroFit(
        offset=tuple(float(v) for v in off), scale=tuple(float(v) for v in sc), fits=fits, samples=int(x.shape[0])
    )


def read_wind_tunnel(path: str | Path) -> tuple[np.ndarray, np.ndarray, csvio.CsvTable]:
    """Inputs (k x 4), outputs (k x 6) and the table of a wind-tunnel CSV (format in the module docstring)."""
    table = csvio.read_csv(path, required=INPUT_COLUMNS + OUTPUT_COLUMNS)
    x = np.column_stack([table.column(c) for c in INPUT_COLUMNS])
    y = np.column_stack([table.column(c) for c in OUTPUT_COLUMNS])
    if table.rows < len(exponents()):
        raise ConfigError(
            f"too few samples for a {len(exponents())}-term polynomial", file=path, found=table.rows, expected=">= 35"
        )
    return x, y, table


def fit_csv(path: str | Path) -> tuple[AeroFit, csvio.CsvTable]:
    """Read a wind-tunnel CSV and fit it."""
    x, y, table = read_wind_tunnel(path)
    try:
        return fit_aero(x, y), table
    except ConfigError as exc:
        raise exc.at(file=path) from None
