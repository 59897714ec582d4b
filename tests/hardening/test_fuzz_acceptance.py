"""Acceptance checks: an edited file that is still accepted means exactly what it says.

- A number changed anywhere in the car is either refused with a message that names its key, or read
  back as written (never clamped, rounded or defaulted) and inside the range its field declares.
- A key given twice (with another value) is refused, in the car, the track and the scenario.
- Edits that do not change the meaning (comments, blank lines, another key order, flow instead of block
  style, another spelling of the same number) load to the same car and track as the original.
"""

from __future__ import annotations

import copy
import math
import random
import re

import attrs
import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from racesim.car import car_from_mapping
from racesim.core import params
from racesim.core.errors import ConfigError
from racesim.io import yamlio
from racesim.io.loading import check_schema
from racesim.scenario import scenario_from_mapping
from racesim.track import Track
from tests.hardening.fuzzcount import tried
from tests.hardening.strategies import CAR, SCENARIO, TRACK, fuzz, nasty_numbers

CAR_DOC = yaml.safe_load(CAR.read_text())


def _numbers(node, prefix=()):
    """(path, value) of every number in a document (list items included)."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _numbers(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _numbers(v, (*prefix, i))
    elif isinstance(node, (int, float)) and not isinstance(node, bool):
        yield prefix, node


NUMBER_PATHS = [p for p, _ in _numbers(CAR_DOC) if p[0] != "schema_version"]


def _at(node, path):
    for part in path:
        node = node[part]
    return node


def _declared(obj, name):
    """The racesim metadata of the field ``name`` of a loaded component (or of a parameter object it holds)."""
    if attrs.has(type(obj)):
        for field in attrs.fields(type(obj)):
            if field.name == name and params.field_info(field) is not None:
                return params.field_info(field)
        for field in attrs.fields(type(obj)):
            inner = getattr(obj, field.name)
            if attrs.has(type(inner)):
                found = _declared(inner, name)
                if found is not None:
                    return found
    return None


def _holder(car, path):
    """The loaded object behind the mapping that holds the number at ``path``."""
    node = car
    for part in path[:-1]:
        if isinstance(part, int):
            break
        node = node[part] if isinstance(node, dict) else getattr(node, part, None)
        if node is None:
            return None
    return node


@fuzz(200)
@given(
    st.sampled_from(NUMBER_PATHS),
    st.one_of(nasty_numbers, st.floats(-1e4, 1e4), st.sampled_from([-1.0, 0.0, 1e-9, 1e9])),
)
def test_a_changed_number_is_read_as_written_or_refused_naming_its_key(path, value):
    tried("accept:car:number")
    data = copy.deepcopy(CAR_DOC)
    parent = _at(data, path[:-1])
    parent[path[-1]] = value
    key = ".".join(str(p) for p in path if not isinstance(p, int))
    try:
        car = car_from_mapping(data, file=str(CAR))
    except ConfigError as exc:
        assert key in str(exc) or (path[0] == "chassis" and "chassis." in str(exc)), str(exc)
        return
    back = _at(car.to_mapping(), path)
    assert math.isfinite(value) and float(back) == float(value), (path, value, back)  # read as written
    leaf = path[-1] if not isinstance(path[-1], int) else path[-2]
    info = _declared(_holder(car, path), leaf)
    if info is not None:
        assert info["lower"] is None or value >= info["lower"], (path, value, info)
        assert info["upper"] is None or value <= info["upper"], (path, value, info)


def _mapping_lines(text: str) -> list[int]:
    """Indices of block-mapping lines ``key: value`` with a plain scalar value (outside flow collections)."""
    out, depth = [], 0
    for i, line in enumerate(text.splitlines()):
        code = line.split("#", 1)[0]
        m = re.match(r"^(\s*)([A-Za-z_]\w*):\s+([^\s{}\[\],&*|>]+)\s*$", code)
        if m and depth == 0:
            out.append(i)
        depth += code.count("{") + code.count("[") - code.count("}") - code.count("]")
    return out


LOADERS = {
    "car": (CAR, lambda doc, f: car_from_mapping(doc, file=f)),
    "track": (TRACK, lambda doc, f: Track(check_schema(doc, f, "track"), f)),
    "scenario": (SCENARIO, lambda doc, f: scenario_from_mapping(doc, file=f)),
}


@pytest.mark.parametrize("kind", sorted(LOADERS))
def test_a_key_given_twice_is_refused(kind):
    """Every plain ``key: value`` line of the shipped file, given a second time with another value."""
    path, load = LOADERS[kind]
    lines = path.read_text().splitlines()
    for i in _mapping_lines(path.read_text()):
        _refused_twice(path, load, lines, i)
        tried(f"accept:{kind}:duplicate")


def _refused_twice(path, load, lines: list[str], i: int) -> None:
    indent, key = re.match(r"^(\s*)([A-Za-z_]\w*):", lines[i]).groups()
    twice = [*lines[: i + 1], f"{indent}{key}: 12345.5", *lines[i + 1 :]]
    with pytest.raises(ConfigError, match=r"duplicate|twice") as exc:
        load(yamlio.loads("\n".join(twice) + "\n", file=str(path)), str(path))
    assert key in str(exc.value)


def _same_meaning(text: str, rnd: random.Random) -> str:
    """``text`` edited without changing what it means."""
    lines = text.splitlines()
    out = []
    for line in lines:
        choice = rnd.random()
        if choice < 0.1:
            out.append("# a comment added by the fuzzer: the meaning is the same")
        elif choice < 0.15:
            out.append("")
        stripped = line.rstrip()
        m = re.match(r"^(\s*[A-Za-z_]\w*:\s+)(-?\d+\.\d+)(\s*(#.*)?)$", stripped)
        if m and rnd.random() < 0.5:  # the same number, spelled with an exponent
            number = float(m.group(2))
            stripped = f"{m.group(1)}{number!r}e0{m.group(3)}" if "e" not in repr(number) else stripped
        out.append(stripped + (" " * rnd.randrange(3)))
    return "\n".join(out) + "\n"


def _reordered(doc, rnd: random.Random):
    """The same document with every mapping's keys in another order."""
    if isinstance(doc, dict):
        items = list(doc.items())
        rnd.shuffle(items)
        return {k: _reordered(v, rnd) for k, v in items}
    if isinstance(doc, list):
        return [_reordered(v, rnd) for v in doc]
    return doc


