"""Fuzzing the sweep-file loader (racesim.sweep.config / spec): random documents, mutations of the
shipped sweep files and of a scenario's ``sweep:`` section, character edits of their text and random
``--set`` strings. Each input must load (and, loaded, make its points) or raise a RacesimError with a
one-line message; counts go to tests.hardening.fuzzcount ("sweep:*")."""

from __future__ import annotations

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from racesim.io import yamlio
from racesim.sweep import load_sweep, parse_set
from racesim.sweep import spec as sweep_spec
from tests.hardening.strategies import ROOT, SCENARIO, fuzz, mutate, mutate_text, only_racesim_errors, paths, values

SHIPPED = sorted((ROOT / "scenarios").glob("*sweep*.yaml")) + sorted((ROOT / "scenarios").glob("*lhs*.yaml"))


def _load_and_points(path):
    """Load, then make the points (a too-big point set must be refused, not made)."""
    cfg = load_sweep(path)
    pts = sweep_spec.points(cfg.dims, cfg.method, count=cfg.count, seed=cfg.seed)
    assert 1 <= len(pts) <= sweep_spec.MAX_POINTS
    return cfg


def _write(folder, doc, rnd):
    path = folder / f"sweep_{rnd.randrange(10**9)}.yaml"
    path.write_text(yaml.safe_dump(doc, allow_unicode=True) if not isinstance(doc, str) else doc)
    return path


@pytest.fixture(scope="module")
def shipped():
    assert len(SHIPPED) >= 2
    docs = []
    for p in SHIPPED:
        doc = yaml.safe_load(p.read_text())
        doc["scenario"] = str(SCENARIO)  # absolute: the fuzzed copies live in a temporary folder
        docs.append(doc)
    return docs


def test_shipped_sweep_files_load():
    for p in SHIPPED:
        cfg = load_sweep(p)
        assert cfg.dims and len(sweep_spec.points(cfg.dims, cfg.method, count=cfg.count, seed=cfg.seed)) >= 5


@fuzz(150)
@given(values, st.randoms(use_true_random=False))
def test_random_sweep_documents(tmp_path, doc, rnd):
    if isinstance(doc, dict) and rnd.random() < 0.7:  # mostly shaped like a sweep file, to get past the schema
        doc = {
            "schema_version": 1,
            "scenario": str(SCENARIO),
            "parameters": doc,
            **({"method": doc} if rnd.random() < 0.2 else {}),
        }
    only_racesim_errors("sweep:random", lambda: _load_and_points(_write(tmp_path, doc, rnd)))


@fuzz(300)
@given(values, st.sampled_from(["replace", "delete", "rename", "scale"]), st.randoms(use_true_random=False))
def test_mutated_shipped_sweep_files(tmp_path, shipped, value, action, rnd):
    doc = rnd.choice(shipped)
    bad = mutate(doc, rnd, value, action, list(paths(doc)))
    only_racesim_errors("sweep:mutated", lambda: _load_and_points(_write(tmp_path, bad, rnd)))


@fuzz(150)
@given(values, st.sampled_from(["replace", "delete", "rename", "scale"]), st.randoms(use_true_random=False))
def test_mutated_scenario_sweep_section(tmp_path, shipped, value, action, rnd):
    scenario = yamlio.load(SCENARIO)
    section = {k: v for k, v in rnd.choice(shipped).items() if k not in ("schema_version", "scenario")}
    scenario["sweep"] = mutate(section, rnd, value, action, list(paths(section)))
    scenario["car"] = str(ROOT / "cars" / "nascar_cup.yaml")
    scenario["track"] = str(ROOT / "tracks" / "darlington.yaml")
    only_racesim_errors("sweep:section", lambda: _load_and_points(_write(tmp_path, scenario, rnd)))


@fuzz(200)
@given(st.integers(1, 12), st.randoms(use_true_random=False))
def test_character_edits_of_shipped_text(tmp_path, n, rnd):
    text = rnd.choice(SHIPPED).read_text().replace("darlington.yaml", str(SCENARIO))
    only_racesim_errors("sweep:text", lambda: _load_and_points(_write(tmp_path, mutate_text(text, rnd, n), rnd)))


@fuzz(200)
@given(
    st.one_of(
        st.text(max_size=30),
        st.builds(
            lambda p, a, b, c: f"{p}={a}:{b}{c}",
            st.sampled_from(["car.suspension.k_rl", "suspension.k_rr", "", "car.", "x=y"]),
            st.sampled_from(["40e3", "nan", "inf", "-1e308", "", "1e999", "0x10"]),
            st.sampled_from(["80e3", "nan", "", "1e400"]),
            st.sampled_from(["", ":5", ":0", ":-1", ":1e3", ":x", ":5:6", ":99999999999999999999"]),
        ),
    )
)
def test_set_strings(text):
    only_racesim_errors("sweep:--set", lambda: parse_set(text))
