"""Hypothesis strategies and helpers shared by the fuzz tests."""

from __future__ import annotations

import copy
import os
import random
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from racesim.core.errors import RacesimError
from tests.hardening.fuzzcount import tried

ROOT = Path(__file__).resolve().parents[2]
CAR = ROOT / "cars" / "nascar_cup.yaml"
TRACK = ROOT / "tracks" / "darlington.yaml"
SCENARIO = ROOT / "scenarios" / "darlington.yaml"
WIND_TUNNEL = ROOT / "cars" / "data" / "nascar_wind_tunnel.csv"

#: A billion-laughs document (10**9 leaves once expanded).
BOMB = "\n".join(
    ["schema_version: 1", "a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    + [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)]
)

#: Numbers that break naive code: non-finite, huge, tiny, negative zero, big integers.
nasty_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e308, -1e308, 1e-320, 2**63, -(2**63), 10**400, float("nan"), float("inf")]),
    st.integers(-(10**30), 10**30),
)
scalars = st.one_of(
    st.none(),
    st.booleans(),
    nasty_numbers,
    st.text(max_size=12),
    st.sampled_from(["flat_ribbon", "variable_camber", "path_following", "open_loop", "replay", "perantoni"]),
    st.sampled_from(["os:system", "racesim.core.smooth:smooth_abs", "racesim.tyres.perantoni:PerantoniTyre", "a:b"]),
    st.sampled_from(["../cars/nascar_cup.yaml", "../tracks/darlington.yaml", "/etc/passwd", "", ".", "/"]),
)
values = st.recursive(
    scalars,
    lambda children: st.one_of(
        st.lists(children, max_size=4), st.dictionaries(st.text(max_size=8), children, max_size=4)
    ),
    max_leaves=16,
)


def paths(node: Any, prefix: tuple = (), *, max_list: int = 3) -> Iterator[tuple]:
    """Every key path of a nested document (only the first ``max_list`` items of each list, plus the last)."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield (*prefix, k)
            yield from paths(v, (*prefix, k), max_list=max_list)
    elif isinstance(node, list):
        idx = list(range(min(len(node), max_list)))
        if len(node) > max_list:
            idx.append(len(node) - 1)
        for i in idx:
            yield (*prefix, i)
            yield from paths(node[i], (*prefix, i), max_list=max_list)


def mutate(doc: Any, rnd: random.Random, value: Any, action: str, candidates: list[tuple]) -> Any:
    """A deep copy of ``doc`` with the node at a random path replaced, deleted or renamed."""
    data = copy.deepcopy(doc)
    path = rnd.choice(candidates)
    parent = data
    for part in path[:-1]:
        parent = parent[part]
    last = path[-1]
    if action == "replace":
        parent[last] = value
    elif action == "delete":
        del parent[last]
    elif action == "rename" and isinstance(parent, dict):
        parent[str(last) + "x"] = parent.pop(last)
    elif action == "scale" and isinstance(parent[last], (int, float)) and not isinstance(parent[last], bool):
        parent[last] = parent[last] * rnd.choice([-1.0, 0.0, 1e12, 1e-12, float("nan"), float("inf")])
    else:
        parent[last] = value
    return data


def only_racesim_errors(family: str, fn: Callable[[], Any]) -> Any:
    """Run ``fn``: success or a RacesimError, anything else propagates (and fails the test)."""
    tried(family)
    try:
        return fn()
    except RacesimError as exc:
        assert "\n" not in str(exc), f"message is not one line: {exc!s}"
        return exc


def mutate_text(text: str, rnd: random.Random, n: int) -> str:
    """``text`` with ``n`` random character-level edits (insert, delete, replace)."""
    chars = list(text)
    alphabet = "{}[]:,&*!|>-#'\"\n \t0123456789.eE+naifNAIF\x00\u00e9\ufeff"
    for _ in range(n):
        if not chars:
            chars.append(rnd.choice(alphabet))
            continue
        i = rnd.randrange(len(chars))
        op = rnd.randrange(3)
        if op == 0:
            chars.insert(i, rnd.choice(alphabet))
        elif op == 1:
            del chars[i]
        else:
            chars[i] = rnd.choice(alphabet)
    return "".join(chars)


#: nightly mode: ``RACESIM_FUZZ_NIGHTLY=N`` runs every fuzz test with N times its examples, randomised
#: (a new seed each run, even where ``CI`` is set and Hypothesis would otherwise derandomise), no database
NIGHTLY = os.environ.get("RACESIM_FUZZ_NIGHTLY", "")


def nightly_factor() -> int:
    """The example multiplier of the nightly mode (1 when it is off)."""
    if not NIGHTLY:
        return 1
    if not NIGHTLY.isdigit() or int(NIGHTLY) < 1:
        raise ValueError(f"RACESIM_FUZZ_NIGHTLY: expected a whole number >= 1, found {NIGHTLY!r}")
    return int(NIGHTLY)


def fuzz(max_examples: int) -> settings:
    """Hypothesis settings of a fuzz test: ``max_examples`` inputs (times the nightly factor), no deadline
    (first calls compile)."""
    factor = nightly_factor()
    nightly = {"derandomize": False, "database": None} if factor > 1 else {}
    return settings(
        max_examples=max_examples * factor,
        deadline=None,
        suppress_health_check=[
            HealthCheck.too_slow,
            HealthCheck.function_scoped_fixture,
            HealthCheck.data_too_large,
            HealthCheck.large_base_example,
        ],
        **nightly,
    )
