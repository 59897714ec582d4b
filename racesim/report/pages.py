"""Report pages: the paper-style solve figures (reused from :mod:`racesim.lap.figures`), the
simulation pages (speed and lateral position with the run's events marked) and the telemetry
overlay (speed traces and the lap-time delta against the reference, as the paper's Fig. 6
compares measured, simulated and optimal laps). One PNG per topic.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from racesim.io.plotting import pyplot, save_figure
from racesim.lap import figures
from racesim.report.discover import RunData
from racesim.report.overlay import Comparison

#: Topic of each page, by file name (the index's captions).
TOPICS = {
    "fig06_speed_power.png": "Speed and engine power (Fig. 6)",
    "fig07_racing_line.png": "Racing line in Turn 1 and lateral position (Fig. 7)",
    "fig08_tyre_forces.png": "Tyre loads and forces (Fig. 8)",
    "fig09_ride_heights.png": "Ride heights (Fig. 9)",
    "fig10_sideslip_roll.png": "Side-slip and roll (Fig. 10)",
    "fig11_aero_forces.png": "Aero forces (Fig. 11)",
    "figA3_aero_coefficients.png": "Aero coefficients (Fig. A3)",
    "sim_speed_events.png": "Simulation: speed, events marked",
    "sim_lateral_events.png": "Simulation: lateral position, events marked",
    "telemetry_overlay.png": "Telemetry overlay: speed and lap-time delta",
}

_CORNER_COLUMNS = [f"{k}_{c}" for k in ("fz", "fy", "fx") for c in figures.CORNER_COLOURS]
#: Columns each reused figure needs (a simulation's trajectory has only some of them).
FIGURE_COLUMNS = {
    figures.speed_and_power: ("s", "u", "engine_power"),
    figures.tyre_forces: ("s", *_CORNER_COLUMNS),
    figures.ride_heights: ("s", "front_ride_height", "rear_ride_height"),
    figures.sideslip_and_roll: ("s", "sideslip", "roll"),
    figures.aero_forces: ("s", "drag", "downforce", "side_force"),
    figures.aero_coefficients: ("s", "cd_x", "cd_y", "cd_z", "cm_x", "cm_y", "cm_z"),
}
_RUN_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown"]


def solve_pages(solves: list[RunData], out: Path, surface: Any = None) -> list[Path]:
    """The paper's figure set for the solve runs (curved solid, flat dot-dashed), via :func:`figures.write_all`."""
    return figures.write_all({r.label: r.table for r in solves}, out, surface)


def reused_pages(runs: list[RunData], out: Path, surface: Any = None) -> list[Path]:
    """The :mod:`racesim.lap.figures` pages whose columns every run in ``runs`` has (for simulations)."""
    out.mkdir(parents=True, exist_ok=True)
    tables = {r.label: r.table for r in runs}
    paths = []
    for func, cols in FIGURE_COLUMNS.items():
        if all(c in t for t in tables.values() for c in cols):
            paths.append(func(tables, out))
    if all(c in t for t in tables.values() for c in ("s", "n", "x", "y")):
        paths.append(figures.racing_line(tables, out, surface))
    return paths


def _mark_events(ax: Any, events: list[dict[str, Any]], key: str) -> None:
    for e in events:
        x = e.get(key)
        if x is None:
            continue
        colour = "tab:green" if e.get("kind") == "lap_complete" else "tab:red"
        ax.axvline(float(x), color=colour, lw=1, ls="--")
        ax.annotate(
            f"{e.get('kind', '?')} {e.get('detail', '')}".strip(),
            xy=(float(x), 1.0),
            xycoords=("data", "axes fraction"),
            rotation=90,
            va="top",
            ha="right",
            fontsize=7,
            color=colour,
        )


