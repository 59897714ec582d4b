"""Aero rig: the six coefficients over the ride-height range, and forces at a speed.

Works for any :class:`~racesim.aero.base.Aero`. The default ranges are the synthetic tunnel's
(splitter 15-60 mm, rear 90-150 mm); a fitted polynomial map supplies its own fit range.
"""

from __future__ import annotations

from pathlib import Path

import attrs
import casadi as ca
import numpy as np

from racesim.aero.base import Aero
from racesim.aero.polynomial import COEFFICIENTS
from racesim.rigs import pyplot, save_figure

FRONT_RANGE, REAR_RANGE = (0.015, 0.060), (0.090, 0.150)


def aero_function(aero: Aero) -> ca.Function:
    """``aero(u, f_rh, r_rh, phi, beta) -> (coefficients[6], loads[6])`` as a CasADi Function of scalars."""
    u, f, r, phi, beta = (ca.SX.sym(n) for n in ("u", "f_rh", "r_rh", "phi", "beta"))
    ld = aero.loads(u, f, r, phi, beta)
    c = ld.coefficients
    coeffs = ca.vertcat(*[getattr(c, n) for n in COEFFICIENTS])
    loads = ca.vertcat(ld.f_ax, ld.f_ay, ld.f_az, ld.m_ax, ld.m_ay, ld.m_az)
    return ca.Function(
        "aero", [u, f, r, phi, beta], [coeffs, loads], ["u", "f_rh", "r_rh", "phi", "beta"], ["c", "loads"]
    )


def evaluate(aero: Aero, speed, front, rear, roll, sideslip) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients and loads (each shape (6, N)) at N broadcast operating points."""
    args = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (speed, front, rear, roll, sideslip)))
    n = args[0].size
    fn = aero_function(aero).map(n)
    c, ld = fn(*(a.ravel()[None, :] for a in args))
    return np.asarray(c.full()), np.asarray(ld.full())


def ranges(aero: Aero) -> tuple[tuple[float, float], tuple[float, float]]:
    fit_range = getattr(aero, "fit_range", None)
    if fit_range is not None:
        r = fit_range()
        return r[0], r[1]
    return FRONT_RANGE, REAR_RANGE


@attrs.frozen
class AeroSweep:
    """Coefficients over a (front, rear) ride-height grid at zero roll and side-slip."""

    front: np.ndarray = attrs.field(eq=False)  # (n,)
    rear: np.ndarray = attrs.field(eq=False)  # (m,)
    coefficients: np.ndarray = attrs.field(eq=False)  # (6, m, n)


def sweep(aero: Aero, n: int = 46, m: int = 31) -> AeroSweep:
    (f0, f1), (r0, r1) = ranges(aero)
    front, rear = np.linspace(f0, f1, n), np.linspace(r0, r1, m)
    F, R = np.meshgrid(front, rear)
    c, _ = evaluate(aero, 1.0, F, R, 0.0, 0.0)
    return AeroSweep(front, rear, c.reshape(6, m, n))


def plot(aero: Aero, out_dir: str | Path, name: str = "aero", speed: float = 70.0) -> list[Path]:
    """Write ``NAME_coefficients.png`` (six coefficients vs ride heights) and ``NAME_forces.png``
    (drag, downforce and front share at ``speed``, side force and yaw moment vs side-slip)."""
    s = sweep(aero)
    plt = pyplot()
    out = Path(out_dir)
    fig, axes = plt.subplots(2, 3, figsize=(13, 7))
    rear_pick = np.linspace(0, len(s.rear) - 1, 4).astype(int)
    for j, (ax, cname) in enumerate(zip(axes.ravel(), COEFFICIENTS)):
        for i in rear_pick:
            ax.plot(s.front * 1e3, s.coefficients[j, i], label=f"r_rh {s.rear[i] * 1e3:.0f} mm")
        ax.set(xlabel="front ride height (mm)", title=cname.upper())
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"{name}: coefficients, zero roll and side-slip")
    fig.tight_layout()
    paths = [save_figure(fig, out / f"{name}_coefficients.png")]

    q = speed
    (f0, f1), (r0, r1) = ranges(aero)
    fmid, rmid = 0.5 * (f0 + f1), 0.5 * (r0 + r1)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    front = np.linspace(f0, f1, 60)
    _, ld = evaluate(aero, q, front, rmid, 0.0, 0.0)
    axes[0].plot(front * 1e3, -ld[0] / 1e3, label="drag -F_ax")
    axes[0].plot(front * 1e3, -ld[2] / 1e3, label="downforce -F_az")
    axes[0].set(xlabel="front ride height (mm)", ylabel="kN", title=f"{q:.0f} m/s, r_rh {rmid * 1e3:.0f} mm")
    rear = np.linspace(r0, r1, 60)
    _, ld = evaluate(aero, q, fmid, rear, 0.0, 0.0)
    axes[1].plot(rear * 1e3, -ld[0] / 1e3, label="drag -F_ax")
    axes[1].plot(rear * 1e3, -ld[2] / 1e3, label="downforce -F_az")
    axes[1].set(xlabel="rear ride height (mm)", ylabel="kN", title=f"{q:.0f} m/s, f_rh {fmid * 1e3:.0f} mm")
    beta = np.radians(np.linspace(-4, 4, 61))
    _, ld = evaluate(aero, q, fmid, rmid, 0.0, beta)
    axes[2].plot(np.degrees(beta), ld[1] / 1e3, label="side force F_ay (kN)")
    axes[2].plot(np.degrees(beta), ld[5] / 1e3, label="yaw moment M_az (kN m)")
    axes[2].set(xlabel="side-slip (deg)", title=f"{q:.0f} m/s")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(save_figure(fig, out / f"{name}_forces.png"))
    return paths
