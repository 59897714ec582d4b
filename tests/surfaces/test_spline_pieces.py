"""The symbolic spline (piece lookup and Horner's rule) against scipy's B-spline it was made from."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from racesim.surfaces.splines import PeriodicSpline


@pytest.fixture(scope="module")
def spline() -> PeriodicSpline:
    rng = np.random.default_rng(7)
    length = 1234.5
    s = np.sort(rng.uniform(0.0, length, 160))
    s[0] = 0.0  # a grid starts at the start line
    values = np.column_stack(
        [np.sin(2 * np.pi * k * s / length) + 0.1 * rng.standard_normal(len(s)) for k in (1, 3, 7)]
    )
    return PeriodicSpline(s, values, length)


def _points(spline: PeriodicSpline) -> np.ndarray:
    knots = np.asarray(spline.pieces()[0]).ravel()
    rng = np.random.default_rng(1)
    inside = rng.uniform(0.0, spline.length, 400)
    return np.r_[
        inside, knots, knots[1:-1] - 1e-9, spline.length - 1e-12, -3.0, -spline.length - 0.5, 2.7 * spline.length
    ]


@pytest.mark.parametrize("order", [0, 1, 2])
def test_every_order_equals_scipy_everywhere_and_beyond_the_lap(spline, order):
    x = ca.MX.sym("s")
    f = ca.Function("f", [x], [spline.symbolic(x, order)])
    s = _points(spline)
    got = np.asarray(f.map(len(s))(s.reshape(1, -1))).T
    want = spline(s, order)
    scale = np.max(np.abs(want), axis=0)
    np.testing.assert_allclose(got / scale, want / scale, rtol=0, atol=1e-12)


def test_the_derivative_of_the_graph_is_the_next_order(spline):
    x = ca.MX.sym("s")
    value = spline.symbolic(x, 0)
    f = ca.Function("f", [x], [ca.jacobian(value, x), ca.jacobian(ca.jacobian(value, x), x)])
    s = _points(spline)[:50]
    d1, d2 = (np.asarray(v).T for v in f.map(len(s))(s.reshape(1, -1)))
    np.testing.assert_allclose(d1, spline(s, 1), rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(d2, spline(s, 2), rtol=1e-9, atol=1e-9)


def test_a_nan_distance_gives_nan_and_reads_nothing_out_of_range(spline):
    x = ca.MX.sym("s")
    f = ca.Function("f", [x], [spline.symbolic(x, 0)])
    for bad in (np.nan, np.inf, -np.inf):
        assert np.all(np.isnan(np.asarray(f(bad))))
