"""Polynomial aero map (Appendix 3): monomial order, fitter (A1)-(A6), forces (A7)-(A12), shipped data."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from racesim.aero import synthetic
from racesim.aero.fit import fit_aero, fit_csv, read_wind_tunnel
from racesim.aero.polynomial import (
    COEFFICIENTS,
    PolynomialAero,
    PolynomialAeroParams,
    design_matrix,
    exponents,
    monomials,
)
from racesim.car import load_car
from racesim.core.errors import ConfigError
from racesim.io import yamlio
from racesim.io.loading import load_component

ROOT = Path(__file__).resolve().parents[2]
CSV = ROOT / "cars" / "data" / "nascar_wind_tunnel.csv"
CAR = load_car(ROOT / "cars" / "nascar_cup.yaml")


def _lex_greater(a, b):
    """The paper's definition: x^a >lex x^b if the leftmost non-zero entry of a - b is positive."""
    diff = [x - y for x, y in zip(a, b)]
    nonzero = [d for d in diff if d != 0]
    return bool(nonzero) and nonzero[0] > 0


@pytest.mark.parametrize(("n", "d"), [(4, 3), (2, 2), (3, 4), (1, 3)])
def test_monomial_count_is_n_plus_d_choose_d(n, d):
    e = exponents(n, d)
    assert len(e) == math.factorial(n + d) // (math.factorial(n) * math.factorial(d))
    assert len(set(e)) == len(e)
    assert all(len(a) == n and sum(a) <= d and min(a) >= 0 for a in e)


def test_monomial_order_graded_then_descending_lex():
    e = exponents()
    assert len(e) == 35
    assert e[:5] == ((0, 0, 0, 0), (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))  # (A1): 1, x1, x2, ...
    assert e[5:8] == ((2, 0, 0, 0), (1, 1, 0, 0), (1, 0, 1, 0))
    assert e[15] == (3, 0, 0, 0) and e[-1] == (0, 0, 0, 3)  # ... x_n^d last
    for a, b in itertools.pairwise(e):
        assert sum(a) < sum(b) or (sum(a) == sum(b) and _lex_greater(a, b))


def test_symbolic_monomials_match_the_design_matrix():
    z = np.array([[0.3, -0.7, 0.2, 0.9], [1.1, 0.5, -0.4, -0.2]])
    phi = design_matrix(z)
    for row in range(2):
        np.testing.assert_allclose([float(m) for m in monomials(list(z[row]))], phi[row], rtol=1e-15)
    zs = ca.SX.sym("z", 4)
    f = ca.Function("m", [zs], [ca.vertcat(*monomials([zs[i] for i in range(4)]))])
    np.testing.assert_allclose(np.array(f(z[0])).ravel(), phi[0], rtol=1e-15)
    assert phi[0, 7] == pytest.approx(z[0, 0] * z[0, 2])  # x1 x3


def _random_inputs(rng, k):
    return np.column_stack(
        [
            rng.uniform(0.015, 0.060, k),
            rng.uniform(0.090, 0.150, k),
            rng.uniform(-0.035, 0.035, k),
            rng.uniform(-0.07, 0.07, k),
        ]
    )


def test_fitter_recovers_a_known_polynomial_to_round_off():
    rng = np.random.default_rng(7)
    offset, scale = (0.03, 0.12, 0.0, 0.01), (0.02, 0.03, 0.04, 0.06)
    truth = rng.normal(size=(35, 6))
    x = _random_inputs(rng, 300)
    y = design_matrix((x - offset) / np.array(scale)) @ truth
    fit = fit_aero(x, y, offset=offset, scale=scale)
    for j, name in enumerate(COEFFICIENTS):
        np.testing.assert_allclose(fit.fits[name].coefficients, truth[:, j], rtol=0, atol=1e-11)
        assert fit.fits[name].residual_norm < 1e-11 * np.linalg.norm(y[:, j])
    # automatic normalisation: other coefficients, same polynomial (inside the data, where the map does not
    # level off: test_the_map_levels_off_beyond_its_data)
    auto = fit_aero(x, y).aero()
    x_new = np.clip(_random_inputs(rng, 50), x.min(axis=0), x.max(axis=0))
    ref = design_matrix((x_new - offset) / np.array(scale)) @ truth
    for i, xi in enumerate(x_new):
        c = auto.coefficients(*xi)
        got = [float(getattr(c, name)) for name in COEFFICIENTS]
        np.testing.assert_allclose(got, ref[i], rtol=1e-10, atol=1e-10)


