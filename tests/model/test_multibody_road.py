"""The multibody car's road contact (racesim.model.multibody_road): the projection of a point onto a
Surface against a root-finder on the surface's own numeric centre line."""

from __future__ import annotations

import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from racesim.model.multibody_road import SurfaceRoad
from tests.model.test_car_on_track import ring

ROOT = Path(__file__).resolve().parents[2]


def _darlington():
    from racesim.scenario import load_scenario

    return load_scenario(ROOT / "scenarios" / "darlington.yaml").surface_model("curved")


def _oracle(surface, p: np.ndarray, s_guess: float) -> tuple[float, float, np.ndarray, np.ndarray]:
    """``s`` where ``(p - x_C(s)) . t(s) = 0`` (brentq on the numeric centre line), ``n``, the road point
    ``x_P(s, n)`` and the downward normal ``m - (dm/dn) n`` (normalised) there."""

    def g(s: float) -> float:
        return float((p - surface.centre.position(np.array([s]))[0]) @ surface.frame(np.array([s]))[0][:, 0])

    s = brentq(g, s_guess - 10.0, s_guess + 10.0, xtol=1e-12)
    R = surface.frame(np.array([s]))[0]
    n = float((p - surface.centre.position(np.array([s]))[0]) @ R[:, 1])
    a = surface.centre.spline(np.array([s]))[0, 5:8]
    slope = n * (2 * a[0] + n * (3 * a[1] + 4 * n * a[2]))
    normal = R[:, 2] - slope * R[:, 1]
    return s, n, surface.position(s, n)[0], normal / np.linalg.norm(normal)


@pytest.mark.parametrize("which", ["darlington_curved", "ring_23m_banked"])
def test_a_wheel_centre_projects_onto_the_road_as_a_root_finder_puts_it(which: str) -> None:
    """Points 0.33 m above the road (a wheel centre), up to 2 m along the road from the reference ``s`` and
    anywhere across it, on the curved Darlington (variable camber) and on a 23 m ring banked 10 deg (the
    corpus' tightest corners): ``s``, ``n`` and the road point agree with a root-finder to 1e-5 m and the
    normal to 1e-5 (1.1e-6 at most measured). The earlier projection (three slope-one Newton steps from the
    reference) missed the road point by 5e-5 m on Darlington and 3.4 cm on the ring."""
    surface = _darlington() if which == "darlington_curved" else ring(23.0, math.radians(10.0), n=96)
    road = SurfaceRoad(surface)
    p_sym, s_sym = ca.MX.sym("p", 3), ca.MX.sym("s")
    found = road.under(p_sym, s_sym)
    under = ca.Function("under", [p_sym, s_sym], [found["s"], found["n"], found["point"], found["normal"]])
    rng = np.random.default_rng(7)
    worst = np.zeros(4)
    for _ in range(40):
        s0 = rng.uniform(0.0, surface.length)
        n0 = rng.uniform(-0.9, 0.9) * min(float(surface.half_width_left(s0)), float(surface.half_width_right(s0)))
        point = surface.position(s0, n0)[0]
        _, _, _, normal0 = _oracle(surface, point + 1e-9, s0)
        p = point - 0.33 * normal0  # the normal points down: the centre is above the road
        s_ref = s0 + rng.uniform(-2.0, 2.0)
        s, n, x_p, normal = _oracle(surface, p, s0)
        got = [np.asarray(v, float).ravel() for v in under(p, s_ref)]
        ds = (float(got[0][0]) - s + surface.length / 2) % surface.length - surface.length / 2
        worst = np.maximum(worst, [abs(ds), abs(got[1][0] - n), np.linalg.norm(got[2] - x_p),
                                   np.linalg.norm(got[3] - normal)])  # fmt: skip
    assert worst[0] < 1e-5 and worst[1] < 1e-5, worst
    assert worst[2] < 1e-5 and worst[3] < 1e-5, worst
    assert worst.max() > 0.0  # a projection, not the oracle's own values


def test_the_projection_rate_is_the_rate_of_the_projected_s() -> None:
    """``under_many(..., velocities)``'s ``s_rate``: for a point moving across and along the curved
    Darlington's Turn 1, ``ds/dt`` agrees with the central difference of the projected ``s`` over 1 ms to
    1e-5 relative."""
    surface = _darlington()
    road = SurfaceRoad(surface)
    p_sym, v_sym, s_sym = ca.MX.sym("p", 3), ca.MX.sym("v", 3), ca.MX.sym("s")
    s_of = ca.Function("s_of", [p_sym, s_sym], [road.under(p_sym, s_sym)["s"]])
    rate = ca.Function("rate", [p_sym, v_sym, s_sym], [road.under_many([p_sym], s_sym, [v_sym])[0]["s_rate"]])
    for s0, n0 in ((300.0, 5.0), (420.0, -6.0), (1400.0, 3.0)):
        R = surface.frame(np.array([s0]))[0]
        p = surface.position(s0, n0)[0] - 0.5 * R[:, 2]
        velocity = 60.0 * R[:, 0] + 4.0 * R[:, 1] - 0.3 * R[:, 2]
        dt = 1e-3
        s_plus = float(s_of(p + dt * velocity, s0))
        s_minus = float(s_of(p - dt * velocity, s0))
        expected = (s_plus - s_minus) / (2 * dt)
        s_here = float(s_of(p, s0))
        assert float(rate(p, velocity, s_here)) == pytest.approx(expected, rel=1e-5)
        assert abs(expected - 60.0) > 0.3  # the lateral offset and the curvature matter
