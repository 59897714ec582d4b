"""The compiled-function cache: an unusable cache folder is a clear SolveError, and the simulator falls back."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest

from racesim.core.codegen import compile_functions, compile_keyed
from racesim.core.errors import SolveError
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


@pytest.mark.parametrize("damage", ["truncated", "garbage", "no_record"])
def test_a_damaged_cached_library_is_built_again_not_loaded(tmp_path, monkeypatch, damage):
    """A cached library whose content is not the one recorded beside it (truncated, overwritten, or without
    the record) is built again: loading a truncated one killed the solve with SIGBUS."""
    monkeypatch.setenv("RACESIM_CACHE_DIR", str(tmp_path))
    compile_functions([_square()], kind="ocp", prefix="lgr", flags=("-O1",))
    (lib,) = (tmp_path / "ocp").glob("*.so")
    record = lib.with_name(lib.name + ".sha256")
    good = lib.read_bytes()
    assert record.read_text().strip() == hashlib.sha256(good).hexdigest()
    if damage == "truncated":
        lib.write_bytes(good[: len(good) // 3])
    elif damage == "garbage":
        lib.write_bytes(b"\x7fELF not a library" * 100)
    else:
        record.unlink()
    # in a child process: loading the damaged file, were it loaded, may kill the process
    code = (
        "import casadi as ca\nfrom racesim.core.codegen import compile_functions\n"
        "x = ca.SX.sym('x')\nf = ca.Function('racesim_test_square', [x], [x * x])\n"
        "(g,) = compile_functions([f], kind='ocp', prefix='lgr', flags=('-O1',))\nprint(float(g(3.0)))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "RACESIM_CACHE_DIR": str(tmp_path)})  # fmt: skip
    assert done.returncode == 0 and done.stdout.strip() == "9.0", done.stderr
    assert record.read_text().strip() == hashlib.sha256(lib.read_bytes()).hexdigest()  # rebuilt and recorded


def test_loading_a_fast_math_library_keeps_subnormal_numbers(tmp_path):
    """A library compiled with ``-ffast-math`` (the simulator's default flags) must not switch the whole process
    to flush-to-zero: it is linked without the flags (in a child process, as the mode cannot be undone)."""
    code = (
        "import casadi as ca, numpy as np\nfrom racesim.core.codegen import compile_functions\n"
        "x = ca.SX.sym('x')\nf = ca.Function('racesim_test_square', [x], [x * x])\n"
        "(g,) = compile_functions([f], kind='jit', prefix='fm', flags=('-O3', '-ffast-math'))\n"
        "assert float(g(3.0)) == 9.0\nprint(float(np.float64(5e-324) * 1.0) > 0.0)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "RACESIM_CACHE_DIR": str(tmp_path)})  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "True"  # the smallest subnormal survives a multiplication


def _keyed_build(calls: list[int], scale: float = 1.0):
    def build():
        calls.append(1)
        x = ca.SX.sym("x")
        return [ca.Function("racesim_test_keyed", [x], [scale * x * x])], {"rows": np.arange(4, dtype=np.int64)}

    return build


def test_a_keyed_library_is_found_without_building(tmp_path, monkeypatch):
    """compile_keyed builds (forms the functions, generates C code) only when the key has no library."""
    monkeypatch.setenv("RACESIM_CACHE_DIR", str(tmp_path))
    calls: list[int] = []
    args = dict(kind="ocp", prefix="kt", flags=("-O1",))
    (fn,), arrays = compile_keyed("model A", ["racesim_test_keyed"], _keyed_build(calls), **args)
    assert calls == [1] and float(fn(3.0)) == 9.0
    np.testing.assert_array_equal(arrays["rows"], np.arange(4))
    (fn,), arrays = compile_keyed("model A", ["racesim_test_keyed"], _keyed_build(calls, 2.0), **args)
    assert calls == [1] and float(fn(3.0)) == 9.0  # loaded: the caller vouches that the key decides the code
    np.testing.assert_array_equal(arrays["rows"], np.arange(4))
    (fn,), _ = compile_keyed("model B", ["racesim_test_keyed"], _keyed_build(calls, 2.0), **args)
    assert calls == [1, 1] and float(fn(3.0)) == 18.0 and len(list((tmp_path / "ocp").glob("kt_*.so"))) == 2


def test_a_damaged_keyed_array_file_is_built_again(tmp_path, monkeypatch):
    monkeypatch.setenv("RACESIM_CACHE_DIR", str(tmp_path))
    calls: list[int] = []
    args = dict(kind="ocp", prefix="kt", flags=("-O1",))
    compile_keyed("model A", ["racesim_test_keyed"], _keyed_build(calls), **args)
    (arrays_file,) = (tmp_path / "ocp").glob("kt_*.npz")
    arrays_file.write_bytes(b"not a zip file")
    (fn,), arrays = compile_keyed("model A", ["racesim_test_keyed"], _keyed_build(calls), **args)
    assert calls == [1, 1] and float(fn(2.0)) == 4.0
    np.testing.assert_array_equal(arrays["rows"], np.arange(4))
    with pytest.raises(ValueError, match="not"):
        compile_keyed("model C", ["another_name"], _keyed_build(calls), **args)