@fuzz(15)
@given(seed=st.integers(0, 2**32 - 1), flow=st.booleans())
def test_an_edit_that_keeps_the_meaning_loads_the_same_car(seed, flow):
    _same_after_edits("car", seed, flow)


@fuzz(5)
@given(seed=st.integers(0, 2**32 - 1), flow=st.booleans())
def test_an_edit_that_keeps_the_meaning_loads_the_same_track(seed, flow):
    _same_after_edits("track", seed, flow)


def _same_after_edits(kind: str, seed: int, flow: bool) -> None:
    """(A seed, not a Hypothesis random: the edits draw once per line of a long file.)"""
    tried(f"accept:{kind}:same")
    rnd = random.Random(seed)
    path, load = LOADERS[kind]
    original = load(yamlio.load(path), str(path))
    text = _same_meaning(path.read_text(), rnd)
    doc = _reordered(yamlio.loads(text, file=str(path)), rnd)
    again = yaml.safe_dump(doc, default_flow_style=flow, sort_keys=False)
    edited = load(yamlio.loads(again, file=str(path)), str(path))
    if kind == "car":
        assert edited == original and edited.to_mapping() == original.to_mapping()
        return
    assert edited.length == original.length and edited.landmarks == original.landmarks
    assert sorted(edited.variants) == sorted(original.variants)
    for variant in original.variants:
        a, b = original.surface(variant), edited.surface(variant)
        for s in (0.0, 123.4, 0.5 * a.length, 0.9 * a.length):
            for n in (-5.0, 0.0, 7.0):
                assert np.array_equal(np.asarray(a.point(s, n), float), np.asarray(b.point(s, n), float))
            assert float(a.half_width_left(s)) == float(b.half_width_left(s))
            assert float(a.half_width_right(s)) == float(b.half_width_right(s))
