"""A sweep's output folder: one small file per finished point, merged into a table.

Layout of ``OUT``::

    sweep.json          the plan: model key, solver options, parameter paths, every point (id, values)
    nominal.npz/.json   the nominal solve (NLP vectors for warm starts, summary)
    parts/<id>.json     one finished point (written atomically the moment it arrives)
    results.parquet     every finished point (results.csv when pyarrow is missing)
    best.csv            the fastest converged points
    sensitivity.png     lap time against each parameter
    state.json          complete | interrupted, counts

A re-run into the same folder with the same model and point settings skips every point that has
a part file; a changed model (scenario, car, track, solver options) needs ``--force``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from racesim.core.errors import ConfigError
from racesim.io.atomic import atomic_write, atomic_write_text

PLAN = "sweep.json"
PARTS = "parts"
#: table columns after the parameter columns
COLUMNS = (
    "lap_time_s",
    "delta_lap_s",
    "status",
    "converged",
    "iterations",
    "wall_s",
    "solve_s",
    "max_violation",
    "worker",
    "warm_start",
    "error",
)


def _json(data: Any) -> str:
    return json.dumps(data, indent=2, sort_keys=False, default=float) + "\n"


class Store:
    """Read and write one sweep folder."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.parts = self.path / PARTS

    # ------------------------------------------------------------------ plan
    def open(self, plan: dict[str, Any], *, force: bool) -> dict[str, dict]:
        """Create or resume the folder for ``plan``; return the finished rows already there (by point id).

        Resuming needs the same model key (``plan["model_key"]``: scenario, solver, component
        classes); parts written under another point set-up (``plan["key"]``, e.g. another
        ``point_max_iter``) stay in the folder but do not count.
        """
        from racesim.io.outdir import prepare_output_dir, resume_output_dir

        old = self.read_plan()
        if old is not None and not force:
            if old.get("model_key") != plan["model_key"]:
                raise ConfigError(
                    "this folder holds a sweep of another model or solver set-up (use --force to "
                    "replace it, or choose another --out)",
                    file=self.path,
                )
            resume_output_dir(self.path)
        else:
            prepare_output_dir(self.path, force=force)
        self.parts.mkdir(parents=True, exist_ok=True)
        atomic_write_text(self.path / PLAN, _json(plan))
        return self.finished(plan["key"])

    def read_plan(self) -> dict[str, Any] | None:
        try:
            return json.loads((self.path / PLAN).read_text())
        except (OSError, ValueError):
            return None

    def finished(self, key: str) -> dict[str, dict]:
        rows = {}
        for f in sorted(self.parts.glob("*.json")):
            try:
                data = json.loads(f.read_text())
            except (OSError, ValueError):
                continue  # a part being written by another run: treat as missing
            if data.get("key") == key and "row" in data:
                rows[data["row"]["point"]] = data["row"]
        return rows

    # ------------------------------------------------------------------ points
    def write_part(self, key: str, row: dict[str, Any]) -> None:
        atomic_write_text(self.parts / f"{row['point']}.json", _json({"key": key, "row": row}))

    # ------------------------------------------------------------------ tables
    def write_table(self, rows: Sequence[dict[str, Any]], paths: Sequence[str]) -> Path:
        """``results.parquet`` (pyarrow) or ``results.csv``: one row per finished point."""
        columns = ["point", *paths, *COLUMNS]
        clean = [{c: r.get(c) for c in columns} for r in rows]
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            return write_csv(self.path / "results.csv", clean, columns)
        types = {
            c: pa.float64()
            for c in (*paths, "lap_time_s", "delta_lap_s", "wall_s", "solve_s", "cpu_s", "max_violation")
        }
        types.update(
            point=pa.string(),
            status=pa.string(),
            converged=pa.bool_(),
            iterations=pa.int64(),
            worker=pa.string(),
            warm_start=pa.string(),
            error=pa.string(),
        )
        schema = pa.schema([(c, types[c]) for c in columns])
        table = pa.Table.from_pylist(clean, schema=schema)
        target = self.path / "results.parquet"
        return atomic_write(target, lambda tmp: pq.write_table(table, tmp), suffix=".parquet")

    def write_state(self, state: str, **counts: Any) -> None:
        atomic_write_text(self.path / "state.json", _json({"state": state, **counts}))


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.10g}"
    text = str(value)
    if any(ch in text for ch in ',"\n'):
        text = '"' + text.replace('"', '""').replace("\n", " ") + '"'
    return text


def write_csv(path: Path, rows: Iterable[dict[str, Any]], columns: Sequence[str]) -> Path:
    lines = [",".join(columns)]
    lines += [",".join(_cell(r.get(c)) for c in columns) for r in rows]
    return atomic_write_text(path, "\n".join(lines) + "\n")


def read_results(folder: Path) -> list[dict[str, Any]]:
    """The merged results table of a sweep folder as a list of rows (Parquet or CSV)."""
    folder = Path(folder)
    if (folder / "results.parquet").exists():
        import pyarrow.parquet as pq

        return pq.read_table(folder / "results.parquet").to_pylist()
    import csv

    with open(folder / "results.csv", newline="") as fh:
        return list(csv.DictReader(fh))
