"""Atomic file writing: a temporary file beside the target, then a rename (never half a file).

Every result racesim writes goes through :func:`atomic_write` (YAML, CSV, JSON, NPZ, PNG, .rrd,
compiled libraries), so an interrupt or a crash leaves either the old file or the new one. This
module imports only the standard library: the core (the compiled-code cache) may use it.
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path


def usual_permissions(path: str | Path) -> None:
    """Give a file made by ``tempfile.mkstemp`` (mode 0600) the mode a plain ``open`` would (umask)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


def atomic_write(path: str | Path, write: Callable[[str], None], *, suffix: str = ".tmp") -> Path:
    """Create ``path`` atomically: ``write(tmp)`` fills a temporary file beside it, which is then
    renamed over ``path`` (never half a file; the temporary is removed on any failure).
    ``suffix`` ends the temporary's name, for writers that choose the format from it.

    A ``path`` that is a symbolic link is written through: its target is replaced and the link stays. A
    file that exists keeps its permission bits; a new one gets the umask's."""
    given = p = Path(path)
    if p.is_symlink():
        p = p.resolve()
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=suffix, dir=p.parent)
    os.close(fd)
    try:
        os.chmod(tmp, stat.S_IMODE(p.stat().st_mode))
    except FileNotFoundError:
        usual_permissions(tmp)
    try:
        write(tmp)
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return given


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` via a temporary file and a rename (never half a file)."""

    def write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())

    return atomic_write(path, write)


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temporary file and a rename (never half a file)."""
    return atomic_write(path, lambda tmp: Path(tmp).write_bytes(data))
