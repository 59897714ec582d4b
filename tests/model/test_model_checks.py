"""Checks of the assembled model (issue [E]) that can fail: load balance in a left turn, the planar
power balance, the m = 0 reduction to the legacy flat-ribbon kinematics, time vs distance domain,
and a finite-difference check of the residual Jacobian."""

from __future__ import annotations

import math
from pathlib import Path

import attrs
import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from racesim.car import load_car
from racesim.model import CarOnTrack
from racesim.model.energy import power_balance
from racesim.model.stepper import StageSolver, track_data
from racesim.qss.envelope import SteadyStates
from racesim.surfaces.camber import VariableCamber
from racesim.surfaces.ribbon import FlatRibbon
from racesim.surfaces.road import CamberParams, RibbonParams
from racesim.track import load_track
from tests.model.test_car_on_track import ring

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def car():
    return load_car(ROOT / "cars" / "nascar_cup.yaml")


def camber_ring(radius: float, bank: float, *, wobble: float, a: tuple[float, float, float], n: int = 64):
    """Anticlockwise level circle, bank ``bank + wobble sin(2 theta)`` and camber ``m = a2 n^2 + a3 n^3 + a4 n^4``
    (``a_j`` constant; ``a = (0, 0, 0)`` is the flat ribbon)."""
    L = 2 * math.pi * radius
    s = np.arange(n) * (L / n)
    full = np.full(n, 1.0)
    return VariableCamber(
        CamberParams(
            length=L,
            s=tuple(s),
            theta=tuple(-s / radius),
            mu=tuple(np.zeros(n)),
            phi=tuple(-(bank + wobble * np.sin(4 * math.pi * s / L))),
            half_width_left=tuple(7.5 * full),
            half_width_right=tuple(7.5 * full),
            a2=tuple(a[0] * full),
            a3=tuple(a[1] * full),
            a4=tuple(a[2] * full),
            turns=-1.0,
        )
    )


def state(model: CarOnTrack, **values: float) -> np.ndarray:
    x = np.zeros(len(model.states))
    for k, v in values.items():
        x[model.states.index[k]] = v
    return x


def controls(model: CarOnTrack, **values: float) -> np.ndarray:
    u = np.zeros(len(model.controls))
    for k, v in values.items():
        u[model.controls.index[k]] = v
    return u


