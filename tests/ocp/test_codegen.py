"""The compiled-function cache: an unusable cache folder is a clear SolveError, and the simulator falls back."""

from __future__ import annotations

import casadi as ca
import pytest

from racesim.codegen import compile_functions
from racesim.errors import SolveError
from racesim.sim.compile import compiled


def _square() -> ca.Function:
    x = ca.SX.sym("x")
    return ca.Function("racesim_test_square", [x], [x * x])


def test_unwritable_cache_names_the_setting(tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("RACESIM_CACHE_DIR", str(blocker))
    with pytest.raises(SolveError, match=r"RACESIM_CACHE_DIR"):
        compile_functions([_square()], kind="ocp", prefix="lgr", flags=("-O1",))
    with pytest.warns(UserWarning, match="running the CasADi VM"):
        fn = compiled(_square())
    assert float(fn(3.0)) == 9.0  # the uncompiled Function


def test_compiled_library_is_cached_and_evaluates(tmp_path, monkeypatch):
    monkeypatch.setenv("RACESIM_CACHE_DIR", str(tmp_path))
    (fn,) = compile_functions([_square()], kind="jit", prefix="sq", flags=("-O1",))
    assert float(fn(4.0)) == 16.0
    libs = list((tmp_path / "jit").glob("sq_*.so"))
    assert len(libs) == 1 and not list((tmp_path / "jit").glob(".*"))  # no temporary left behind
    compile_functions([_square()], kind="jit", prefix="sq", flags=("-O1",))
    assert list((tmp_path / "jit").glob("sq_*.so")) == libs