def test_a6_equals_the_directly_computed_residual_norm():
    x, y, _ = read_wind_tunnel(CSV)
    fit = fit_aero(x, y)
    z = (x - fit.offset) / np.array(fit.scale)
    phi = design_matrix(z)
    projector = np.eye(len(x)) - phi @ np.linalg.inv(phi.T @ phi) @ phi.T  # (A6) literally
    for j, name in enumerate(COEFFICIENTS):
        f = y[:, j]
        e = f - phi @ np.array(fit.fits[name].coefficients)  # (A3)
        assert fit.fits[name].residual_norm == pytest.approx(np.linalg.norm(e), rel=1e-9)
        assert fit.fits[name].residual_norm == pytest.approx(math.sqrt(f @ projector @ f), rel=1e-6)
        assert fit.fits[name].rms == pytest.approx(np.linalg.norm(e) / math.sqrt(len(f)), rel=1e-9)
        # (A5): the normal equations hold at the optimum
        np.testing.assert_allclose(phi.T @ e, 0.0, atol=1e-10 * np.linalg.norm(phi.T @ f))


def test_rank_deficient_design_is_a_config_error():
    x = _random_inputs(np.random.default_rng(3), 100)
    x[:, 2] = 0.01  # roll never varied
    with pytest.raises(ConfigError, match="rank-deficient"):
        fit_aero(x, np.ones((100, 6)))
    with pytest.raises(ConfigError, match="too few samples"):
        fit_aero(x[:20], np.ones((20, 6)))


def test_forces_and_moments_scale_with_speed_squared():
    aero = CAR.aero
    p = aero.params
    point = (0.03, 0.13, 0.01, -0.02)
    c = aero.coefficients(*point)
    one = aero.loads(1.0, *point)
    for u in (10.0, 45.0, 70.0):
        ld = aero.loads(u, *point)
        q = 0.5 * p.rho * p.area * u * u
        assert float(ld.f_ax) == pytest.approx(q * float(c.cd_x), rel=1e-14)  # (A7)
        assert float(ld.f_ay) == pytest.approx(q * float(c.cd_y), rel=1e-14)  # (A8)
        assert float(ld.f_az) == pytest.approx(q * float(c.cd_z), rel=1e-14)  # (A9)
        assert float(ld.m_ax) == pytest.approx(q * float(c.cm_x) * p.moment_arm, rel=1e-14)  # (A10)
        assert float(ld.m_ay) == pytest.approx(q * float(c.cm_y) * p.moment_arm, rel=1e-14)  # (A11)
        assert float(ld.m_az) == pytest.approx(q * float(c.cm_z) * p.moment_arm, rel=1e-14)  # (A12)
        for name in ("f_ax", "f_ay", "f_az", "m_ax", "m_ay", "m_az"):
            assert float(getattr(ld, name)) == pytest.approx(u * u * float(getattr(one, name)), rel=1e-13)


def test_symbolic_evaluation_matches_floats_and_finite_differences():
    aero = CAR.aero
    x = ca.SX.sym("x", 5)
    ld = aero.loads(x[0], x[1], x[2], x[3], x[4])
    out = ca.vertcat(ld.f_ax, ld.f_ay, ld.f_az, ld.m_ax, ld.m_ay, ld.m_az)
    fn = ca.Function("a", [x], [out, ca.jacobian(out, x)])
    x0 = np.array([60.0, 0.03, 0.12, 0.01, 0.02])
    val, jac = (np.array(v) for v in fn(x0))
    ref = aero.loads(*x0)
    np.testing.assert_allclose(val.ravel(), [float(ref.f_ax), float(ref.f_ay), float(ref.f_az),
                                             float(ref.m_ax), float(ref.m_ay), float(ref.m_az)], rtol=1e-12)  # fmt: skip
    steps = np.array([1e-3, 1e-6, 1e-6, 1e-6, 1e-6])
    for j in range(5):
        dx = np.zeros(5)
        dx[j] = steps[j]
        fd = (np.array(fn(x0 + dx)[0]) - np.array(fn(x0 - dx)[0])).ravel() / (2 * steps[j])
        np.testing.assert_allclose(jac[:, j], fd, rtol=1e-6, atol=1e-6 * np.abs(jac).max())