class Rates:
    """``x'`` and the loads ``z`` that zero ``model.dae_fn`` at ``(x, u, q, q_s)`` (Newton on the scaled rows)."""

    def __init__(self, model: CarOnTrack) -> None:
        nx, nz, nu = len(model.states), len(model.algebraics), len(model.controls)
        w = ca.SX.sym("w", nx + nz)
        par = ca.SX.sym("par", nx + nu + 2 * model.nq)
        x, u, qq = par[:nx], par[nx : nx + nu], par[nx + nu :]
        r = model.dae_fn(x, w[:nx], w[nx:], u, qq, model.parameters) / model.residual_nominal
        self.solver = ca.rootfinder("rates", "newton", ca.Function("r", [w, par], [r]), {"abstol": 1e-13})
        self.nx = nx
        self.w = np.concatenate([np.zeros(nx), -np.full(nz, 4000.0)])

    def __call__(self, x: np.ndarray, u: np.ndarray, qq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self.w = np.asarray(self.solver(self.w, np.concatenate([x, u, np.ravel(qq)]))).ravel()
        return self.w[: self.nx], self.w[self.nx :]


def outputs(model: CarOnTrack, x, z, u, qq) -> dict[str, float]:
    vals = np.asarray(model.outputs_q_fn(x, z, u, qq, model.parameters)).ravel()
    return dict(zip(model.output_names, vals))


# ---------------------------------------------------------------------------------- left-turn loads
@pytest.mark.parametrize("bank_deg", [0.0, 24.0])
def test_left_turn_loads_balance_gravity_aero_and_centripetal(car, bank_deg):
    """Steady apex state on a 250 m left-hand ring: the four loads (negative) carry gravity's normal
    component, the downforce and the normal component of the centripetal acceleration.

    Independent reference: the mass centre (height h above the road) runs on a horizontal circle of
    radius ``R_cg = R - h sin(beta)`` (the road normal tilts outward by beta) with angular speed
    ``Omega = s_dot / R``; the downward normal's horizontal part points outward, so
    ``a . e_z = -Omega^2 R_cg sin(beta)`` and ``sum F_z = -(M g cos(beta) + downforce + M Omega^2 R_cg sin(beta))``.
    The right-hand (outside) tyres carry more than the left-hand ones.
    """
    R, beta = 250.0, math.radians(bank_deg)
    model = CarOnTrack(car, ring(R, beta, n=32))
    ss = SteadyStates(model, np.array([100.0]))
    apex = ss.apex_speed()
    assert apex["success"]
    w = ss.unpack(apex["w"][:, 0])
    x = state(model, u=apex["speed"][0], **{k: w[k] for k in ("v", "chi", "omega_z", "delta")})
    for c in ("fr", "fl", "rr", "rl"):
        x[model.states.index[f"kappa_{c}"]] = w[f"kappa_{c}"]
    z = np.array([w[f"fz_{c}"] for c in ("fr", "fl", "rr", "rl")])
    out = outputs(model, x, z, np.zeros(5), ss.q[:, 0])
    ch = car.chassis
    Om = out["s_dot"] / R
    expected = -(
        ch.mass * ch.g * math.cos(beta)
        + out["downforce"]
        + ch.mass * Om**2 * (R - ch.h * math.sin(beta)) * math.sin(beta)
    )
    assert z.sum() == pytest.approx(expected, rel=1e-6)
    assert out["downforce"] > 1000.0  # the aero term is really in the sum
    assert x[model.states.index["omega_z"]] < 0  # a left turn
    assert -z[0] > -z[1] and -z[2] > -z[3]  # fr > fl, rr > rl
    # in-plane: the inward acceleration's components on body y and x (e_y . inward = -cos(beta) cos(chi),
    # e_x . inward = -cos(beta) sin(chi)) are met by tyres, gravity and aero together
    inward = Om**2 * (R - ch.h * math.sin(beta))
    chi = x[model.states.index["chi"]]
    assert out["F_y"] / ch.mass == pytest.approx(-inward * math.cos(beta) * math.cos(chi), rel=1e-6)
    assert out["F_x"] / ch.mass == pytest.approx(-inward * math.cos(beta) * math.sin(chi), abs=1e-6 * inward)


# ---------------------------------------------------------------------------------- power balance
@pytest.mark.parametrize(
    "values",
    [
        dict(u=42.0, v=0.4, n=1.5, chi=0.03, omega_z=-0.19, delta=-0.02, kappa_rr=0.03, kappa_rl=0.02),
        dict(
            u=60.0,
            v=-0.8,
            n=-2.0,
            chi=-0.05,
            omega_z=-0.10,
            delta=-0.03,
            kappa_fr=-0.04,
            kappa_fl=-0.05,
            kappa_rr=-0.03,
            kappa_rl=-0.04,
        ),
    ],
    ids=["driving", "braking"],
)
def test_power_balance_on_a_level_ring(car, values):
    """Flat level ring: d/dt(1/2 M (u^2 + v^2) + 1/2 I_zz omega_z^2) = sum F . v_contact + P_aero exactly.

    The state is not steady (x' from the residual), so all of (47), (48), (49) and the slip kinematics
    enter. Roll/pitch inertia terms vanish (omega_x = omega_y = 0 on a level plane), gravity does no
    work, the loads none either. Slip losses (drive power minus contact power) are positive per tyre.
    """
    model = CarOnTrack(car, ring(250.0, 0.0, n=32))
    x = state(model, **values)
    u = controls(model, delta_acc=0.3, kappa_rate_rr=0.1)
    qq = model.local_data(np.array([50.0]))
    xp, z = Rates(model)(x, u, qq)
    out = outputs(model, x, z, u, qq)
    assert abs(out["omega_x"]) < 1e-14 and abs(out["omega_y"]) < 1e-14
    pb = power_balance(model, x, xp, z, u, qq)
    assert abs(pb["E_kin_rate"]) > 1e4  # a real transient (W)
    assert pb["P_gravity"] == pytest.approx(0.0, abs=1e-9)
    assert pb["E_kin_rate"] == pytest.approx(pb["P_tyre"] + pb["P_aero"], rel=1e-9, abs=1e-6)
    assert pb["E_kin_rate"] == pytest.approx(pb["P_drive"] - pb["P_slip"] + pb["P_aero"], rel=1e-9, abs=1e-6)
    for c in ("fr", "fl", "rr", "rl"):
        assert pb[f"P_slip_{c}"] > 0.0
    assert pb["P_aero"] < 0.0  # drag takes energy


def test_power_balance_holds_on_a_straight_incline(car):
    """A long straight with a 5 % grade (a plane): the gravity power G . v enters the balance."""
    L, n = 20_000.0, 16
    s = np.arange(n) * (L / n)
    grade = math.atan(0.05)
    # a closed 'circuit' that is a straight incline locally: very large level ring, tilted in mu here
    surf = VariableCamber(
        CamberParams(
            length=L,
            s=tuple(s),
            theta=tuple(-s * 2 * math.pi / L),
            mu=tuple(grade * np.cos(2 * math.pi * s / L)),
            phi=tuple(np.zeros(n)),
            half_width_left=tuple(np.full(n, 7.5)),
            half_width_right=tuple(np.full(n, 7.5)),
            a2=tuple(np.zeros(n)),
            a3=tuple(np.zeros(n)),
            a4=tuple(np.zeros(n)),
            turns=-1.0,
        )
    )
    model = CarOnTrack(car, surf)
    x = state(model, u=40.0, v=0.2, chi=0.01, omega_z=-0.01, kappa_rr=0.03, kappa_rl=0.03)
    u = controls(model)
    qq = model.local_data(np.array([0.0]))  # mu = grade (climbing), Omega_y = mu' = 0 here
    xp, z = Rates(model)(x, u, qq)
    out = outputs(model, x, z, u, qq)
    pb = power_balance(model, x, xp, z, u, qq)
    p_grav = -car.chassis.mass * car.chassis.g * math.sin(grade) * out["s_dot"]
    assert pb["P_gravity"] == pytest.approx(p_grav, rel=1e-9)
    # omega_x, omega_y are O(1/L) here: the balance holds to their (neglected) size
    assert pb["imbalance"] == pytest.approx(0.0, abs=1e-4 * abs(pb["P_gravity"]))


# ---------------------------------------------------------------------------------- m = 0 reduction
def test_zero_camber_surface_gives_the_flat_ribbon_model(car):
    """VariableCamber with a_j = 0 and FlatRibbon on the same (varying-bank) centre line: same residual."""
    vc = camber_ring(250.0, math.radians(20.0), wobble=math.radians(4.0), a=(0.0, 0.0, 0.0))
    fr = FlatRibbon(RibbonParams(**{f.name: getattr(vc.params, f.name) for f in attrs.fields(RibbonParams)}))
    m_vc, m_fr = CarOnTrack(car, vc), CarOnTrack(car, fr)
    rng = np.random.default_rng(1)
    for s in (0.0, 123.4, 777.0):
        x = state(m_vc, u=45.0, v=0.5, n=2.0, chi=0.04, omega_z=-0.2, delta=-0.02, delta_rate=0.1, kappa_rr=0.02)
        xp = rng.normal(size=len(x)) * 1e-2
        z = -np.array([5000.0, 3000.0, 6000.0, 3500.0])
        u = rng.normal(size=5)
        r_vc = np.asarray(m_vc.dae_fn(x, xp, z, u, m_vc.local_data(np.array([s])), m_vc.parameters)).ravel()
        r_fr = np.asarray(m_fr.dae_fn(x, xp, z, u, m_fr.local_data(np.array([s])), m_fr.parameters)).ravel()
        assert np.abs(r_vc).max() > 1.0
        np.testing.assert_allclose(r_vc, r_fr, rtol=1e-13, atol=1e-9)


@pytest.mark.parametrize("bank_deg", [0.0, 24.0])
def test_flat_ribbon_rows_match_the_legacy_kinematics(car, bank_deg):
    """m = 0, constant bank (Omega_x = 0): the n and chi rows are MODEL_NOTES §4's
    s_dot = (u cos xi - v sin xi)/(1 - n Oz), n_dot = u sin xi + v cos xi, xi_dot = wz - Oz s_dot, xi = chi,
    with Oz = -cos(bank)/R (a left turn)."""
    R, beta = 250.0, math.radians(bank_deg)
    model = CarOnTrack(car, ring(R, beta, n=32))
    qq = model.local_data(np.array([40.0]))
    Oz = -math.cos(beta) / R
    assert qq[model.local_names.index("Omega_z"), 0] == pytest.approx(Oz, rel=1e-9)
    rng = np.random.default_rng(7)
    for _ in range(4):
        uu, vv, n, chi, wz = (
            30 + 40 * rng.random(),
            rng.normal(),
            rng.uniform(-6, 6),
            rng.normal() * 0.2,
            -0.2 * rng.random(),
        )
        x = state(model, u=uu, v=vv, n=n, chi=chi, omega_z=wz)
        xp = rng.normal(size=len(x)) * 1e-2
        s_dot = (uu * math.cos(chi) - vv * math.sin(chi)) / (1 - n * Oz)
        n_dot = uu * math.sin(chi) + vv * math.cos(chi)
        chi_dot = wz - Oz * s_dot
        r = np.asarray(model.dae_fn(x, xp, -np.full(4, 4000.0), np.zeros(5), qq, model.parameters)).ravel()
        out = outputs(model, x, -np.full(4, 4000.0), np.zeros(5), qq)
        assert out["s_dot"] == pytest.approx(s_dot, rel=1e-12)
        i_n, i_chi = model.residual_names.index("n"), model.residual_names.index("chi")
        assert r[i_n] == pytest.approx(xp[model.states.index["n"]] * s_dot - n_dot, abs=1e-12)
        assert r[i_chi] == pytest.approx(xp[model.states.index["chi"]] * s_dot - chi_dot, abs=1e-12)


# ---------------------------------------------------------------------------------- time vs distance
def test_time_and_distance_domain_trajectories_agree(car):
    """30 m on a cambered ring of varying bank (omega_x, omega_y and dq/ds all non-zero), controls held:
    integrating x' from dae_fn in s and xdot from model.equations in t (the simulator's stage solver)
    reaches the same states at the same s (both to 1e-10 tolerances)."""
    surf = camber_ring(250.0, math.radians(20.0), wobble=math.radians(4.0), a=(-2e-3, 1e-4, -5e-6))
    model = CarOnTrack(car, surf)
    u = controls(model, delta_acc=0.05, kappa_rate_rr=0.02, kappa_rate_rl=0.01, kappa_rate_fr=-0.01)
    x0 = state(model, u=45.0, v=0.3, n=1.0, chi=0.02, omega_z=-0.18, delta=-0.015, kappa_rr=0.01, kappa_rl=0.01)
    s0, s1 = 100.0, 130.0

    def qq_at(s: float) -> np.ndarray:
        q, qs = track_data(surf, s)
        return np.concatenate([np.asarray(q).ravel(), np.asarray(qs).ravel()])

    rates = Rates(model)
    sol_s = solve_ivp(
        lambda s, x: rates(x, u, qq_at(s))[0], (s0, s1), x0, method="DOP853", rtol=1e-11, atol=1e-11, dense_output=True
    )
    assert sol_s.success
    out0 = outputs(model, x0, rates(x0, u, qq_at(s0))[1], u, qq_at(s0))
    assert abs(out0["omega_x"]) > 1e-3 and abs(out0["omega_y"]) > 1e-3

    stage = StageSolver(model, newton_iterations=8)
    names = model.sim_states.names
    ocp_to_sim = [model.states.index[n] for n in names[1:]]
    w = [np.concatenate([np.zeros(3), -np.full(4, 4000.0)])]

    def f_t(t: float, xs: np.ndarray) -> np.ndarray:
        q, qs = track_data(surf, xs[0])
        xdot, w[0], res = stage.fn(xs, u, q, qs, w[0])
        assert float(res) < 1e-8
        return np.asarray(xdot).ravel()

    xs0 = np.concatenate([[s0], x0[ocp_to_sim]])
    t_end = float(sol_s.y[model.states.index["t"], -1])
    sol_t = solve_ivp(f_t, (0.0, t_end), xs0, method="DOP853", rtol=1e-11, atol=1e-11, dense_output=True)
    assert sol_t.success
    for s in np.linspace(s0 + 5, s1, 4):
        xs_ = sol_s.sol(s)
        xt = sol_t.sol(xs_[model.states.index["t"]])
        assert xt[0] == pytest.approx(s, abs=1e-7)
        scale = np.array([model.states[n].nominal for n in names[1:]])
        err = np.abs(xt[1:] - xs_[ocp_to_sim]) / scale
        assert err.max() < 1e-7, dict(zip(names[1:], err))
    # the run really moved the states (not a trivial agreement)
    assert abs(sol_s.y[model.states.index["v"], -1] - x0[model.states.index["v"]]) > 0.05


# ---------------------------------------------------------------------------------- Jacobian
def test_residual_jacobian_matches_central_differences(car):
    """ca.jacobian of dae_fn w.r.t. (x, x', z, u) at a Turn 2 state on the curved Darlington surface,
    against central differences (step 1e-5 of each variable's nominal)."""
    surface = load_track(ROOT / "tracks" / "darlington.yaml").surface("curved")
    model = CarOnTrack(car, surface)
    qq = model.local_data(np.array([700.0]))
    x = state(
        model,
        u=65.0,
        v=0.6,
        n=2.5,
        chi=0.03,
        omega_z=-0.35,
        delta=-0.025,
        delta_rate=0.05,
        kappa_fr=-0.002,
        kappa_fl=-0.001,
        kappa_rr=0.015,
        kappa_rl=0.012,
        t=9.0,
    )
    rng = np.random.default_rng(3)
    xp = rng.normal(size=len(x)) * np.array([v.nominal for v in model.states]) / 100.0
    z = -np.array([7000.0, 3000.0, 6500.0, 2500.0])
    u = rng.normal(size=5) * 0.1
    nx, nz = len(x), 4
    W = ca.SX.sym("w", 2 * nx + nz + 5)
    r = model.dae_fn(W[:nx], W[nx : 2 * nx], W[2 * nx : 2 * nx + nz], W[2 * nx + nz :], qq, model.parameters)
    fr = ca.Function("r", [W], [r])
    fj = ca.Function("J", [W], [ca.jacobian(r, W)])
    w0 = np.concatenate([x, xp, z, u])
    nom = np.concatenate(
        [[v.nominal for v in model.states], [v.nominal / 10 for v in model.states], [5000.0] * nz, [1.0] * 5]
    )
    J = np.asarray(fj(w0))
    J_fd = np.zeros_like(J)
    for k in range(len(w0)):
        h = 1e-5 * nom[k]
        e = np.zeros_like(w0)
        e[k] = h
        J_fd[:, k] = (np.asarray(fr(w0 + e)) - np.asarray(fr(w0 - e))).ravel() / (2 * h)
    # compare column by column in the variable's own scale, row by row in the residual's
    Js, Jfs = J * nom / model.residual_nominal[:, None], J_fd * nom / model.residual_nominal[:, None]
    err = np.abs(Js - Jfs)
    assert err.max() < 1e-6 * max(1.0, np.abs(Js).max()), np.unravel_index(err.argmax(), err.shape)
    assert np.abs(Js).max() > 1.0
    # a deliberately wrong derivative is caught: drop the steer column
    Jbad = Js.copy()
    Jbad[:, model.states.index["delta"]] = 0.0
    assert np.abs(Jbad - Jfs).max() > 1e-3
