"""Session-wide count of the fuzz inputs tried (printed at the end of the run by conftest.py)."""

from __future__ import annotations

from collections import Counter

#: Inputs tried per loader family; every input ended in success or a RacesimError.
TRIED: Counter[str] = Counter()


def tried(family: str) -> None:
    TRIED[family] += 1
