"""CasADi Functions compiled to C shared libraries, cached on disk by a content hash.

One cache for the package, ``$RACESIM_CACHE_DIR/<kind>`` (default ``~/.cache/racesim/<kind>``):
``ocp`` holds the lap problem's interval functions, ``jit`` the simulator's step. The key is the
SHA-256 of the generated C source plus the compiler command, so a changed model, degree or flag
gives a new library and an unchanged one is loaded in milliseconds. Libraries are compiled to a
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
from pathlib import Path

import casadi as ca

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
    cc = compiler or c_compiler()
    if shutil.which(cc) is None:
        raise SolveError(f"C compiler '{cc}' not found")
    cg = ca.CodeGenerator(f"{prefix}.c", {"with_header": False})
    for f in functions:
        cg.add(f)
    source = cg.dump()
    key = hashlib.sha256((source + "\n" + cc + " " + " ".join(flags) + LINK).encode()).hexdigest()[:20]
    folder = cache_dir(kind)
    lib = folder / f"{prefix}_{key}.so"
    if lib.exists() and not _intact(lib):  # truncated or overwritten: loading it could crash the process (SIGBUS)
        lib.unlink(missing_ok=True)
    if not lib.exists():
        try:
            src = atomic_write_text(folder / f"{prefix}_{key}.c", source)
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
    return [ca.external(f.name(), str(lib)) for f in functions]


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
