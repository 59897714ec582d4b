"""Command-line fuzzing: every numeric option of every subcommand, fed random text, numbers, infinities and
NaN, is either read as a value in its range or refused by the parser with exit 2 and a last line that names
the option and its range (never a traceback, never a value out of range passed on to a solve)."""

from __future__ import annotations

import argparse
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from racesim.cli import build_parser
from tests.hardening.fuzzcount import tried
from tests.hardening.strategies import fuzz


def _numeric_options() -> list[tuple[str, str, argparse.Action]]:
    """(subcommand, option, action) of every option whose type is one of racesim.cliargs' checked numbers."""
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    out = []
    for name, p in sorted(sub.choices.items()):
        for action in p._actions:
            if getattr(action.type, "__name__", "") in ("whole number", "number") and action.option_strings:
                out.append((name, action.option_strings[0], action))
    return out


OPTIONS = _numeric_options()
VALUES = st.one_of(
    st.integers(min_value=-(10**12), max_value=10**12).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "1e999", "0", "-0", "1_000", "0x10", "", " ", "3.", ".5", "1e-400"]),
    st.text(max_size=12),
)


def test_every_numeric_option_is_fuzzed():
    """The checked options are there (a new numeric option with a plain ``type=int`` would not be listed)."""
    names = {(c, o) for c, o, _ in OPTIONS}
    assert {("solve", "--intervals"), ("solve", "--degree"), ("qss", "--step"), ("sweep", "--workers"),
            ("fit-aero", "--rho"), ("simulate", "--laps")} <= names  # fmt: skip


@pytest.mark.parametrize(("command", "option", "action"), OPTIONS, ids=[f"{c} {o}" for c, o, _ in OPTIONS])
@fuzz(60)
@given(text=VALUES)
def test_a_numeric_option_is_read_in_range_or_refused_naming_it(command, option, action, text, capsys):
    tried("cli:options")
    try:
        value = action.type(text)
    except argparse.ArgumentTypeError as exc:
        message = str(exc)
        assert message.startswith("expected ") and "found" in message
        with pytest.raises(SystemExit) as stop:
            build_parser().parse_args([command, "x.yaml", f"{option}={text}"])
        assert stop.value.code == 2
        last = capsys.readouterr().err.strip().splitlines()[-1]
        assert f"argument {option}" in last and "expected" in last and "Traceback" not in last
        return
    assert isinstance(value, (int, float)) and math.isfinite(value)
    assert action.type(repr(value) if isinstance(value, float) else str(value)) == value  # a round trip


@pytest.mark.parametrize(("command", "option", "action"), OPTIONS, ids=[f"{c} {o}" for c, o, _ in OPTIONS])
def test_a_double_dash_value_is_refused_naming_the_option(command, option, action, capsys):
    """``--degree=--``: Python 3.11's argparse drops the value and stores [] without calling the type."""
    with pytest.raises(SystemExit) as stop:
        build_parser().parse_args([command, "x.yaml", f"{option}=--"])
    assert stop.value.code == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert f"argument {option}" in last and "found '--'" in last
