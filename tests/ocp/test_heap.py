"""The solve-time malloc setting: large blocks come from the heap while it is open, from mmap after."""

from __future__ import annotations

import ctypes
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from racesim.ocp import heap

ROOT = Path(__file__).resolve().parents[2]


class _MallInfo2(ctypes.Structure):
    _fields_ = [
        (name, ctypes.c_size_t)
        for name in (
            "arena",
            "ordblks",
            "smblks",
            "hblks",
            "hblkhd",
            "usmblks",
            "fsmblks",
            "uordblks",
            "fordblks",
            "keepcost",
        )
    ]


def _info() -> _MallInfo2:
    info = heap._LIBC.mallinfo2
    info.restype = _MallInfo2
    return info()


def _mmapped_bytes_of_a_64_mib_array() -> int:
    before = _info().hblkhd
    block = np.ones(8 << 20)  # 64 MiB, above glibc's largest mmap threshold
    grown = _info().hblkhd - before
    del block
    return grown


_CHECK = """
from tests.ocp.test_heap import _info, _mmapped_bytes_of_a_64_mib_array
from racesim.ocp import heap

outside = _mmapped_bytes_of_a_64_mib_array()
with heap.heap_workspace() as active:
    inside = _mmapped_bytes_of_a_64_mib_array()
    kept = _info().fordblks
after = _mmapped_bytes_of_a_64_mib_array()
print(active, outside, inside, kept, after)
"""


@pytest.mark.skipif(heap._LIBC is None or not hasattr(heap._LIBC, "mallinfo2"), reason="needs glibc >= 2.33")
def test_large_blocks_stay_on_the_heap_only_inside_the_context():
    """In a fresh process: the test process's own heap holds whatever earlier tests freed (a free chunk of
    64 MiB left by an in-process solve serves the block without any mmap, whatever the setting)."""
    done = subprocess.run(
        [sys.executable, "-c", _CHECK], capture_output=True, text=True, check=True, cwd=ROOT, timeout=120
    )
    active, outside, inside, kept, after = done.stdout.split()
    assert active == "True"
    assert int(outside) >= 64 << 20
    assert int(inside) == 0
    assert int(kept) >= 64 << 20  # the freed block stays in the heap for the next factorisation (not trimmed)
    assert int(after) >= 64 << 20  # glibc's defaults are back
