"""Reading a user's text file with a size limit: one place for the checks every loader needs."""

from __future__ import annotations

import stat
from pathlib import Path

from racesim.core.errors import ConfigError


def size_text(n: int) -> str:
    """``n`` bytes as the largest whole unit that divides it, or to 3 figures (``4 MiB``, ``64 KiB``, ``1.5 MiB``)."""
    for unit, size in (("GiB", 1024**3), ("MiB", 1024**2), ("KiB", 1024)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n} bytes"


def read_text_limited(path: str | Path, max_bytes: int, *, encoding: str = "utf-8") -> str:
    """The text of ``path``; missing, unreadable, folder, not a regular file (a FIFO, a device such as
    ``/dev/zero``), larger than ``max_bytes`` or not UTF-8: a ConfigError naming the file. The size is
    checked before anything is read, and the read itself stops after ``max_bytes + 1`` bytes (a file
    that grows while it is read cannot make it unbounded)."""
    p = Path(path)
    try:
        info = p.stat()
    except FileNotFoundError:
        raise ConfigError("file not found", file=p) from None
    except RuntimeError:  # a symbolic-link loop (pathlib raises it on some versions)
        raise ConfigError("cannot read file (symbolic link loop)", file=p) from None
    except OSError as exc:
        raise ConfigError(f"cannot read file ({exc.strerror})", file=p) from None
    if stat.S_ISDIR(info.st_mode):
        raise ConfigError("is a folder, not a file", file=p)
    if not stat.S_ISREG(info.st_mode):
        raise ConfigError("is not a regular file (a pipe, device or socket)", file=p)
    limit = f"file larger than the {size_text(max_bytes)} limit"
    if info.st_size > max_bytes:
        raise ConfigError(limit, file=p)
    try:
        with open(p, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except OSError as exc:
        raise ConfigError(f"cannot read file ({exc.strerror})", file=p) from None
    if len(data) > max_bytes:
        raise ConfigError(limit, file=p)
    try:
        return data.decode(encoding)
    except UnicodeDecodeError:
        raise ConfigError("not UTF-8 text", file=p) from None
