"""Tyre rig: sweep slip and load, plot force curves and the friction ellipse.

Loads are signed (negative in contact). For a :class:`~racesim.tyres.perantoni.PerantoniTyre`
the default loads are its two table loads ``F_z1, F_z2`` and their mean; any other tyre gets
-3, -6 and -9 kN.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import attrs
import casadi as ca
import numpy as np

from racesim.rigs import pyplot, save_figure
from racesim.tyres.base import Tyre


def tyre_function(tyre: Tyre) -> ca.Function:
    """``tyre(kappa, alpha, fz) -> (fx, fy)`` as a CasADi Function of scalars."""
    k, a, fz = ca.SX.sym("kappa"), ca.SX.sym("alpha"), ca.SX.sym("fz")
    f = tyre.forces(k, a, fz)
    return ca.Function("tyre", [k, a, fz], [f.fx, f.fy], ["kappa", "alpha", "fz"], ["fx", "fy"])


def _forces(tyre: Tyre, kappa: np.ndarray, alpha: np.ndarray, fz: float) -> tuple[np.ndarray, np.ndarray]:
    k, a = np.broadcast_arrays(np.asarray(kappa, dtype=float), np.asarray(alpha, dtype=float))
    fn = tyre_function(tyre).map(k.size)
    fx, fy = fn(k.ravel()[None, :], a.ravel()[None, :], np.full((1, k.size), fz))
    return np.asarray(fx.full()).reshape(k.shape), np.asarray(fy.full()).reshape(k.shape)


def default_loads(tyre: Tyre) -> tuple[float, ...]:
    p = tyre.params
    if hasattr(p, "fz1") and hasattr(p, "fz2"):
        return (float(p.fz1), 0.5 * float(p.fz1 + p.fz2), float(p.fz2))
    return (-3000.0, -6000.0, -9000.0)


@attrs.frozen
class TyreSweep:
    """Pure-slip curves (one row per load) and combined-slip force clouds."""

    loads: tuple[float, ...]
    kappa: np.ndarray = attrs.field(eq=False)
    alpha: np.ndarray = attrs.field(eq=False)
    fx_pure: np.ndarray = attrs.field(eq=False)  # (loads, kappa)
    fy_pure: np.ndarray = attrs.field(eq=False)  # (loads, alpha)
    fx_combined: np.ndarray = attrs.field(eq=False)  # (loads, alpha, kappa)
    fy_combined: np.ndarray = attrs.field(eq=False)


def sweep(
    tyre: Tyre,
    loads: Sequence[float] | None = None,
    kappa_max: float = 0.25,
    alpha_max: float = 0.25,
    n: int = 201,
    n_combined: int = 41,
) -> TyreSweep:
    """Forces over ``kappa in [-kappa_max, kappa_max]``, ``alpha in [-alpha_max, alpha_max]`` at each load."""
    loads = tuple(float(v) for v in (loads if loads is not None else default_loads(tyre)))
    kappa = np.linspace(-kappa_max, kappa_max, n)
    alpha = np.linspace(-alpha_max, alpha_max, n)
    kc, ac = np.meshgrid(np.linspace(-kappa_max, kappa_max, n_combined), np.linspace(-alpha_max, alpha_max, n_combined))
    fxp, fyp, fxc, fyc = [], [], [], []
    for fz in loads:
        fxp.append(_forces(tyre, kappa, 0.0 * kappa, fz)[0])
        fyp.append(_forces(tyre, 0.0 * alpha, alpha, fz)[1])
        fx, fy = _forces(tyre, kc, ac, fz)
        fxc.append(fx)
        fyc.append(fy)
    return TyreSweep(loads, kappa, alpha, np.array(fxp), np.array(fyp), np.array(fxc), np.array(fyc))


def plot(tyre: Tyre, out_dir: str | Path, name: str = "tyre", loads: Sequence[float] | None = None) -> list[Path]:
    """Write ``NAME_curves.png`` (pure-slip force curves) and ``NAME_ellipse.png`` (combined slip)."""
    s = sweep(tyre, loads)
    plt = pyplot()
    out = Path(out_dir)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for i, fz in enumerate(s.loads):
        ax1.plot(s.kappa, s.fx_pure[i] / 1e3, label=f"F_z = {fz / 1e3:.2f} kN")
        ax2.plot(np.degrees(s.alpha), s.fy_pure[i] / 1e3, label=f"F_z = {fz / 1e3:.2f} kN")
    ax1.set(xlabel="slip ratio kappa (-)", ylabel="F_x (kN)", title=f"{name}: longitudinal, pure slip")
    ax2.set(xlabel="slip angle alpha (deg)", ylabel="F_y (kN)", title=f"{name}: lateral, pure slip")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    paths = [save_figure(fig, out / f"{name}_curves.png")]
    fig, ax = plt.subplots(figsize=(5.5, 5))
    c = getattr(tyre, "coefficients", None)
    for i, fz in enumerate(s.loads):
        line = ax.plot(s.fx_combined[i].ravel() / 1e3, s.fy_combined[i].ravel() / 1e3, ".", ms=1.5)[0]
        if c is not None:
            co = c(fz)
            t = np.linspace(0, 2 * np.pi, 200)
            ax.plot(
                float(co["mu_x"]) * abs(fz) * np.cos(t) / 1e3,
                float(co["mu_y"]) * abs(fz) * np.sin(t) / 1e3,
                "-",
                color=line.get_color(),
                label=f"friction ellipse, F_z = {fz / 1e3:.2f} kN",
            )
    ax.set(xlabel="F_x (kN)", ylabel="F_y (kN)", title=f"{name}: combined slip", aspect="equal")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    paths.append(save_figure(fig, out / f"{name}_ellipse.png"))
    return paths
