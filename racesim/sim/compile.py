"""The simulator's step compiled to C and loaded (:mod:`racesim.core.codegen`, cache ``$RACESIM_CACHE_DIR/jit``).

A second run with the same model and driver loads the shared library without compiling. Any
failure falls back to the CasADi virtual machine (the uncompiled Function) with a warning.
"""

from __future__ import annotations

import os
import warnings

import casadi as ca

from racesim.core.codegen import compile_functions, compile_keyed
from racesim.core.errors import SolveError


def compiled(fn: ca.Function, *, flags: tuple[str, ...] | None = None) -> ca.Function:
    """``fn`` as a compiled external Function (same name, inputs and outputs).

    ``flags`` default to ``$RACESIM_JIT_FLAGS`` or ``-O3 -march=native -ffast-math`` (NaNs are still caught: the events test the recorded rows).
    """
    if flags is None:
        flags = tuple(os.environ.get("RACESIM_JIT_FLAGS", "-O3 -march=native -ffast-math").split())
    try:
        try:  # found by the serialised Function (0.2 s for a Darlington step) without generating C code (0.7 s)
            key = fn.serialize()
        except RuntimeError:  # a node CasADi cannot serialise: the key is the generated code
            return compile_functions([fn], kind="jit", prefix=fn.name(), flags=flags)[0]
        return compile_keyed(key, [fn.name()], lambda: ([fn], {}), kind="jit", prefix=fn.name(), flags=flags)[0][0]
    except (SolveError, OSError, RuntimeError) as exc:
        warnings.warn(f"compiling {fn.name()} failed ({exc}): running the CasADi VM", stacklevel=2)
        return fn
