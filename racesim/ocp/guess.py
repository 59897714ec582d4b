"""Initial guesses: arrays on any s grid, interpolated onto a collocation mesh.

A guess is ``InitialGuess(s, values)`` with ``values`` a name -> array mapping on the grid ``s``
(m), e.g. produced by a quasi-steady solver. Periodic variables are interpolated periodically
over the lap; the ``non_periodic`` states (e.g. time) linearly with end extrapolation. Missing
variables get ``default`` (0 unless given per name), clipped into their bounds.
"""

from __future__ import annotations

from collections.abc import Mapping

import attrs
import numpy as np

from racesim.ocp.mesh import Mesh
from racesim.ocp.problem import LapProblem
from racesim.variables import VariableSet


@attrs.frozen(eq=False)
class InitialGuess:
    """Variable values on an s grid (m)."""

    s: np.ndarray = attrs.field(converter=lambda a: np.asarray(a, dtype=float).reshape(-1))
    values: Mapping[str, np.ndarray] = attrs.field(factory=dict)
    defaults: Mapping[str, float] = attrs.field(factory=dict)

    @classmethod
    def constant(cls, **values: float) -> InitialGuess:
        return cls(np.array([0.0]), {}, dict(values))


def _interp(grid: np.ndarray, vals: np.ndarray, at: np.ndarray, length: float, periodic: bool) -> np.ndarray:
    vals = np.asarray(vals, dtype=float).reshape(-1)
    if vals.size == 1:
        return np.full(at.size, float(vals[0]))
    if vals.size != grid.size:
        raise ValueError(f"guess array has {vals.size} values on a grid of {grid.size}")
    if periodic:
        return np.interp(at, grid, vals, period=length)
    slope_lo = (vals[1] - vals[0]) / (grid[1] - grid[0])
    slope_hi = (vals[-1] - vals[-2]) / (grid[-1] - grid[-2])
    out = np.interp(at, grid, vals)
    out = np.where(at < grid[0], vals[0] + slope_lo * (at - grid[0]), out)
    return np.where(at > grid[-1], vals[-1] + slope_hi * (at - grid[-1]), out)


def _fill(group: VariableSet, guess: InitialGuess, at: np.ndarray, length: float, non_periodic: set[str]) -> np.ndarray:
    out = np.zeros((len(group), at.size))
    for i, var in enumerate(group):
        if var.name in guess.values:
            out[i] = _interp(guess.s, guess.values[var.name], at, length, var.name not in non_periodic)
        else:
            out[i] = guess.defaults.get(var.name, 0.0)
        out[i] = np.clip(out[i], var.lower, var.upper)
    return out


def guess_on_mesh(problem: LapProblem, mesh: Mesh, guess: InitialGuess | None) -> tuple[np.ndarray, ...]:
    """Unscaled X (nx, nodes), U (nu, points), Z (nz, points) from a guess (None: defaults only)."""
    guess = guess or InitialGuess(np.array([0.0]))
    nonp = set(problem.non_periodic)
    X = _fill(problem.states, guess, mesh.state_nodes(), problem.length, nonp)
    sc = mesh.collocation_points()
    U = _fill(problem.controls, guess, sc, problem.length, nonp)
    Z = _fill(problem.algebraics, guess, sc, problem.length, nonp)
    for name, value in problem.non_periodic.items():
        X[problem.states.index[name], 0] = value
    return X, U, Z
