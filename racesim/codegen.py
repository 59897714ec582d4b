"""CasADi Functions compiled to C shared libraries, cached on disk by a content hash.

One cache for the package, ``$RACESIM_CACHE_DIR/<kind>`` (default ``~/.cache/racesim/<kind>``):
``ocp`` holds the lap problem's interval functions, ``jit`` the simulator's step. The key is the
SHA-256 of the generated C source plus the compiler command, so a changed model, degree or flag
gives a new library and an unchanged one is loaded in milliseconds. Libraries are compiled to a
temporary name and renamed, so concurrent builders never load half a library.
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


def cache_dir(kind: str) -> Path:
    root = os.environ.get("RACESIM_CACHE_DIR")
    return (Path(root) if root else Path.home() / ".cache" / "racesim") / kind


def compile_functions(
    functions: list[ca.Function], *, kind: str, prefix: str, flags: tuple[str, ...], compiler: str | None = None
) -> list[ca.Function]:
    """The same functions, loaded from one (cached) compiled library; :class:`SolveError` if it cannot be built.

    ``compiler`` defaults to ``$CC``, else ``gcc``, else ``cc``.
    """
    cc = compiler or os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc") or "gcc"
    if shutil.which(cc) is None:
        raise SolveError(f"C compiler '{cc}' not found")
    cg = ca.CodeGenerator(f"{prefix}.c", {"with_header": False})
    for f in functions:
        cg.add(f)
    source = cg.dump()
    key = hashlib.sha256((source + "\n" + cc + " " + " ".join(flags)).encode()).hexdigest()[:20]
    folder = cache_dir(kind)
    lib = folder / f"{prefix}_{key}.so"
    if not lib.exists():
        src = atomic_write_text(folder / f"{prefix}_{key}.c", source)
        fd, tmp = tempfile.mkstemp(prefix=f".{prefix}_{key}.", suffix=".so", dir=folder)
        os.close(fd)
        cmd = [cc, *flags, "-fPIC", "-shared", str(src), "-o", tmp, "-lm"]
        done = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if done.returncode:
            Path(tmp).unlink(missing_ok=True)
            raise SolveError(f"compiling {src} failed: {done.stderr.strip()[-500:]}")
        os.replace(tmp, lib)
    return [ca.external(f.name(), str(lib)) for f in functions]
