"""Compiled interval functions, cached on disk by a content hash of their generated C code.

Because the transcription hands IPOPT explicit interval derivatives (see ``transcription``), the
compiled functions are only *evaluated*, never differentiated, so plain ``ca.external`` libraries
suffice. The cache key is the SHA-256 of the generated C source plus the compiler command, so a
changed model, degree or flag gives a new library and an unchanged one is loaded in milliseconds.

Cache folder: ``$RACESIM_CACHE_DIR/ocp`` (default ``~/.cache/racesim/ocp``).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

from racesim.errors import SolveError
from racesim.yamlio import atomic_write_text

DEFAULT_FLAGS: tuple[str, ...] = ("-O1",)


def cache_dir() -> Path:
    root = os.environ.get("RACESIM_CACHE_DIR")
    base = Path(root) if root else Path.home() / ".cache" / "racesim"
    return base / "ocp"


def compile_functions(functions: list[ca.Function], *, flags: tuple[str, ...] = DEFAULT_FLAGS,
                      compiler: str | None = None) -> list[ca.Function]:  # fmt: skip
    """The same functions, loaded from a (cached) compiled shared library."""
    cc = compiler or os.environ.get("CC") or "gcc"
    if shutil.which(cc) is None:
        raise SolveError(f"C compiler '{cc}' not found (needed for jit=True)")
    cg = ca.CodeGenerator("racesim_ocp.c", {"with_header": False})
    for f in functions:
        cg.add(f)
    source = cg.dump()
    key = hashlib.sha256((source + "\n" + cc + " " + " ".join(flags)).encode()).hexdigest()[:20]
    folder = cache_dir()
    lib = folder / f"lgr_{key}.so"
    if not lib.exists():
        src = atomic_write_text(folder / f"lgr_{key}.c", source)
        fd, tmp = tempfile.mkstemp(prefix=f".lgr_{key}.", suffix=".so", dir=folder)
        os.close(fd)
        cmd = [cc, *flags, "-fPIC", "-shared", str(src), "-o", tmp, "-lm"]
        done = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if done.returncode:
            Path(tmp).unlink(missing_ok=True)
            raise SolveError(f"compiling {src} failed: {done.stderr.strip()[-500:]}")
        os.replace(tmp, lib)  # atomic: concurrent builders never load half a library
    return [ca.external(f.name(), str(lib)) for f in functions]
