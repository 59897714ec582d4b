"""Keep the linear solver's work arrays on the heap during a solve (glibc only; elsewhere a no-op).

MUMPS allocates its factorisation workspace afresh at every factorisation. glibc serves blocks above
its mmap threshold (at most 32 MiB) with fresh ``mmap`` pages and unmaps them again at ``free``, so
every factorisation page-faults its whole workspace back in: at 500 intervals about 3 s of system
time in a 40 s cold solve (``/usr/bin/time`` with ``OPENBLAS_NUM_THREADS=1``; OpenBLAS's second
thread spin-waits, which counts as system time too but costs no wall time).

:func:`heap_workspace` asks malloc to serve every block from the heap and not to trim the heap
(``mallopt(M_MMAP_MAX, 0)``, ``mallopt(M_TRIM_THRESHOLD, 2 GiB)``) while the solve runs, and puts
glibc's default values back afterwards and returns the free heap (``malloc_trim``). Effect on the
500-interval cold solve (60- and 500-interval passes): 39.5 s -> 36.0 s wall, that system time
3.2 s -> 0.4 s, peak memory unchanged (360 MiB). The setting is process-wide: with solves in several
threads at once, the first to finish puts the defaults back and the others only lose the gain.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import sys
from collections.abc import Iterator
from typing import Any

_M_TRIM_THRESHOLD = -1
_M_MMAP_MAX = -4
#: glibc's defaults (malloc/malloc.c: DEFAULT_TRIM_THRESHOLD, DEFAULT_MMAP_MAX)
_DEFAULTS = {_M_TRIM_THRESHOLD: 128 * 1024, _M_MMAP_MAX: 65536}
_DURING_SOLVE = {_M_TRIM_THRESHOLD: 2**31 - 1, _M_MMAP_MAX: 0}  # mallopt takes a C int


def _glibc() -> Any:
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        libc.gnu_get_libc_version  # noqa: B018 - only glibc has it (musl's mallopt does nothing)
        return libc
    except (OSError, AttributeError):
        return None


_LIBC = _glibc()


@contextlib.contextmanager
def heap_workspace() -> Iterator[bool]:
    """While open, large allocations come from the (untrimmed) heap; yields whether that was set."""
    if _LIBC is None:
        yield False
        return
    done = all(_LIBC.mallopt(k, v) == 1 for k, v in _DURING_SOLVE.items())
    try:
        yield done
    finally:
        for k, v in _DEFAULTS.items():
            _LIBC.mallopt(k, v)
        _LIBC.malloc_trim(0)  # hand the solve's free heap back now
