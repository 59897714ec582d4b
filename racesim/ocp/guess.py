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

from racesim.core.variables import VariableSet
from racesim.ocp import lgr
from racesim.ocp.mesh import Mesh
from racesim.ocp.problem import LapProblem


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
    if problem.rate_chains and problem.time_state is not None:
        collocated_rates(problem, mesh, X, U, Z)
    return X, U, Z


def collocated_rates(problem: LapProblem, mesh: Mesh, X: np.ndarray, U: np.ndarray, Z: np.ndarray) -> None:
    """Make the time state and the rate variables of ``problem.rate_chains`` consistent on ``mesh``, in place.

    A profile sampled at its own stations and interpolated onto the mesh satisfies ``dt/ds = 1 / s_dot``
    and ``dx/dt = y`` only roughly: the collocation polynomial of ``x`` over an interval has its own
    slope. On a road course the slip-ratio and steer rows then start hundreds of scaled units from zero
    where the profile brakes or turns in, and IPOPT spends its first iterations there with tiny steps.
    Here ``s_dot`` at each collocation point is the model's own (read from the time row of the DAE), the
    time state is integrated on the mesh so that its row is zero, and then each ``y`` is set so that its
    row is zero: every row of ``rate_chains`` reads ``dx/dt - (y + f) = 0`` with ``f`` free of ``y``, so
    ``y + residual`` is ``y``'s consistent value (clipped into its bounds).
    """
    states, controls = problem.states, problem.controls
    it = states.index[problem.time_state]
    q = np.asarray(problem.local_data(mesh.collocation_points()), dtype=float)
    dt_ds = _derivatives(mesh, X[it : it + 1])[0]
    res = _residuals(problem, mesh, X, U, Z, q)
    s_dot = (res[it] + 1.0) / np.where(np.abs(dt_ds) > 1e-9, dt_ds, 1e-9)  # the row is s_dot dt/ds - 1
    if not np.all(np.isfinite(s_dot)) or np.any(s_dot <= 0.0):
        return  # a guess that drives backwards: leave it as it is
    for k, (h, N) in enumerate(zip(mesh.h, mesh.degrees)):  # (2/h) D t = 1 / s_dot at the N points
        o = int(mesh.offsets[k])
        D = lgr.differentiation_matrix(int(N))
        rhs = 0.5 * h / s_dot[o : o + N] - D[:, 0] * X[it, o]
        X[it, o + 1 : o + N + 1] = np.linalg.solve(D[:, 1:], rhs)
    names = list(states.names)
    for x_name, y_name in problem.rate_chains:  # the row of x reads dx/dt - (y + f) = 0, f free of y
        ix = names.index(x_name)
        res = _residuals(problem, mesh, X, U, Z, q)[ix]
        if y_name in states.index:
            iy, var = states.index[y_name], states[y_name]
            X[iy, :-1] = np.clip(X[iy, :-1] + res, var.lower, var.upper)
            X[iy, -1] = X[iy, 0]  # periodic
        else:
            iy, var = controls.index[y_name], controls[y_name]
            U[iy] = np.clip(U[iy] + res, var.lower, var.upper)


def _derivatives(mesh: Mesh, X: np.ndarray) -> np.ndarray:
    """``dX/ds`` at the collocation points: ``(2/h) D X`` interval by interval (MODEL_NOTES §7)."""
    out = np.empty((X.shape[0], mesh.n_collocation))
    for k, (h, N) in enumerate(zip(mesh.h, mesh.degrees)):
        o = int(mesh.offsets[k])
        out[:, o : o + N] = (2.0 / h) * (X[:, o : o + N + 1] @ lgr.differentiation_matrix(int(N)).T)
    return out


def _residuals(
    problem: LapProblem, mesh: Mesh, X: np.ndarray, U: np.ndarray, Z: np.ndarray, q: np.ndarray
) -> np.ndarray:
    """The unscaled DAE residuals at the collocation points, with the collocated state derivatives."""
    dae = problem.dae.map(mesh.n_collocation)
    return np.asarray(dae(X[:, :-1], _derivatives(mesh, X), Z, U, q, problem.parameters), dtype=float)