def test_shipped_csv_regenerates_exactly():
    assert synthetic.csv_text() == CSV.read_text(encoding="utf-8")
    assert "SYNTHETIC" in CSV.read_text(encoding="utf-8").splitlines()[0]


def test_car_ships_the_fit_of_the_shipped_csv():
    fit, _ = fit_csv(CSV)
    shipped = CAR.aero.params
    assert isinstance(CAR.aero, PolynomialAero)
    np.testing.assert_allclose(shipped.input_offset, fit.offset, rtol=1e-14)
    np.testing.assert_allclose(shipped.input_scale, fit.scale, rtol=1e-14)
    for name in COEFFICIENTS:
        np.testing.assert_allclose(getattr(shipped, name), fit.fits[name].coefficients, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(shipped.fit_rms, [fit.fits[n].rms for n in COEFFICIENTS], rtol=1e-12)
    assert shipped.fit_samples == fit.samples
    assert (shipped.rho, shipped.area, shipped.moment_arm) == (1.156, 2.24, 2.794)  # Table A2
    text = (ROOT / "cars" / "nascar_cup.yaml").read_text(encoding="utf-8")
    assert "SYNTHETIC" in text[: text.index("chassis:")]


def test_fit_error_is_small_against_the_coefficients():
    for _name, rms in zip(COEFFICIENTS, CAR.aero.params.fit_rms):
        assert 0 < rms < 0.01
    # the noise is uniform +-0.002 (RMS 0.00115): the fit cannot do much better than the noise on CD_x
    assert CAR.aero.params.fit_rms[0] > 0.9 * 0.002 / math.sqrt(3)


def test_shipped_map_is_physically_plausible():
    """MODEL_NOTES §9: C_D 0.35-0.40, downforce 6-9 kN at 70 m/s rising as the splitter comes down,
    rear-biased balance, side force and yaw moment growing with side-slip."""
    aero, ch = CAR.aero, CAR.chassis
    ld = aero.loads(70.0, 0.035, 0.130, 0.0, 0.0)
    drag, down = -float(ld.f_ax), -float(ld.f_az)
    assert 0.35 <= -float(ld.coefficients.cd_x) <= 0.40
    assert 6e3 <= down <= 9e3
    front_share = (float(ld.m_ay) + ch.b * down) / ((ch.a + ch.b) * down)  # M_ay = a D_f - b D_r
    assert 0.2 < front_share < 0.5  # rear-biased
    downforce = [-float(aero.loads(70.0, f, 0.13, 0.0, 0.0).f_az) for f in (0.060, 0.045, 0.035, 0.025)]
    assert all(b > a for a, b in itertools.pairwise(downforce))
    side = [float(aero.loads(70.0, 0.035, 0.13, 0.0, math.radians(b)).f_ay) for b in (0, 1, 2, 4)]
    yaw = [float(aero.loads(70.0, 0.035, 0.13, 0.0, math.radians(b)).m_az) for b in (0, 1, 2, 4)]
    assert all(b < a for a, b in itertools.pairwise(side))  # positive side-slip: side force to the left, growing
    assert all(abs(b) > abs(a) for a, b in itertools.pairwise(yaw))
    assert drag == pytest.approx(-float(ld.coefficients.cd_x) * 0.5 * 1.156 * 2.24 * 70.0**2)


def test_wrong_coefficient_count_is_a_config_error(tmp_path):
    data = CAR.aero.to_mapping()
    data["cd_z"] = data["cd_z"][:34]
    with pytest.raises(ConfigError, match="cd_z"):
        load_component("aero", data, file="car.yaml", key="aero")
    data = CAR.aero.to_mapping()
    data["input_scale"] = [0.02, 0.0, 1.0, 1.0]
    with pytest.raises(ConfigError):
        load_component("aero", data, file="car.yaml", key="aero")
    f = tmp_path / "aero.yaml"
    yamlio.dump(f, {"schema_version": 1, **CAR.aero.to_mapping()})
    again = load_component("aero", str(f.name), file=str(tmp_path / "car.yaml"), key="aero")
    assert again == CAR.aero


def test_params_need_all_six_coefficients():
    with pytest.raises(TypeError):
        PolynomialAeroParams(cd_x=(0.0,) * 35)  # type: ignore[call-arg]


def test_shipped_map_rides_at_the_paper_ride_heights():
    """The map's calibration target (racesim/aero/synthetic.py): with the Appendix 5 springs the car
    rides near the paper's Fig. 9 heights, 35 mm front / 130 mm rear on the straights, 25-30 / 115 mm in
    Turns 1-2. A steady straight-line state at 78 m/s and the steady apex of Turn 1-2 (s = 500 m)."""
    import casadi as ca
    import numpy as np

    from racesim.model import CarOnTrack
    from racesim.qss.envelope import _FREE, SteadyStates
    from racesim.track import load_track

    model = CarOnTrack(CAR, load_track(ROOT / "tracks" / "darlington.yaml").surface("curved"))
    ss = SteadyStates(model, np.array([1000.0, 500.0]))

    def heights(i, r, speed):
        x = [0.0] * len(model.states)
        x[model.states.index["u"]] = speed
        for k, name in enumerate(_FREE):
            x[model.states.index[name]] = r["w"][k]
        out = model.outputs_q_fn(x, r["w"][len(_FREE) :], ca.DM.zeros(len(model.controls)), ss.q[:, i],
                                 model.parameters)  # fmt: skip
        names = model.output_names
        out = np.asarray(out).ravel()
        return 1e3 * out[names.index("front_ride_height")], 1e3 * out[names.index("rear_ride_height")]

    straight = ss.solve_station(0, speed=78.0)
    assert straight["success"]
    front, rear = heights(0, straight, 78.0)
    assert 25.0 < front < 40.0 and 120.0 < rear < 140.0
    apex = ss.solve_station(1)
    assert apex["success"]
    front_turn, rear_turn = heights(1, apex, apex["y"])
    assert 10.0 < front_turn < front and 105.0 < rear_turn < 125.0


def test_the_map_levels_off_beyond_its_data():
    """Inside the normalised range [-1, 1] an input is used as it is; beyond, it approaches 1 + margin with
    value, slope and curvature continuous at the edge (C2), and the map's side force stops growing."""
    from racesim.aero.polynomial import level_off

    z = ca.SX.sym("z")
    f = ca.Function("f", [z], [level_off(z, 0.25)])
    df = ca.Function("df", [z], [ca.jacobian(level_off(z, 0.25), z)])
    d2f = ca.Function("d2f", [z], [ca.hessian(level_off(z, 0.25), z)[0]])
    for edge in (1.0, -1.0):
        below, above = edge * (1 - 1e-7), edge * (1 + 1e-7)
        assert float(f(below)) == pytest.approx(float(f(above)), abs=1e-6)
        assert float(df(below)) == pytest.approx(1.0) and float(df(above)) == pytest.approx(1.0, abs=1e-6)
        assert float(d2f(below)) == pytest.approx(0.0) and float(d2f(above)) == pytest.approx(0.0, abs=1e-5)
    assert float(f(0.3)) == 0.3 and float(f(50.0)) == pytest.approx(1.25) and float(f(-50.0)) == pytest.approx(-1.25)
    assert float(level_off(3.0, float("inf"))) == 3.0
    _, hi = CAR.aero.fit_range()[3]
    side = [float(CAR.aero.loads(60.0, 0.035, 0.125, 0.0, b).f_ay) for b in (hi, 2 * hi, 4 * hi)]
    assert abs(side[2]) < 1.3 * abs(side[0]) and side[2] == pytest.approx(side[1], rel=1e-3)
