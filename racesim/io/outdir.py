"""Output folders: never silently mix old and new results, never lose a user's file.

A folder racesim writes into holds a marker file, ``.racesim-output``. While a run writes, the
folder is locked (``flock`` on the folder itself), so a second run into it stops at once with a
clear error instead of replacing the first one's results. When the command ends
(:func:`finish_outputs`, called by :func:`racesim.cli.main`; also at exit) the marker lists the
files the run wrote; ``--force`` later removes exactly those, and keeps any file a user put there.
A folder whose last run did not finish (no list in its marker) is not emptied.
"""

from __future__ import annotations

import atexit
import fcntl
import os
from collections.abc import Iterable
from pathlib import Path

from racesim.core.errors import ConfigError

MARKER = ".racesim-output"
#: first line of the marker; the file names written by the run follow the ``FILES`` line
HEADER = "created by racesim"
FILES = "files written by the run (removed by --force; any other file is kept):"

#: the ``--force`` help of every command that writes an output folder
FORCE_HELP = (
    "replace the results of an earlier racesim run in the output folder: removes the files that run wrote "
    f"(listed in its {MARKER}) and keeps any other file"
)

#: folders this process is writing, by resolved path: their open descriptor (holding the lock) and the
#: files that were there before the run and are not its own (kept by ``--force``)
_held: dict[Path, tuple[int, frozenset[str]]] = {}


def prepare_output_dir(path: Path, *, force: bool, inputs: Iterable[Path | str | None] = ()) -> Path:
    """Create or reuse ``path`` for a new run, and lock it for this process.

    - ``inputs`` (files or folders the run reads) may not be the folder or lie inside it: emptying it
      would destroy what the run is about to read.
    - Another run writing into the folder (it holds the lock): refused.
    - An existing folder with anything but the marker in it is refused unless ``force`` is given;
      with ``force`` the files the last racesim run listed in its marker are removed and any other
      file is kept. A folder without the marker (not racesim's), or whose last run did not finish
      (no list), is refused.
    """
    path = Path(path)
    try:
        _refuse_overlap(path, inputs)
        if path.exists() and not path.is_dir():
            raise ConfigError("output path exists and is not a folder", file=path)
        path.mkdir(parents=True, exist_ok=True)
        key = path.resolve()
    except OSError as exc:  # under a file, under /proc, a name too long, no permission, ...
        raise ConfigError(f"cannot create the output folder ({exc.strerror})", file=path) from None
    except RuntimeError:  # a symbolic-link loop (pathlib's resolve before Python 3.13)
        raise ConfigError("cannot create the output folder (symbolic link loop)", file=path) from None
    fd = _lock(path)  # also refuses a second prepare of a folder this process is writing
    try:
        _make_room(path, force=force)
        (path / MARKER).write_text(f"{HEADER}\nrun in progress (pid {os.getpid()})\n")
    except BaseException:
        os.close(fd)
        raise
    _held[key] = (fd, frozenset(_files_in(key)))
    return path


def resume_output_dir(path: Path) -> Path:
    """Lock ``path``, a racesim folder a run continues (a sweep's resume), without emptying it; the files
    of the earlier run stay the run's (a folder whose run did not finish: every file there counts as
    racesim's)."""
    path = Path(path)
    key = path.resolve()
    fd = _lock(path)
    listed = written_files(path)
    present = _files_in(key)
    kept = frozenset() if listed is None else frozenset(set(present) - set(listed))
    try:
        (path / MARKER).write_text(f"{HEADER}\nrun in progress (pid {os.getpid()})\n")
    except OSError as exc:
        os.close(fd)
        raise ConfigError(f"cannot write into the output folder ({exc.strerror})", file=path) from None
    _held[key] = (fd, kept)
    return path


def finish_outputs(path: Path | str | None = None) -> None:
    """List in each folder this process locked (or only in ``path``) the files the run wrote, in its marker,
    and release the lock. The command line calls it when a command ends; an API function that prepares
    a folder calls it for that folder before it returns."""
    only = None if path is None else Path(path).resolve()
    for key, (fd, kept) in list(_held.items()):
        if only is not None and key != only:
            continue
        try:
            if (key / MARKER).exists():
                listed = [name for name in _files_in(key) if name not in kept]
                (key / MARKER).write_text("\n".join([HEADER, FILES, *listed]) + "\n")
        except OSError:
            pass  # the folder went away: nothing to list
        finally:
            os.close(fd)
            del _held[key]


atexit.register(finish_outputs)


def written_files(path: Path) -> list[str] | None:
    """The files the last racesim run into ``path`` wrote (relative names), or None when it did not finish."""
    try:
        lines = (Path(path) / MARKER).read_text().splitlines()
    except OSError:
        return None
    if FILES not in lines:
        return None
    return [line for line in lines[lines.index(FILES) + 1 :] if line]


def _files_in(root: Path) -> list[str]:
    """The files (and links) under ``root`` but the marker, as sorted relative names."""
    names = (p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file() or p.is_symlink())
    return sorted(n for n in names if n != MARKER)


def _refuse_overlap(path: Path, inputs: Iterable[Path | str | None]) -> None:
    out = path.resolve()
    for item in inputs:
        if item is None:
            continue
        src = Path(item).resolve()
        if src == out or out in src.parents:
            raise ConfigError(
                f"the output folder is also an input of this run ({item}): choose another --out", file=path
            )


def _lock(path: Path) -> int:
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise ConfigError(
            "another racesim run is writing into this output folder; wait for it or choose another --out", file=path
        ) from None
    return fd


def _make_room(path: Path, *, force: bool) -> None:
    present = [p for p in path.iterdir() if p.name != MARKER]
    if not present:  # new, or only the marker: a run that wrote nothing
        return
    if not force:
        raise ConfigError("output folder is not empty (use --force to replace it, or choose another --out)", file=path)
    if not (path / MARKER).exists():
        raise ConfigError("refusing to empty a folder racesim did not create (no marker file)", file=path)
    listed = written_files(path)
    if listed is None:
        raise ConfigError(
            "the last racesim run into this folder did not finish, so which files it wrote is not known: "
            "empty it yourself, or choose another --out",
            file=path,
        )
    root = path.resolve()
    folders: set[Path] = set()
    for name in listed:
        target = root / name
        parent = target.parent.resolve()
        if parent != root and root not in parent.parents:
            continue  # an edited marker or a linked folder: never reach outside the folder
        if target.is_symlink() or target.is_file():
            target.unlink()
            folders.update(p for p in target.parents if root in p.parents)
    for folder in sorted(folders, key=lambda p: len(p.parts), reverse=True):
        if folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
