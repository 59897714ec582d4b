"""A cold guess on a collocation mesh: the time state and the rate chains start consistent."""

from __future__ import annotations

import math

import numpy as np
import pytest

from racesim.car import load_car
from racesim.chassis import CORNERS
from racesim.model.car_on_track import CarOnTrack
from racesim.ocp import lgr
from racesim.ocp.guess import InitialGuess, guess_on_mesh
from racesim.ocp.mesh import Mesh
from tests.model.test_car_on_track import ring


@pytest.fixture(scope="module")
def model():
    from pathlib import Path

    car = load_car(Path(__file__).resolve().parents[2] / "cars" / "nascar_cup.yaml")
    return CarOnTrack(car, ring(200.0, 0.0))


def _residuals(problem, mesh, X, U, Z):
    """Unscaled DAE residuals at the collocation points (rows: nx differential, then nz algebraic)."""
    n = mesh.n_collocation
    dX = np.empty((problem.nx, n))
    for k, (h, N) in enumerate(zip(mesh.h, mesh.degrees)):
        o = int(mesh.offsets[k])
        dX[:, o : o + N] = (2.0 / h) * (X[:, o : o + N + 1] @ lgr.differentiation_matrix(int(N)).T)
    q = problem.local_data(mesh.collocation_points())
    return np.asarray(problem.dae.map(n)(X[:, :-1], dX, Z, U, q, problem.parameters), dtype=float)


def test_time_and_rate_rows_start_at_zero_on_an_uneven_mesh(model):
    problem = model.lap_problem()
    L = problem.length
    rng = np.random.default_rng(3)
    breaks = np.sort(np.concatenate([[0.0, L], rng.uniform(0.0, L, 100)]))
    mesh = Mesh(breaks, rng.integers(2, 5, len(breaks) - 1))
    s = np.linspace(0.0, L, 2000, endpoint=False)
    u = 30.0 + 5.0 * np.sin(2 * math.pi * s / L)  # m/s
    t = np.concatenate([[0.0], np.cumsum(np.diff(s) / u[:-1])])  # a rough time, on purpose
    values = {"u": u, "t": t, "delta": 0.05 * np.sin(6 * math.pi * s / L)}
    for i, c in enumerate(CORNERS):
        values[f"kappa_{c}"] = -0.02 * (1 + np.cos(4 * math.pi * s / L + i))
    X, U, Z = guess_on_mesh(problem, mesh, InitialGuess(s, values))
    res = _residuals(problem, mesh, X, U, Z)
    names = list(model.residual_names)
    nominal = np.asarray(problem.residual_nominal)
    for name in ["t", "delta", "delta_rate", *(f"kappa_{c}" for c in CORNERS)]:
        i = names.index(name)
        assert np.max(np.abs(res[i])) / nominal[i] < 1e-8, name
    # the rates are the time derivatives of the profile: d(delta)/dt = u d(delta)/ds on the centre line
    sc = mesh.collocation_points()
    u_c = np.interp(sc, s, u, period=L)
    expected = u_c * 0.05 * (6 * math.pi / L) * np.cos(6 * math.pi * sc / L)
    got = X[problem.states.index["delta_rate"], :-1]
    assert np.max(np.abs(got - expected)) < 0.05 * np.max(np.abs(expected))


def test_without_a_time_state_the_guess_is_only_interpolated(model):
    import attrs

    problem = attrs.evolve(model.lap_problem(), time_state=None)
    mesh = Mesh.uniform(problem.length, 20, 3)
    s = np.linspace(0.0, problem.length, 50, endpoint=False)
    X, _, _ = guess_on_mesh(problem, mesh, InitialGuess(s, {"delta": 0.05 * np.ones_like(s), "u": 30 + 0 * s}))
    assert np.all(X[problem.states.index["delta_rate"]] == 0.0)
