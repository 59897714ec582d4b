"""``racesim view FILE [--print-only]``: open a recording (.rrd) in the rerun viewer.

The viewer is spawned (detached) only when it can run here: a display (``DISPLAY`` or
``WAYLAND_DISPLAY`` on Linux; always on macOS and Windows) and a ``rerun`` executable (next to
the running Python, else on ``PATH``). Otherwise the command to run on a machine with a display is
printed and the exit code is 0. A missing file or one that is not an .rrd recording is a
ConfigError (exit 2). This module does not import rerun.
"""

from __future__ import annotations

import argparse
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from racesim.core.errors import ConfigError

NAME = "view"
HELP = "open a recording (.rrd) in the rerun viewer, or print how to open it elsewhere"

#: First bytes of an .rrd file.
RRD_MAGIC = (b"RRF2", b"RRF1", b"RRF0")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="recording file (.rrd)")
    parser.add_argument("--print-only", action="store_true", help="print the viewer command, do not spawn it")


def rerun_executable() -> str | None:
    """The ``rerun`` executable: the one installed beside this Python, else the first on PATH."""
    here = Path(sys.executable).parent / ("rerun.exe" if os.name == "nt" else "rerun")
    if here.is_file() and os.access(here, os.X_OK):
        return str(here)
    return shutil.which("rerun")


def has_display() -> bool:
    """Whether a graphical viewer can open a window here."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def check_rrd(path: Path) -> None:
    if not path.exists():
        raise ConfigError("file not found", file=path)
    if not path.is_file():
        raise ConfigError("is a folder, not a file", file=path)
    try:
        with path.open("rb") as fh:
            head = fh.read(4)
    except OSError as exc:
        raise ConfigError(f"cannot read file ({exc.strerror})", file=path) from None
    if head not in RRD_MAGIC:
        raise ConfigError("not a rerun recording", file=path, expected="an .rrd file (starts with RRF2)", found=head)


def run(args: argparse.Namespace) -> int:
    path = Path(args.file)
    check_rrd(path)
    exe = rerun_executable()
    if args.print_only or exe is None or not has_display():
        reason = (
            "requested"
            if args.print_only
            else ("no 'rerun' executable found" if exe is None else "no display (DISPLAY/WAYLAND_DISPLAY unset)")
        )
        print(f"not opening a viewer here ({reason}); on a machine with a display and rerun-sdk 0.41 run:")
        print(f"  rerun {shlex.quote(str(path.resolve()))}")
        return 0
    subprocess.Popen(
        [exe, str(path)],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    print(f"opened {path} in the rerun viewer ({exe})")
    return 0
