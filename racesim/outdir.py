"""Output folders: never silently mix old and new results."""

from __future__ import annotations

import shutil
from pathlib import Path

from racesim.errors import ConfigError

MARKER = ".racesim-output"


def prepare_output_dir(path: Path, *, force: bool) -> Path:
    """Create ``path`` for a new run.

    An existing non-empty folder is refused unless ``force`` is given; with ``force`` a
    folder that racesim made (it holds the marker file) is emptied first, and any other
    non-empty folder is still refused, so ``--force`` cannot wipe a user's own files.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ConfigError("output path exists and is not a folder", file=path)
    if path.is_dir() and any(p.name != MARKER for p in path.iterdir()):  # only the marker: a run that wrote nothing
        if not force:
            raise ConfigError(
                "output folder is not empty (use --force to replace it, or choose another --out)", file=path
            )
        if not (path / MARKER).exists():
            raise ConfigError("refusing to empty a folder racesim did not create (no marker file)", file=path)
        shutil.rmtree(path)
    path.mkdir(parents=True, exist_ok=True)
    (path / MARKER).write_text("created by racesim\n")
    return path
