"""Reading a user's text file with a size limit: one place for the checks every loader needs."""

from __future__ import annotations

from pathlib import Path

from racesim.errors import ConfigError


def read_text_limited(path: str | Path, max_bytes: int, *, encoding: str = "utf-8") -> str:
    """The text of ``path``; missing, unreadable, folder, larger than ``max_bytes`` or not UTF-8:
    a ConfigError naming the file (the size is checked before anything is read)."""
    p = Path(path)
    try:
        size = p.stat().st_size
    except FileNotFoundError:
        raise ConfigError("file not found", file=p) from None
    except OSError as exc:
        raise ConfigError(f"cannot read file ({exc.strerror})", file=p) from None
    if p.is_dir():
        raise ConfigError("is a folder, not a file", file=p)
    if size > max_bytes:
        raise ConfigError(f"file larger than the {max_bytes // (1024 * 1024)} MiB limit", file=p)
    try:
        return p.read_text(encoding=encoding)
    except UnicodeDecodeError:
        raise ConfigError("not UTF-8 text", file=p) from None
    except OSError as exc:
        raise ConfigError(f"cannot read file ({exc.strerror})", file=p) from None
