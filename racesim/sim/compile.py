"""Compile a CasADi Function to C and load it, with a cache keyed by the generated code's hash.

The cache folder is ``$RACESIM_JIT_CACHE`` or ``~/.cache/racesim/jit``; a second run with the same
model and driver loads the shared library without compiling. Any failure falls back to the
CasADi virtual machine (the uncompiled Function) with a warning.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca


def cache_dir() -> Path:
    env = os.environ.get("RACESIM_JIT_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "racesim" / "jit"


def compiled(fn: ca.Function, *, flags: tuple[str, ...] | None = None) -> ca.Function:
    """``fn`` as a compiled external Function (same name, inputs and outputs).

    ``flags`` default to ``$RACESIM_JIT_FLAGS`` or ``-O3 -march=native -ffast-math`` (NaNs are still caught: the events test the recorded rows).
    """
    if flags is None:
        flags = tuple(os.environ.get("RACESIM_JIT_FLAGS", "-O3 -march=native -ffast-math").split())
    compiler = shutil.which("gcc") or shutil.which("cc")
    if compiler is None:
        warnings.warn("no C compiler found: running the CasADi VM (slower)", stacklevel=2)
        return fn
    try:
        with tempfile.TemporaryDirectory() as tmp:
            name = fn.name()
            cg = ca.CodeGenerator(f"{name}.c", {"with_header": False})
            cg.add(fn)
            cg.generate(tmp + os.sep)
            code = (Path(tmp) / f"{name}.c").read_bytes()
            digest = hashlib.sha256(code + " ".join(flags).encode()).hexdigest()[:20]
            folder = cache_dir()
            folder.mkdir(parents=True, exist_ok=True)
            lib = folder / f"{name}_{digest}.so"
            if not lib.exists():
                part = folder / f".{lib.name}.{os.getpid()}.tmp"
                subprocess.run(
                    [compiler, *flags, "-shared", "-fPIC", str(Path(tmp) / f"{name}.c"), "-o", str(part), "-lm"],
                    check=True,
                    capture_output=True,
                )
                os.replace(part, lib)
        return ca.external(name, str(lib))
    except (OSError, subprocess.CalledProcessError, RuntimeError) as exc:
        warnings.warn(f"compiling {fn.name()} failed ({exc}): running the CasADi VM", stacklevel=2)
        return fn
