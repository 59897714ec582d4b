"""Linear-spring suspension: Appendix 5 static set-up and Appendix 4 chassis posture."""

from __future__ import annotations

import json

import attrs
import casadi as ca
import numpy as np
import pytest

from racesim.car import load_car
from racesim.cli import main
from racesim.core import params
from racesim.rigs.suspension_rig import downforce_loads, transfer_loads
from racesim.suspensions.linear_springs import LinearSprings

CAR = load_car("cars/nascar_cup.yaml")
SUS, CH = CAR.suspension, CAR.chassis
PAPER_X = np.array([0.0097592045181563, 0.0367479785516636, 0.0219149014210898, 0.0490871096396277])
PAPER_P = np.array([+0.00574605405375, -0.01226528258583, -0.00803785711365, +0.03167264562873])


def _check_paper_numbers(c, d, X, p):
    assert c == pytest.approx(-0.00025, abs=5e-6)  # MODEL_NOTES §5 (the paper prints c = 0.0)
    assert round(d, 4) == -0.0105
    np.testing.assert_allclose(X, PAPER_X, rtol=2e-4)
    # Preloads to 3e-4: the paper does not print its spring rates; even the rates its own numbers
    # imply (k = M g / (X + p)) leave 2.9e-4 on p_rr, so "about 2e-4" cannot be met closer than this.
    np.testing.assert_allclose(p, PAPER_P, rtol=3e-4)


def test_static_setup_reproduces_appendix_5():
    s = CAR.static_setup()
    _check_paper_numbers(s.c, s.d, s.X, s.p)


