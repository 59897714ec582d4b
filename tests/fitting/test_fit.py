"""The fitting OCP: Hessian assembly against CasADi's own, a circle fitted exactly, the synthetic Darlington."""

from __future__ import annotations

import json
import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from racesim.fitting import generator, ocp, report, survey
from racesim.fitting.projection import initial_guess
from racesim.fitting.run import fit_survey
from racesim.track import load_track

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "data" / "tracks"


def synthetic(truth, tmp: Path, spec: generator.SurveySpec) -> survey.Survey:
    e, c = generator.write(generator.sample(truth, spec), tmp, "dar")
    return survey.read_cloud(c, e)


@pytest.mark.parametrize("hessian", ["exact", "gauss-newton"])
def test_custom_hessian_matches_casadi(truth, tmp_path, hessian):
    """The per-interval block assembly of the Lagrangian Hessian equals CasADi's AD Hessian (small mesh)."""
    sv = synthetic(truth, tmp_path, generator.SurveySpec(boundary_step=15.0, cloud_density=0.004, seed=3))
    g = initial_guess(sv, 60.0)
    opt = ocp.FitOptions(step=60.0, hessian=hessian)
    prob = ocp.build_nlp(sv, g, np.zeros((3, g.n)), np.ones(len(sv.cloud), bool), opt)
    nlp = prob["nlp"]
    x, sig, lam = nlp["x"], ca.MX.sym("s"), ca.MX.sym("l", nlp["g"].numel())
    rng = np.random.default_rng(0)
    xv = prob["x0"] + 0.01 * rng.standard_normal(x.numel())
    lv = rng.standard_normal(lam.numel())
    mine = np.asarray(ca.densify(prob["hess_lag"](xv, [], 0.7, lv)))
    if hessian == "exact":
        ref_f = ca.Function("h", [x, sig, lam], [ca.triu(ca.hessian(sig * nlp["f"] + ca.dot(lam, nlp["g"]), x)[0])])
        ref = np.asarray(ca.densify(ref_f(xv, 0.7, lv)))
        assert np.max(np.abs(mine - ref)) <= 1e-8 * max(1.0, np.max(np.abs(ref)))
    else:  # Gauss-Newton: positive semi-definite data part, so with lam = 0 the full matrix has no negative eigenvalue
        h0 = np.asarray(ca.densify(prob["hess_lag"](xv, [], 1.0, 0 * lv)))
        full = np.triu(h0) + np.triu(h0, 1).T
        assert np.linalg.eigvalsh(full).min() > -1e-8 * np.abs(full).max()


def test_circle_fit_is_exact(tmp_path):
    """A level circle of radius 100 m (TUM file): length 2 pi R, plan radius R, widths as given."""
    n = 400
    t = 2 * np.pi * np.arange(n) / n
    rows = [f"{100 * math.cos(a):.6f},{100 * math.sin(a):.6f},6.0,5.0" for a in t]
    p = tmp_path / "circle.csv"
    p.write_text("# x_m,y_m,w_tr_right_m,w_tr_left_m\n" + "\n".join(rows) + "\n")
    sv = survey.read_tum(p)
    rep = fit_survey(sv, ocp.FitOptions(step=4.0, surface="flat"), tmp_path / "circle.yaml", log=lambda s: None)
    surf = load_track(tmp_path / "circle.yaml").surface("flat")
    s = np.linspace(0, surf.length, 50, endpoint=False)
    assert rep["ipopt"]["success"]
    assert abs(surf.length - 2 * math.pi * 100) < 0.01  # the polyline through the stations is 2.6 mm shorter
    assert np.allclose(surf.plan_radius(s), 100.0, rtol=2e-4)
    assert np.allclose(surf.half_width_right(s), 6.0, atol=0.005)
    assert np.allclose(surf.half_width_left(s), 5.0, atol=0.005)
    assert rep["closure"]["heading_turns"] == pytest.approx(-1.0, abs=1e-9)


@pytest.mark.slow
def test_reverse_fit_is_the_same_road(truth, tmp_path):
    """--reverse (Appendix 1): same length, opposite winding, the same points x_P(L - s, -n) = x_P(s, n)."""
    sv = synthetic(truth, tmp_path, generator.SurveySpec(boundary_step=4.0, cloud_density=0.03, seed=5))
    opt = ocp.FitOptions(step=10.0)
    fwd = fit_survey(sv, opt, tmp_path / "f.yaml", log=lambda s: None)["_surface"]
    rev = fit_survey(sv, opt, tmp_path / "r.yaml", reverse=True, log=lambda s: None)["_surface"]
    assert abs(fwd.length - rev.length) < 0.05
    assert report.closure(rev)["heading_turns"] == pytest.approx(+1.0, abs=1e-9)
    s = np.linspace(0, fwd.length, 40, endpoint=False)
    w = np.asarray(fwd.half_width_right(s))
    a = fwd.position(s, w)
    fg = report.fine_guess(rev)
    from racesim.fitting.projection import project

    _, _, sr = project(a, fg)
    wr_rev = np.asarray(rev.half_width_left(sr))
    b = rev.position(sr, -wr_rev)
    assert np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))) < 0.05


