"""CasADi Functions compiled to C shared libraries, cached on disk by a content hash.

One cache for the package, ``$RACESIM_CACHE_DIR/<kind>`` (default ``~/.cache/racesim/<kind>``):
``ocp`` holds the lap problem's interval functions, ``jit`` the simulator's step. The key is the
SHA-256 of the generated C source plus the compiler command, so a changed model, degree or flag
gives a new library and an unchanged one is loaded in milliseconds. Generating that source takes
about a second for the lap problem's interval derivatives, so :func:`compile_keyed` finds a library
from a key its caller derives from what decides the functions (the lap problem: the serialised
interval function), and generates code only to build one. Libraries are compiled to a
temporary name and renamed (``atomic.atomic_write``), so concurrent builders never load half a library;
the SHA-256 of each library's content is recorded beside it (``.so.sha256``) and checked before it is
loaded, so a library truncated or overwritten since (a full disk, a copy gone wrong) is built again
instead of crashing the process (a truncated ``.so`` killed the solve with SIGBUS).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import zipfile
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np

from racesim.core.errors import SolveError
from racesim.io.atomic import atomic_write, atomic_write_text

#: how a library is linked, part of its cache key: compiled with the flags, linked without them. Linked with
#: ``-ffast-math`` (the simulator's default flags), GCC adds ``crtfastmath.o``, whose constructor sets the
#: processor's flush-to-zero and denormals-are-zero modes for the whole process when the library is
#: loaded: every float computation after it (numpy, IPOPT, the tests' hypothesis strategies) silently
#: lost its subnormal numbers.
LINK = "\nlink: -shared without the compile flags"


def cache_dir(kind: str) -> Path:
    root = os.environ.get("RACESIM_CACHE_DIR")
    return (Path(root) if root else Path.home() / ".cache" / "racesim") / kind


def c_compiler() -> str:
    """The C compiler to use: ``$CC``, else ``gcc``, else ``cc`` (the name, whether or not it is installed)."""
    return os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc") or "gcc"


def compiler_found() -> bool:
    """Whether :func:`c_compiler` names a program on the PATH."""
    return shutil.which(c_compiler()) is not None


def compile_functions(
    functions: list[ca.Function], *, kind: str, prefix: str, flags: tuple[str, ...], compiler: str | None = None
) -> list[ca.Function]:
    """The same functions, loaded from one (cached) compiled library; :class:`SolveError` if it cannot be built.

    ``compiler`` defaults to ``$CC``, else ``gcc``, else ``cc``.
    """
    cc = _compiler(compiler)
    source = _source(functions, prefix)
    key = hashlib.sha256((source + "\n" + cc + " " + " ".join(flags) + LINK).encode()).hexdigest()[:20]
    lib = cache_dir(kind) / f"{prefix}_{key}.so"
    _build_library(lib, source, cc, flags)
    return [ca.external(f.name(), str(lib)) for f in functions]


def compile_keyed(
    key: str,
    names: list[str],
    build: Callable[[], tuple[list[ca.Function], dict[str, np.ndarray]]],
    *,
    kind: str,
    prefix: str,
    flags: tuple[str, ...],
    compiler: str | None = None,
) -> tuple[list[ca.Function], dict[str, np.ndarray]]:
    """Functions ``names`` and arrays cached under ``key``, a text the caller derives from all that decides them.

    A cached library is found from the key alone: ``build()`` (the functions to compile and the arrays
    to keep beside them, e.g. sparsity patterns) runs, and C code is generated, only when the library
    or its arrays are missing or damaged. The caller answers for the key: two calls with equal keys
    must build the same functions. :class:`SolveError` if the library cannot be built.
    """
    cc = _compiler(compiler)
    text = f"{key}\ncasadi {ca.__version__}\n{cc} {' '.join(flags)}{LINK}"
    lib = cache_dir(kind) / f"{prefix}_k{hashlib.sha256(text.encode()).hexdigest()[:20]}.so"
    arrays_file = lib.with_name(lib.name[: -len(".so")] + ".npz")
    if lib.exists() and _intact(lib):
        try:
            with np.load(arrays_file, allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
            return [ca.external(n, str(lib)) for n in names], arrays
        except (OSError, ValueError, EOFError, zipfile.BadZipFile):
            pass  # missing or damaged: built again below
    functions, arrays = build()
    if [f.name() for f in functions] != list(names):
        raise ValueError(f"compile_keyed: build() made {[f.name() for f in functions]}, not {list(names)}")
    _build_library(lib, _source(functions, prefix), cc, flags)  # an intact library is kept: the same key
    try:
        atomic_write(arrays_file, lambda tmp: np.savez(tmp, **arrays), suffix=".npz")
    except OSError as exc:
        raise SolveError(
            f"cannot write the compiled-code cache {lib.parent} (set by $RACESIM_CACHE_DIR): {exc}"
        ) from None
    return [ca.external(n, str(lib)) for n in names], arrays


def _compiler(compiler: str | None) -> str:
    cc = compiler or c_compiler()
    if shutil.which(cc) is None:
        raise SolveError(f"C compiler '{cc}' not found")
    return cc


def _source(functions: list[ca.Function], prefix: str) -> str:
    cg = ca.CodeGenerator(f"{prefix}.c", {"with_header": False})
    for f in functions:
        cg.add(f)
    return cg.dump()


def _build_library(lib: Path, source: str, cc: str, flags: tuple[str, ...]) -> None:
    """Compile ``source`` into ``lib`` unless an intact library is there already."""
    folder = lib.parent
    if lib.exists() and not _intact(lib):  # truncated or overwritten: loading it could crash the process (SIGBUS)
        lib.unlink(missing_ok=True)
    if not lib.exists():
        try:
            src = atomic_write_text(lib.with_suffix(".c"), source)
        except OSError as exc:
            raise SolveError(
                f"cannot write the compiled-code cache {folder} (set by $RACESIM_CACHE_DIR): {exc}"
            ) from None

        def compile_to(tmp: str) -> None:
            obj = f"{tmp}.o"
            try:
                for step in ([cc, *flags, "-fPIC", "-c", str(src), "-o", obj], [cc, "-shared", obj, "-o", tmp, "-lm"]):
                    returncode, stderr = run_compiler(step)
                    if returncode:
                        raise SolveError(f"compiling {src} failed: {stderr.strip()[-500:]}")
            finally:
                Path(obj).unlink(missing_ok=True)

        atomic_write(lib, compile_to, suffix=".so")
        atomic_write_text(_digest_file(lib), _digest(lib) + "\n")


def run_compiler(command: list[str]) -> tuple[int, str]:
    """Run one compiler command; its exit code and standard error.

    The compiler runs in a process group of its own, and the whole group is killed when the wait ends
    in an exception (Ctrl-C, SIGTERM): killing only the ``gcc`` driver left ``cc1`` running on, still
    burning a core and writing into the cache after racesim had exited.
    """
    from racesim.core import interrupts

    with interrupts.held() as signalled:  # a signal during the fork waits until the process is known
        proc = subprocess.Popen(
            command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True
        )
    try:
        if signalled():
            raise KeyboardInterrupt
        _, stderr = proc.communicate()
    except BaseException:
        # kill the whole group and reap it even if a signal guard re-raises its KeyboardInterrupt at the next
        # call (it does so once: that is why the kill is written here, not in a function, and retried)
        for _ in range(3):
            try:
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                proc.wait()
                break
            except KeyboardInterrupt:
                continue
        raise
    return proc.returncode, stderr


def _digest_file(lib: Path) -> Path:
    """The file beside a cached library holding the SHA-256 of its content."""
    return lib.with_name(lib.name + ".sha256")


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _intact(lib: Path) -> bool:
    """Whether a cached library is the one that was built: its content hash is the one recorded beside it
    (a library without the record, e.g. from a build that was stopped in between, counts as not intact)."""
    try:
        return _digest_file(lib).read_text().strip() == _digest(lib)
    except OSError:
        return False
