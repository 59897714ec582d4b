"""Track files (placeholder until issue [B] lands the surface models).

Today a track file is checked for its schema version and name only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from racesim import yamlio
from racesim.loading import check_schema


def load_track(path: str | Path) -> dict[str, Any]:
    data = check_schema(yamlio.load(path), str(path), "track")
    return {"name": data.get("name", Path(path).stem), "file": str(path)}


def track_summary(track: Any) -> dict[str, Any]:
    return {"kind": "track", "name": track["name"]}