@pytest.mark.slow
def test_darlington_full_accuracy(truth, darlington_fit):
    """The brief's accuracy targets on the synthetic Darlington survey fitted at a 2 m step (conftest, about 25 s)."""
    sv, rep, path = darlington_fit
    rep = dict(rep)
    surf = rep.pop("_surface")
    folder = path.parent
    acc = report.accuracy(surf, truth)
    assert acc["centre_rms_m"] <= 0.05
    assert acc["banking_rms_deg"] <= 0.2
    assert acc["edge_camber_left_rms_deg"] <= 0.5 and acc["edge_camber_right_rms_deg"] <= 0.5
    assert acc["omega_z_rel_rms"] <= 0.02
    assert acc["half_width_left_rms_m"] <= 0.05 and acc["half_width_right_rms_m"] <= 0.05
    on_disk = json.loads((folder / "dar_fit_report.json").read_text())
    assert on_disk["ipopt"]["status"] == "Solve_Succeeded"
    # 1 % of the cloud are 1 m outliers: the report counts about that many as down-weighted
    n_out = on_disk["cloud"]["down_weighted_outliers"]
    assert 0.008 * len(sv.cloud) < n_out < 0.02 * len(sv.cloud)
    assert on_disk["residuals"]["surface_height"]["rms_inliers_m"] < 0.03
    assert (folder / "dar_fit_residuals.png").stat().st_size > 10_000
    assert on_disk["closure"]["position_gap_m"] < 1e-3
    track = load_track(path)
    assert set(track.variants) == {"flat", "curved"}


@pytest.mark.skipif(not (DATA / "IMS.csv").is_file(), reason="public test data ../shared/data/tracks absent")
@pytest.mark.slow
def test_ims_tum_file(tmp_path):
    sv = survey.read_tum(DATA / "IMS.csv")
    rep = fit_survey(sv, ocp.FitOptions(step=5.0, surface="flat"), tmp_path / "ims.yaml", log=lambda s: None)
    assert rep["ipopt"]["success"]
    assert 3900 < rep["length_m"] < 4100  # Indianapolis: 2.5 mi = 4023 m
    assert rep["closure"]["heading_turns"] == pytest.approx(round(rep["closure"]["heading_turns"]), abs=1e-9)
    assert rep["residuals"]["centre"]["rms_m"] < 0.15


@pytest.mark.slow
def test_bounds3d_darlington_fits_back(tmp_path, capsys):
    """The TUM 3D tools' boundary layout of a real 3D circuit, here the synthetic Darlington's flat variant
    (banked 2-25 deg, its centre line 1.5 m up and down around the lap) sampled every 4 m with 2 cm noise per coordinate,
    fitted by ``racesim fit-track`` with neither --format nor --step: the fit meets issue [C]'s accuracy
    targets against the generating track (centre line and half-widths 5 cm RMS, banking 0.2 deg RMS)."""
    from racesim.cli import main

    truth = load_track(ROOT / "tracks" / "darlington.yaml").surface("flat")
    spec = generator.SurveySpec(boundary_step=4.0, cloud_density=0.0, seed=7)
    path = generator.write_bounds3d(generator.sample(truth, spec), tmp_path / "dar_bounds.csv", "of darlington")
    assert path.read_text().splitlines()[2] == ",".join(survey.BOUNDS3D_REQUIRED)
    rc = main(["fit-track", str(path), "--out", str(tmp_path / "dar.yaml"), "--quiet"])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "format bounds3d (detected from the header)" in out
    rep = json.loads((tmp_path / "dar_fit_report.json").read_text())
    assert rep["step"]["step_m"] == pytest.approx(4.0, rel=1e-3) and not rep["banking"]["adverse"]
    acc = report.accuracy(load_track(tmp_path / "dar.yaml").surface("flat"), truth)
    assert acc["centre_rms_m"] <= 0.05
    assert acc["banking_rms_deg"] <= 0.2
    assert acc["half_width_left_rms_m"] <= 0.05 and acc["half_width_right_rms_m"] <= 0.05
