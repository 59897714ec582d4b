"""Figures in the style of the paper's Figures 6-11 and A3, from ``solution.csv`` tables.

Each function takes ``runs``: label -> table (column name -> array, as written to
``solution.csv``) and an output folder, and writes one PNG. With two runs (curved and flat),
the curved one is drawn solid and the flat one dot-dashed, as in the paper.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from racesim.io.plotting import pyplot, save_figure

CORNER_COLOURS = {"fr": "tab:blue", "fl": "magenta", "rr": "black", "rl": "tab:red"}  # paper Fig. 8
STYLES = ["-", "-.", ":", "--"]


def _runs(runs: dict[str, dict[str, np.ndarray]]):
    for k, (label, tab) in enumerate(runs.items()):
        yield label, tab, STYLES[k % len(STYLES)]


def _stacked(runs: dict[str, Any], out: Path, name: str, panels: list[tuple[str, float, str]]) -> Path:
    """One panel per ``(column, scale, y label)`` against distance, every run in its line style."""
    plt = pyplot()
    fig, ax = plt.subplots(len(panels), 1, figsize=(9, 3 * len(panels)), sharex=True)
    for label, t, ls in _runs(runs):
        for a, (column, scale, _) in zip(ax, panels):
            a.plot(t["s"], scale * np.asarray(t[column]), "k" + ls, label=label)
    for a, (_, _, ylabel) in zip(ax, panels):
        a.set_ylabel(ylabel)
        a.grid(alpha=0.3)
    ax[-1].set_xlabel("distance s (m)")
    ax[0].legend()
    fig.tight_layout()
    return save_figure(fig, out / name)


def speed_and_power(runs: dict[str, Any], out: Path) -> Path:
    """Fig. 6: speed and engine power against distance."""
    return _stacked(
        runs, out, "fig06_speed_power.png", [("u", 1.0, "speed (m/s)"), ("engine_power", 1e-3, "engine power (kW)")]
    )


def racing_line(
    runs: dict[str, Any], out: Path, surface: Any = None, turn: tuple[float, float] = (250.0, 750.0)
) -> Path:
    """Fig. 7: the racing line in Turn 1 (plan view, with boundaries) and the lateral position around the lap."""
    plt = pyplot()
    fig, ax = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={"width_ratios": [1, 1.4]})
    first = next(iter(runs.values()))
    if surface is not None:
        s = first["s"][(first["s"] >= turn[0]) & (first["s"] <= turn[1])]
        for sign in (-1.0, 1.0):
            w = np.asarray(surface.half_width_left(s) if sign < 0 else surface.half_width_right(s), dtype=float)
            p = surface.position(s, sign * w)
            ax[0].plot(p[:, 0], -p[:, 1], "k-", lw=1)
        pc = surface.position(s, np.zeros_like(s))
        ax[0].plot(pc[:, 0], -pc[:, 1], "k-.", lw=0.8)
    for label, t, ls in _runs(runs):
        m = (t["s"] >= turn[0]) & (t["s"] <= turn[1])
        ax[0].plot(t["x"][m], -t["y"][m], "b" + ls, label=label)
        ax[1].plot(t["s"], -t["n"], "b" + ls, label=label)
    if surface is not None:
        s_all = first["s"]
        ax[1].plot(s_all, np.asarray(surface.half_width_left(s_all)), "k-", lw=1)
        ax[1].plot(s_all, -np.asarray(surface.half_width_right(s_all)), "k-", lw=1)
    ax[0].set_aspect("equal")
    ax[0].set_title(f"Turn 1 ({turn[0]:.0f}-{turn[1]:.0f} m), plan view")
    ax[0].set_xlabel("x (m)")
    ax[0].set_ylabel("y (m, north)")
    ax[1].set_xlabel("distance s (m)")
    ax[1].set_ylabel("lateral position, left of centre (m)")
    ax[1].legend()
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, out / "fig07_racing_line.png")


def tyre_forces(runs: dict[str, Any], out: Path) -> Path:
    """Fig. 8: normal, lateral and longitudinal tyre forces per corner (fr blue, fl magenta, rr black, rl red)."""
    plt = pyplot()
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for label, t, ls in _runs(runs):
        for c, colour in CORNER_COLOURS.items():
            ax[0].plot(t["s"], -t[f"fz_{c}"], ls, color=colour, label=f"{c} ({label})")
            ax[1].plot(t["s"], t[f"fy_{c}"], ls, color=colour)
            ax[2].plot(t["s"], t[f"fx_{c}"], ls, color=colour)
    ax[0].set_ylabel("normal load |F_z| (N)")
    ax[1].set_ylabel("lateral F_y (N)")
    ax[2].set_ylabel("longitudinal F_x (N)")
    ax[2].set_xlabel("distance s (m)")
    ax[0].legend(ncol=4, fontsize=7)
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, out / "fig08_tyre_forces.png")


def ride_heights(runs: dict[str, Any], out: Path) -> Path:
    """Fig. 9: front (P5) and rear (mean of P3, P4) ride heights."""
    return _stacked(
        runs,
        out,
        "fig09_ride_heights.png",
        [("rear_ride_height", 1e3, "rear ride height (mm)"), ("front_ride_height", 1e3, "front ride height (mm)")],
    )


def sideslip_and_roll(runs: dict[str, Any], out: Path) -> Path:
    """Fig. 10: side-slip and chassis roll angles."""
    deg = 180.0 / np.pi
    return _stacked(
        runs, out, "fig10_sideslip_roll.png", [("sideslip", deg, "side-slip (deg)"), ("roll", deg, "roll (deg)")]
    )


def aero_forces(runs: dict[str, Any], out: Path) -> Path:
    """Fig. 11: drag, downforce and side force (N)."""
    return _stacked(
        runs,
        out,
        "fig11_aero_forces.png",
        [("drag", 1.0, "drag (N)"), ("downforce", 1.0, "downforce (N)"), ("side_force", 1.0, "side force (N)")],
    )


def aero_coefficients(runs: dict[str, Any], out: Path) -> Path:
    """Fig. A3: the six aero coefficients along the lap (forces black, moments blue)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 5))
    label, t, _ = next(_runs(runs))
    for name, colour, ls in (
        ("cd_x", "k", "-"),
        ("cd_y", "k", "-."),
        ("cd_z", "k", ":"),
        ("cm_x", "b", "-"),
        ("cm_y", "b", "-."),
        ("cm_z", "b", ":"),
    ):
        ax.plot(t["s"], t[name], colour + ls, label=name.upper().replace("_", ""))
    ax.set_xlabel("distance s (m)")
    ax.set_ylabel("coefficient (-)")
    ax.set_title(f"aero coefficients on the optimal lap ({label})")
    ax.legend(ncol=3)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, out / "figA3_aero_coefficients.png")


ALL = (speed_and_power, tyre_forces, ride_heights, sideslip_and_roll, aero_forces, aero_coefficients)


def write_all(runs: dict[str, Any], out: Path, surface: Any = None) -> list[Path]:
    """Every figure for ``runs`` into ``out``."""
    out = Path(out)
    paths = [f(runs, out) for f in ALL]
    paths.append(racing_line(runs, out, surface))
    return paths
