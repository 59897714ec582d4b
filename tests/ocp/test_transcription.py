"""The assembled NLP derivatives (interval blocks scattered into the global matrices) against CasADi AD."""

from __future__ import annotations

import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from racesim.ocp.casadi_lgr import CasadiLGR
from racesim.ocp.mesh import Mesh
from racesim.ocp.transcription import LGRTranscription

sys.path.insert(0, str(Path(__file__).parent))
from problems import lq_problem


@pytest.mark.parametrize("expand", [True, False])
def test_assembled_derivatives_match_casadi_ad(expand: bool) -> None:
    pb = lq_problem(10.0, 1.0, 0.5, dae=True, time_state=True, u_max=0.3)
    mesh = Mesh([0.0, 1.0, 2.5, 4.0, 7.0, 10.0], [3, 4, 3, 5, 4])
    nlp = LGRTranscription(pb, mesh, expand=expand)
    w, P = nlp.nlp["x"], nlp.nlp["p"]
    rng = np.random.default_rng(1)
    w0 = rng.uniform(-1.5, 1.5, nlp.nw)
    P0 = nlp.parameter_values() * rng.uniform(0.5, 1.5, nlp.nlp["p"].numel())  # h, q, p all non-trivial
    lg = rng.normal(size=nlp.ng_total)
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", nlp.ng_total)
    lag = lam_f * nlp.nlp["f"] + ca.dot(lam_g, nlp.nlp["g"])
    ref_jac = ca.Function("j", [w, P], [ca.jacobian(nlp.nlp["g"], w)])(w0, P0)
    ref_grad = ca.Function("g", [w, P], [ca.gradient(nlp.nlp["f"], w)])(w0, P0)
    ref_hess = ca.Function("h", [w, P, lam_f, lam_g], [ca.triu(ca.hessian(lag, w)[0])])(w0, P0, 0.7, lg)
    g, jac = nlp.jac_g(w0, P0)
    np.testing.assert_allclose(np.array(g).ravel(), np.array(ca.Function("g", [w, P], [nlp.nlp["g"]])(w0, P0)).ravel())
    f, grad = nlp.grad_f(w0, P0)
    hess = nlp.hess_lag(w0, P0, 0.7, lg)
    scale = 1.0 + np.abs(np.array(ca.densify(ref_hess))).max()
    np.testing.assert_allclose(np.array(ca.densify(jac)), np.array(ca.densify(ref_jac)), atol=1e-12)
    np.testing.assert_allclose(np.array(grad).ravel(), np.array(ref_grad).ravel(), atol=1e-12)
    np.testing.assert_allclose(np.array(ca.densify(hess)), np.array(ca.densify(ref_hess)), atol=1e-12 * scale)
    assert hess.sparsity().is_triu() and jac.nnz() == ref_jac.nnz()
    # finite-difference check of one Jacobian column (catches a wrong variable layout, not just AD)
    k = nlp.nw // 2
    e = np.zeros(nlp.nw)
    e[k] = 1e-6
    gp = np.array(ca.Function("g", [w, P], [nlp.nlp["g"]])(w0 + e, P0)).ravel()
    gm = np.array(ca.Function("g", [w, P], [nlp.nlp["g"]])(w0 - e, P0)).ravel()
    np.testing.assert_allclose((gp - gm) / 2e-6, np.array(ca.densify(jac))[:, k], atol=1e-6)
    assert float(f) == pytest.approx(float(ca.Function("f", [w, P], [nlp.nlp["f"]])(w0, P0)))


def test_casadi_ad_path_gives_the_same_solution() -> None:
    pb = lq_problem(10.0, 1.0, 0.5, dae=True, time_state=True, u_max=0.3)
    mesh = Mesh.uniform(10.0, 12, 4)
    a = CasadiLGR(pb, mesh=mesh).solve()
    b = CasadiLGR(pb, mesh=mesh, derivatives="casadi").solve()
    assert a.converged and b.converged and a.iterations == b.iterations
    assert a.J == pytest.approx(b.J, rel=1e-12)
    np.testing.assert_allclose(a.x, b.x, atol=1e-10)


def test_a_second_transcription_of_the_same_equations_reuses_the_built_derivatives() -> None:
    """The interval derivatives are kept for the process by the interval Function's serialisation: another
    transcription (another backend, another mesh) of the same equations takes them as built, while other
    equations get their own, which match CasADi's AD of their own NLP."""
    first = LGRTranscription(lq_problem(10.0, 1.0, 0.5, dae=True, time_state=True), Mesh.uniform(10.0, 6, 3))
    again = LGRTranscription(lq_problem(10.0, 1.0, 0.5, dae=True, time_state=True), Mesh.uniform(10.0, 9, 3))
    other = LGRTranscription(lq_problem(10.0, 1.0, 0.5, dae=False, time_state=True), Mesh.uniform(10.0, 6, 3))
    assert again.interval_derivatives(3)["hess"] is first.interval_derivatives(3)["hess"]
    assert other.interval_derivatives(3)["hess"] is not first.interval_derivatives(3)["hess"]
    w, P = other.nlp["x"], other.nlp["p"]
    w0 = np.random.default_rng(2).uniform(-1.0, 1.0, other.nw)
    ref = ca.Function("j", [w, P], [ca.jacobian(other.nlp["g"], w)])(w0, other.parameter_values())
    np.testing.assert_allclose(np.array(ca.densify(other.jac_g(w0, other.parameter_values())[1])),
                               np.array(ca.densify(ref)), atol=1e-12)  # fmt: skip