def simulation_pages(sims: list[RunData], out: Path, references: list[RunData] = ()) -> list[Path]:
    """Speed (against time and distance) and lateral position of each simulation, events marked,
    with the solve runs in ``references`` dashed for comparison."""
    plt = pyplot()
    fig, ax = plt.subplots(2, 1, figsize=(9, 6.5))
    for k, run in enumerate(sims):
        c = _RUN_COLOURS[k % len(_RUN_COLOURS)]
        ax[0].plot(run.time(), run.speed(), color=c, label=run.label)
        ax[1].plot(run.table["s"], run.speed(), color=c, label=run.label)
        _mark_events(ax[0], run.summary.get("events", []), "time_s")
        _mark_events(ax[1], run.summary.get("events", []), "distance_m")
    for ref, ls in zip(references, figures.STYLES[1:] + figures.STYLES[:1]):
        ax[1].plot(ref.table["s"], ref.speed(), "k" + ls, lw=1, label=f"{ref.label} (optimal)")
    ax[0].set_xlabel("time (s)")
    ax[1].set_xlabel("distance s (m)")
    for a in ax:
        a.set_ylabel("speed (m/s)")
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle("forward simulation: speed (events dashed)")
    fig.tight_layout()
    speed = save_figure(fig, out / "sim_speed_events.png")

    fig, ax = plt.subplots(figsize=(9, 4.5))
    longest = max(sims, key=lambda r: float(np.ptp(r.table["s"])))
    if "half_width_left" in longest.table:
        t = longest.table
        ax.plot(t["s"], t["half_width_left"], "k-", lw=1)
        ax.plot(t["s"], -t["half_width_right"], "k-", lw=1, label="track edges")
    for k, run in enumerate(sims):
        c = _RUN_COLOURS[k % len(_RUN_COLOURS)]
        t = run.table
        ax.plot(t["s"], -t["n"], color=c, label=run.label)
        _mark_events(ax, run.summary.get("events", []), "distance_m")
    for ref, ls in zip(references, figures.STYLES[1:] + figures.STYLES[:1]):
        ax.plot(ref.table["s"], -ref.table["n"], "k" + ls, lw=1, label=f"{ref.label} (optimal)")
    ax.set_xlabel("distance s (m)")
    ax.set_ylabel("lateral position, left of centre (m)")
    ax.set_title("forward simulation: lateral position (events dashed)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    lateral = save_figure(fig, out / "sim_lateral_events.png")
    return [speed, lateral]


def telemetry_page(reference: RunData, comps: list[Comparison], out: Path) -> Path:
    """Speed traces (reference, measured, simulated) and each lap's time delta to the reference."""
    plt = pyplot()
    has_lateral = any(c.lap.lateral is not None for c in comps)
    fig, ax = plt.subplots(3 if has_lateral else 2, 1, figsize=(9, 9 if has_lateral else 6.5), sharex=True)
    ref_time = reference.lap_time
    ref_label = f"{reference.label} ({reference.kind})" + (f", {ref_time:.3f} s" if ref_time is not None else "")
    ax[0].plot(reference.table["s"], reference.speed(), "k-", label=f"reference: {ref_label}")
    ax[1].axhline(0.0, color="k", lw=1)
    if has_lateral:
        ax[2].plot(reference.table["s"], -reference.table["n"], "k-", label="reference")
    for k, c in enumerate(comps):
        colour = "tab:red" if k == 0 and c.label.startswith("measured") else _RUN_COLOURS[k % len(_RUN_COLOURS)]
        ax[0].plot(c.lap.distance, c.lap.speed, color=colour, lw=1, label=f"{c.label}, {c.lap.lap_time:.3f} s")
        ax[1].plot(c.delta.s, c.delta.delta, color=colour, label=f"{c.label}: {c.delta.delta[-1]:+.3f} s at end")
        if has_lateral and c.lap.lateral is not None:
            ax[2].plot(c.lap.distance, -c.lap.lateral, color=colour, lw=1, label=c.label)
    ax[0].set_ylabel("speed (m/s)")
    ax[1].set_ylabel("lap-time delta to reference (s)\n(positive: behind)")
    if has_lateral:
        ax[2].set_ylabel("lateral, left of centre (m)")
    ax[-1].set_xlabel("distance s (m)")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle("measured, simulated and optimal laps")
    fig.tight_layout()
    return save_figure(fig, out / "telemetry_overlay.png")


def image_size(path: Path) -> tuple[int, int]:
    """(width, height) in pixels of a PNG, from its header."""
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path} is not a PNG")
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
