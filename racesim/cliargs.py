"""Argument types of the command line: numbers checked when the command line is read.

A value out of range or not a number is an argparse error (one usage line, one line naming the option,
what it expects and what it found; exit 2), never a traceback from deep in a solve.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable


def whole(lo: int, hi: int) -> Callable[[str], int]:
    """A whole number from ``lo`` to ``hi`` (inclusive)."""

    def parse(text: str) -> int:
        try:
            value = int(text, 10)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number from {lo} to {hi}, found {text!r}") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"expected a whole number from {lo} to {hi}, found {value}")
        return value

    parse.__name__ = "whole number"
    return parse


def finite(lo: float, hi: float, *, unit: str = "", above: bool = False) -> Callable[[str], float]:
    """A finite number from ``lo`` (or above it, with ``above``) to ``hi``; ``unit`` is said in the message."""
    lower = f"above {lo:g}" if above else f"from {lo:g}"
    expected = f"a finite number {lower} to {hi:g}{' ' + unit if unit else ''}"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {expected}, found {text!r}") from None
        if not math.isfinite(value) or value > hi or value < lo or (above and value == lo):
            raise argparse.ArgumentTypeError(f"expected {expected}, found {text}")
        return value

    parse.__name__ = "number"
    return parse


#: the mesh and degree ranges of :class:`racesim.lap.options.SolverOptions`
INTERVALS = whole(4, 20000)
DEGREE = whole(1, 12)
ITERATIONS = whole(1, 1_000_000)