def test_check_json_prints_the_static_setup(capsys):
    assert main(["check", "cars/nascar_cup.yaml", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    st = out["static_setup"]
    assert st["order"] == ["fr", "fl", "rr", "rl"]
    _check_paper_numbers(st["c"], st["d"], st["X"], st["p"])
    assert out["aero"] == "polynomial"


def test_static_loads_give_the_table_a2_heights_and_zero_posture():
    fz = SUS.static_loads(CH)
    post = SUS.posture(fz, CH)
    assert float(post.front_ride_height) == pytest.approx(CH.p5[2], abs=1e-15)
    assert float(post.rear_ride_height) == pytest.approx(0.5 * (CH.p3[2] + CH.p4[2]), abs=1e-15)
    for v in (post.roll, post.pitch, post.heave):
        assert abs(float(v)) < 1e-15
    assert abs(float(SUS.fourth_equation(fz, CH))) < 1e-15  # (A13) holds in the garage
    np.testing.assert_allclose([float(x) for x in SUS.travel(fz, CH)], CAR.static_setup().X, rtol=1e-13)


def test_plane_is_the_least_squares_plane_through_the_corner_travels():
    rng = np.random.default_rng(5)
    base = np.array(SUS.static_loads(CH))
    xy = np.array([[CH.a, CH.w_f], [CH.a, -CH.w_f], [-CH.b, CH.w_r], [-CH.b, -CH.w_r]])
    k = np.array(SUS.rates())
    for _ in range(10):
        fz = base - rng.uniform(-2000, 4000, 4)  # not co-planar in general
        dX = (-fz + base) / k  # linear springs: change of travel from the garage
        A = np.column_stack([np.ones(4), -xy[:, 0], xy[:, 1]])  # w = heave - pitch x + roll y
        (heave, pitch, roll), *_ = np.linalg.lstsq(A, dX, rcond=None)
        h, pt, rl = (float(v) for v in SUS.chassis_plane(list(fz), CH))
        assert (h, pt, rl) == pytest.approx((heave, pitch, roll), rel=1e-10, abs=1e-15)
        post = SUS.posture(list(fz), CH)
        p5 = CH.p5
        assert float(post.front_ride_height) == pytest.approx(p5[2] - heave + pitch * p5[0] - roll * p5[1], rel=1e-12)


def test_coplanar_loads_match_a14_a15_a16():
    fz = transfer_loads(SUS, CH, 3000.0)  # split between the axles so that (A13) holds
    X = np.array([float(x) for x in SUS.travel(fz, CH)])
    dX = X - np.array(CAR.static_setup().X)
    assert abs(float(SUS.fourth_equation(fz, CH))) < 1e-15
    post = SUS.posture(fz, CH)
    assert float(post.roll) == pytest.approx((dX[0] - dX[1]) / (2 * CH.w_f), rel=1e-12)  # (A14) front
    assert float(post.roll) == pytest.approx((dX[2] - dX[3]) / (2 * CH.w_r), rel=1e-12)  # (A14) rear
    assert float(post.pitch) == pytest.approx(((dX[2] + dX[3]) / 2 - (dX[0] + dX[1]) / 2) / (CH.a + CH.b), rel=1e-12)
    a_eq_b = attrs.evolve(CH, a=1.4, b=1.4)
    fz_sym = transfer_loads(SUS, a_eq_b, 3000.0)
    dX = np.array([float(x) for x in SUS.travel(fz_sym, a_eq_b)]) - np.array(SUS.static_setup(a_eq_b).X)
    assert float(SUS.posture(fz_sym, a_eq_b).heave) == pytest.approx(dX.mean(), rel=1e-12)  # (A16) when a = b
    assert float(post.roll) > 0  # load moved to the right side: right side down


def test_downforce_lowers_the_car():
    heights = [SUS.posture(downforce_loads(SUS, CH, d), CH) for d in (0.0, 4e3, 8e3)]
    rear = [float(h.rear_ride_height) for h in heights]
    heave = [float(h.heave) for h in heights]
    assert rear[0] > rear[1] > rear[2]
    assert heave[0] < heave[1] < heave[2]
    # uniform 1 kN on each corner: heave from the closed form with the spring rates
    k = np.array(SUS.rates())
    fz = [f - 1000.0 for f in SUS.static_loads(CH)]
    dX = 1000.0 / k
    expected = (CH.b * dX[:2].mean() + CH.a * dX[2:].mean()) / (CH.a + CH.b)
    assert float(SUS.posture(fz, CH).heave) == pytest.approx(expected, rel=1e-12)


def test_posture_is_symbolic_in_the_loads_with_correct_derivatives():
    f = ca.SX.sym("fz", 4)
    post = SUS.posture([f[i] for i in range(4)], CH)
    out = ca.vertcat(post.front_ride_height, post.rear_ride_height, post.roll, post.pitch, post.heave)
    fn = ca.Function("posture", [f], [out, ca.jacobian(out, f)])
    fz0 = np.array(SUS.static_loads(CH)) - np.array([3000.0, 500.0, 2500.0, 200.0])
    val, jac = (np.array(v) for v in fn(fz0))
    ref = SUS.posture(list(fz0), CH)
    np.testing.assert_allclose(
        val.ravel(),
        [float(v) for v in (ref.front_ride_height, ref.rear_ride_height, ref.roll, ref.pitch, ref.heave)],
        rtol=1e-12,
    )
    for j in range(4):
        d = np.zeros(4)
        d[j] = 1.0
        fd = (np.array(fn(fz0 + d)[0]) - np.array(fn(fz0 - d)[0])).ravel() / 2
        np.testing.assert_allclose(jac[:, j], fd, rtol=1e-7, atol=1e-14)


def test_posture_is_symbolic_in_the_spring_rates_too():
    q = ca.SX.sym("q", len(SUS.parameter_vector()))
    twin, _ = SUS.symbolic(q)
    post = twin.posture(SUS.static_loads(CH), CH)
    fn = ca.Function("h", [q], [post.rear_ride_height])
    assert float(fn(SUS.parameter_vector())) == pytest.approx(0.5 * (CH.p3[2] + CH.p4[2]), abs=1e-14)
    # and in the chassis data (the model passes a symbolic view of Table A2)
    c = ca.SX.sym("c", len(params.flatten(CH)))
    view, _ = params.symbolic_view(CH, c, 0)
    fz = ca.SX.sym("fz", 4)
    post = SUS.posture([fz[i] for i in range(4)], view)
    fn = ca.Function("p", [fz, c], [post.front_ride_height, post.roll])
    loads = [f - 500.0 for f in SUS.static_loads(CH)]
    ref = SUS.posture(loads, CH)
    got = fn(loads, params.flatten(CH))
    assert float(got[0]) == pytest.approx(float(ref.front_ride_height), rel=1e-12)
    assert float(got[1]) == pytest.approx(float(ref.roll), rel=1e-12)


def test_bump_stops_are_off_by_default_and_stiffen_beyond_the_gap():
    assert SUS.params.bump_rate_front == 0.0 and SUS.params.bump_rate_rear == 0.0
    stops = LinearSprings(attrs.evolve(SUS.params, bump_rate_front=400e3, bump_gap_front=0.01, bump_smooth=1e-4))
    f = ca.SX.sym("f")
    base = SUS.static_loads(CH)
    X_static = CAR.static_setup().X
    travel = stops.travel([f, base[1], base[2], base[3]], CH)[0]
    k, kb = SUS.params.k_fr, 400e3
    dtravel = ca.Function("dX", [f], [travel, -ca.jacobian(travel, f)])  # d X / d |F|
    # static set-up unchanged (stops clear), travel at static loads equal within the smoothing
    assert stops.static_setup(CH) == SUS.static_setup(CH)
    bound = kb / (k + kb) * 1e-4**2 / (4 * 0.01)  # r bump_smooth^2 / (4 gap), as documented
    assert 0 < X_static[0] - float(dtravel(base[0])[0]) <= 1.001 * bound
    # below the stop: rate k; well beyond it: rate k + k_b
    assert 1 / float(dtravel(base[0] - 0.005 * k)[1]) == pytest.approx(k, rel=1e-3)
    far = base[0] - 0.03 * k
    assert 1 / float(dtravel(far)[1]) == pytest.approx(k + kb, rel=1e-3)
    # piecewise-linear force-travel law: F = k (X + p) + k_b (X - X_b) beyond the stop
    X = float(dtravel(far)[0])
    p_fr = CAR.static_setup().p[0]
    assert -far == pytest.approx(k * (X + p_fr) + kb * (X - (X_static[0] + 0.01)), abs=0.1)  # smoothing: 0.09 N
    # the linear suspension goes further down under the same load
    assert float(SUS.travel([far, *base[1:]], CH)[0]) > X
