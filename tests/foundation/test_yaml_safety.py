"""YAML reading: safe loader only, alias bombs and oversize files refused; fuzzing the car loader."""

from __future__ import annotations

import random

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from racesim.car import car_from_mapping
from racesim.core.errors import ConfigError
from racesim.io import atomic, yamlio
from racesim.scenario import scenario_from_mapping
from tests.hardening.strategies import mutate, paths


def test_python_tags_are_not_executed():
    with pytest.raises(ConfigError, match="not valid YAML"):
        yamlio.loads("!!python/object/apply:os.system ['echo hacked']", file="evil.yaml")


def test_alias_bomb_is_refused_quickly():
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 9):
        refs = ", ".join([f"*a{i - 1}"] * 10)
        lines.append(f"a{i}: &a{i} [{refs}]")
    with pytest.raises(ConfigError, match="alias bomb"):
        yamlio.loads("\n".join(lines), file="bomb.yaml")


def test_oversize_file_is_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(yamlio, "MAX_BYTES", 100)
    p = tmp_path / "big.yaml"
    p.write_text("a: " + "1" * 200)
    with pytest.raises(ConfigError, match="larger than"):
        yamlio.load(p)


def test_syntax_error_names_line(tmp_path):
    p = tmp_path / "broken.yaml"
    p.write_text("a: [1, 2\nb: 3\n")
    with pytest.raises(ConfigError, match=r"broken.yaml: not valid YAML at line"):
        yamlio.load(p)


def test_missing_file():
    with pytest.raises(ConfigError, match="file not found"):
        yamlio.load("/nonexistent/car.yaml")


def test_atomic_write_leaves_no_partial_file(tmp_path, monkeypatch):
    target = tmp_path / "out.json"
    target.write_text("old")

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr("os.replace", boom)
    with pytest.raises(OSError):
        atomic.atomic_write_text(target, "new")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


yaml_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
)
yaml_values = st.recursive(
    yaml_scalars,
    lambda children: st.one_of(
        st.lists(children, max_size=4), st.dictionaries(st.text(max_size=8), children, max_size=4)
    ),
    max_leaves=20,
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(yaml_values)
def test_random_documents_only_raise_config_error(doc):
    for loader in (car_from_mapping, scenario_from_mapping):
        try:
            loader(doc, file="random.yaml")
        except ConfigError:
            pass


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.randoms(use_true_random=False), yaml_values, st.sampled_from(["replace", "delete", "rename"]))
def test_mutated_car_file_only_raises_config_error(car_file_data, rnd: random.Random, value, action):
    candidates = list(paths(car_file_data, max_list=10**9))  # every path, every list item
    data = mutate(car_file_data, rnd, value, action, candidates)
    try:
        car_from_mapping(data, file="mutated.yaml")
    except ConfigError:
        pass


@pytest.fixture(scope="module")
def car_file_data():
    from pathlib import Path

    return yaml.safe_load((Path(__file__).resolve().parents[2] / "cars" / "nascar_cup.yaml").read_text())


def _check(path):
    from racesim.cli import main

    return main(["check", str(path)])


def test_a_key_written_twice_is_refused_with_both_lines(tmp_path, car_file, capsys):
    text = car_file.read_text()
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("k_fr:"))
    bad = tmp_path / "car.yaml"
    bad.write_text(text.replace(line, f"{line}\n{line.split(':')[0]}: 1.0e3", 1))
    assert _check(bad) == 2
    err = capsys.readouterr().err
    first = text.splitlines().index(line) + 1
    assert str(bad) in err and "key 'k_fr' appears twice" in err and f"lines {first} and {first + 1}" in err
    assert err.count("\n") == 1
    assert _check(car_file) == 0  # the shipped file has no such key


def test_a_merged_key_may_be_overridden():
    assert yamlio.loads("base: &b {k: 1, m: 2}\nthis:\n  <<: *b\n  k: 3\n")["this"] == {"k": 3, "m": 2}


@pytest.mark.parametrize(("value", "what"), [("190:20:30", "base-60"), ("410_135", "'_' separators"),
                                             ("4.1_0e5", "'_' separators")])  # fmt: skip
def test_base_60_numbers_and_digit_separators_are_refused(tmp_path, car_file, capsys, value, what):
    text = car_file.read_text()
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("p_max:"))
    bad = tmp_path / "car.yaml"
    bad.write_text(text.replace(line, line.split(":")[0] + f": {value}", 1))
    assert _check(bad) == 2
    err = capsys.readouterr().err
    assert what in err and value in err and str(bad) in err
    assert yamlio.loads(f"name: '{value}'\n") == {"name": value}  # quoted, it is text


def test_a_csv_number_with_digit_separators_is_refused():
    from racesim.io.csvio import parse_csv

    assert parse_csv("a,b\n1000,2\n").column("a")[0] == 1000.0
    with pytest.raises(ConfigError, match=r"line 2, column 1 \('a'\): bad value.*1_000"):
        parse_csv("a,b\n1_000,2\n", file="t.csv")
