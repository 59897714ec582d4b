"""The solve-time malloc setting: large blocks come from the heap while it is open, from mmap after."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest

from racesim.ocp import heap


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


@pytest.mark.skipif(heap._LIBC is None or not hasattr(heap._LIBC, "mallinfo2"), reason="needs glibc >= 2.33")
def test_large_blocks_stay_on_the_heap_only_inside_the_context():
    assert _mmapped_bytes_of_a_64_mib_array() >= 64 << 20
    with heap.heap_workspace() as active:
        assert active
        assert _mmapped_bytes_of_a_64_mib_array() == 0
        # and the freed block stays in the heap for the next factorisation (not trimmed away)
        assert _info().fordblks >= 64 << 20
    assert _mmapped_bytes_of_a_64_mib_array() >= 64 << 20  # glibc's defaults are back
