"""Find the results in a folder: solve runs and simulation runs.

A **solve folder** holds ``summary.json`` and ``solution.csv`` (``racesim solve``); a
**simulation folder** holds ``summary.json`` and ``trajectory.csv`` (``racesim simulate``).
The folder given and its immediate subfolders are searched (``racesim solve --surface both``
writes ``curved/`` and ``flat/``; a user may also gather a solve and a simulation side by side).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from racesim.core.errors import ConfigError
from racesim.io.csvio import read_csv

SOLVE_FILE = "solution.csv"
SIM_FILE = "trajectory.csv"
SOLVE_COLUMNS = ("s", "t", "u", "n", "chi")
SIM_COLUMNS = ("time", "s", "u", "n", "chi")


@attrs.frozen(eq=False)
class RunData:
    """One run: ``kind`` ``"solve"`` or ``"simulate"``, a label, its folder, summary and table (column -> array)."""

    kind: str
    label: str
    folder: Path
    summary: dict[str, Any]
    table: dict[str, np.ndarray]

    @property
    def lap_time(self) -> float | None:
        """Lap time, s: the solve's minimum time, or the simulation's first complete lap (None without one)."""
        value = self.summary.get("lap_time_s")
        if isinstance(value, list):
            value = value[0] if value else None
        return None if value is None else float(value)

    def time(self) -> np.ndarray:
        """Time column, s (``t`` for a solve, ``time`` for a simulation)."""
        return self.table["t" if self.kind == "solve" else "time"]

    def speed(self) -> np.ndarray:
        """Speed magnitude, m/s (``speed`` when written, else the forward velocity ``u``)."""
        return self.table["speed"] if "speed" in self.table else self.table["u"]


@attrs.frozen(eq=False)
class Results:
    """Every run found under one folder."""

    folder: Path
    solves: list[RunData]
    sims: list[RunData]

    @property
    def runs(self) -> list[RunData]:
        return [*self.solves, *self.sims]

    def reference(self) -> RunData:
        """The run measured laps are compared with: the curved solve, else the first solve, else the first simulation."""
        for r in self.solves:
            if r.summary.get("surface") == "curved":
                return r
        return (self.solves or self.sims)[0]


def _summary(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read file ({exc})", file=path) from None
    except json.JSONDecodeError as exc:
        raise ConfigError(f"not valid JSON (line {exc.lineno})", file=path) from None
    if not isinstance(data, dict):
        raise ConfigError("wrong type", file=path, expected="a JSON object", found=type(data).__name__)
    return data


def _table(path: Path, required: tuple[str, ...]) -> dict[str, np.ndarray]:
    tab = read_csv(path, required=required)
    if tab.rows < 2:
        raise ConfigError("a run needs at least two rows", file=path, found=tab.rows)
    return {name: tab.data[:, j].copy() for j, name in enumerate(tab.header)}


def load_folder(folder: Path, label: str | None = None) -> RunData | None:
    """The run in ``folder`` (None when it holds no result); ConfigError on a broken result."""
    folder = Path(folder)
    summ = folder / "summary.json"
    if not summ.is_file():
        return None
    if (folder / SOLVE_FILE).is_file():
        summary = _summary(summ)
        table = _table(folder / SOLVE_FILE, SOLVE_COLUMNS)
        name = label or str(summary.get("surface") or folder.name)
        return RunData("solve", name, folder, summary, table)
    if (folder / SIM_FILE).is_file():
        summary = _summary(summ)
        table = _table(folder / SIM_FILE, SIM_COLUMNS)
        return RunData("simulate", label or "simulation", folder, summary, table)
    return None


def find_results(folder: str | Path) -> Results:
    """Runs in ``folder`` and its immediate subfolders; ConfigError when there is none."""
    root = Path(folder)
    if not root.exists():
        raise ConfigError("folder not found", file=root)
    if not root.is_dir():
        raise ConfigError("not a folder", file=root, expected="a solve or simulate output folder")
    runs: list[RunData] = []
    top = load_folder(root)
    if top is not None:
        runs.append(top)
    for sub in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(".")):
        r = load_folder(sub)
        if r is not None and r.kind == "simulate":
            r = attrs.evolve(r, label=sub.name)
        if r is not None:
            runs.append(r)
    if not runs:
        raise ConfigError(
            "no results found",
            file=root,
            expected=f"summary.json with {SOLVE_FILE} (racesim solve) or {SIM_FILE} (racesim simulate)",
        )
    labels: set[str] = set()
    unique = []
    for r in runs:
        label = r.label
        if label in labels:
            label = f"{label} ({r.folder.name})"
        labels.add(label)
        unique.append(attrs.evolve(r, label=label))
    solves = [r for r in unique if r.kind == "solve"]
    sims = [r for r in unique if r.kind == "simulate"]
    return Results(root, solves, sims)


def surface_of(run: RunData) -> Any:
    """The run's road surface rebuilt from the track or scenario its summary names; None when that fails."""
    from racesim.core.errors import RacesimError

    try:
        if run.kind == "solve" and run.summary.get("track"):
            from racesim.track import load_track

            track = load_track(_resolve(run.summary["track"], run.folder))
            kind = run.summary.get("surface", "curved")
            return track.surface(kind, direction=run.summary.get("direction", "forward"))
        if run.summary.get("scenario"):
            from racesim.scenario import load_scenario

            sc = load_scenario(_resolve(run.summary["scenario"], run.folder))
            return sc.surface_model()
    except (RacesimError, OSError, ValueError):
        return None
    return None


def _resolve(name: str, folder: Path) -> Path:
    p = Path(name)
    if p.is_absolute() or p.exists():
        return p
    for base in (folder, *folder.parents):
        if (base / p).exists():
            return base / p
    return p
