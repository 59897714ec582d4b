"""The MF 6.1 tyre (racesim.tyres.magic_formula) and the .tir reader: the Magic Formula's own closed-form
limits (slopes at zero slip, peaks, combined-slip weights of one), sign conventions against racesim's
wheel frame, derivatives, the shipped fitted files against the paper's tyres, and bad property files."""

from __future__ import annotations

import itertools
import math
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from racesim.car import load_car
from racesim.chassis import CORNERS
from racesim.core.errors import ConfigError
from racesim.core.smooth import smooth_max
from racesim.tyres import magic_formula as mf
from racesim.tyres.tir import read_tir, write_tir

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / "cars" / "tyres" / "nascar_cup_fr_mf61.tir"

#: a full MF 6.1 set in the range of published passenger/race tyre files: every term non-zero, so that
#: shifts, camber, pressure and combined slip all act
COEFFICIENTS = {
    "PCX1": 1.6, "PDX1": 1.25, "PDX2": -0.08, "PDX3": 8.0, "PEX1": 0.3, "PEX2": 0.12, "PEX3": -0.05,
    "PEX4": 0.1, "PKX1": 24.0, "PKX2": 8.0, "PKX3": -0.4, "PHX1": 0.001, "PHX2": 0.0005, "PVX1": 0.0002,
    "PVX2": 0.0001, "PPX1": -0.4, "PPX2": 0.3, "PPX3": -0.1, "PPX4": 0.05,
    "RBX1": 13.0, "RBX2": 9.7, "RBX3": 0.5, "RCX1": 1.1, "REX1": -0.4, "REX2": -0.3, "RHX1": 0.002,
    "PCY1": 1.35, "PDY1": 1.1, "PDY2": -0.12, "PDY3": 4.0, "PEY1": -0.8, "PEY2": -0.6, "PEY3": 0.1,
    "PEY4": -6.0, "PEY5": 0.5, "PKY1": -20.0, "PKY2": 1.8, "PKY3": 0.7, "PKY4": 2.0, "PKY5": 0.2, "PKY6": -0.9,
    "PKY7": -0.2, "PHY1": 0.002, "PHY2": 0.001, "PVY1": 0.02, "PVY2": -0.01, "PVY3": -0.3, "PVY4": 0.1,
    "PPY1": -0.6, "PPY2": -0.1, "PPY3": -0.2, "PPY4": 0.5, "PPY5": 0.1,
    "RBY1": 10.6, "RBY2": 7.8, "RBY3": 0.002, "RBY4": 0.0, "RCY1": 1.06, "REY1": -0.5, "REY2": 0.4,
    "RHY1": 0.02, "RHY2": 0.01, "RVY1": 0.05, "RVY2": 0.03, "RVY3": -0.3, "RVY4": 95.0, "RVY5": 1.9,
    "RVY6": 22.0,
}  # fmt: skip
FNOMIN, NOMPRES = 6000.0, 2.2e5


def _sections(changes: dict | None = None) -> dict:
    lon = {k: COEFFICIENTS[k] for k in mf.LONGITUDINAL}
    lat = {k: COEFFICIENTS[k] for k in mf.LATERAL}
    sections = {
        "UNITS": {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radians", "MASS": "kg", "TIME": "second"},
        "MODEL": {"FITTYP": 61},
        "DIMENSION": {"UNLOADED_RADIUS": 0.33},
        "OPERATING_CONDITIONS": {"INFLPRES": NOMPRES, "NOMPRES": NOMPRES},
        "VERTICAL": {"FNOMIN": FNOMIN},
        "LONGITUDINAL_COEFFICIENTS": lon,
        "LATERAL_COEFFICIENTS": lat,
    }
    for (section, key), value in (changes or {}).items():
        if value is None:
            sections[section].pop(key)
        else:
            sections.setdefault(section, {})[key] = value
    return sections


def _tyre(tmp_path: Path, name: str = "t.tir", pressure: float | None = None, changes: dict | None = None
          ) -> mf.MagicFormula61:  # fmt: skip
    path = tmp_path / name
    write_tir(path, _sections(changes), header="test tyre")
    return mf.MagicFormula61(mf.MagicFormula61Params(file=str(path), pressure=pressure))


def _zeroed(tmp_path: Path, keep: tuple[str, ...]) -> mf.MagicFormula61:
    """The test tyre with every coefficient not in ``keep`` zero (the closed forms below hold exactly)."""
    changes = {}
    for k in COEFFICIENTS:
        if k not in keep:
            section = "LONGITUDINAL_COEFFICIENTS" if k in mf.LONGITUDINAL else "LATERAL_COEFFICIENTS"
            changes[(section, k)] = 0.0
    return _tyre(tmp_path, "zeroed.tir", changes=changes)


def test_a_tir_file_round_trips_and_comments_and_quotes_are_read(tmp_path) -> None:
    write_tir(tmp_path / "a.tir", _sections(), header="written by a test")
    assert read_tir(tmp_path / "a.tir") == {k.upper(): v for k, v in _sections().items()}
    (tmp_path / "b.tir").write_text("$ header\n[MODEL]\n fittyp = 61 $ version\nPROPERTY_FILE_FORMAT ='MF 6.1 $x' ! c\n"
                                    "[DIMENSION]\nUNLOADED_RADIUS = 3.3D-1\n")  # fmt: skip
    assert read_tir(tmp_path / "b.tir") == {"MODEL": {"FITTYP": 61.0, "PROPERTY_FILE_FORMAT": "MF 6.1 $x"},
                                            "DIMENSION": {"UNLOADED_RADIUS": 0.33}}  # fmt: skip


def test_pure_slip_slopes_and_peaks_are_the_closed_forms(tmp_path) -> None:
    """Shifts, camber, pressure and curvature off: dFx/dkappa at zero slip is ``Fz (PKX1 + PKX2 dfz) e^(PKX3 dfz)``,
    dFy/dalpha is ``PKY1 Fz0 sin(PKY4 atan(Fz / (PKY2 Fz0)))`` (negative: ISO-W signs), and the peaks are
    ``(PDX1 + PDX2 dfz) Fz`` and ``(PDY1 + PDY2 dfz) Fz``."""
    keep = ("PCX1", "PDX1", "PDX2", "PKX1", "PKX2", "PKX3", "PCY1", "PDY1", "PDY2", "PKY1", "PKY2", "PKY4",
            "RBX1", "RCX1", "RBY1", "RCY1")  # fmt: skip
    tyre = _zeroed(tmp_path, keep)
    c = COEFFICIENTS
    k, a = ca.SX.sym("k"), ca.SX.sym("a")
    for fz in (3000.0, 6000.0, 9500.0):
        dfz = (fz - FNOMIN) / FNOMIN
        fx, fy = tyre.forces_iso(k, a, fz)
        slopes = ca.Function("s", [k, a], [ca.jacobian(fx, k), ca.jacobian(fy, a)])(0.0, 0.0)
        kx = fz * (c["PKX1"] + c["PKX2"] * dfz) * math.exp(c["PKX3"] * dfz)
        ky = c["PKY1"] * FNOMIN * math.sin(c["PKY4"] * math.atan(fz / (c["PKY2"] * FNOMIN)))
        assert float(slopes[0]) == pytest.approx(kx, rel=1e-6)
        assert float(slopes[1]) == pytest.approx(ky, rel=1e-6) and ky < 0
        curve = ca.Function("c", [k, a], [fx, fy])
        slips = np.linspace(0.0, 0.6, 6001)
        peak_x = max(float(curve(s, 0.0)[0]) for s in slips)
        peak_y = max(-float(curve(0.0, s)[1]) for s in slips)
        assert peak_x == pytest.approx((c["PDX1"] + c["PDX2"] * dfz) * fz, rel=1e-5)
        assert peak_y == pytest.approx((c["PDY1"] + c["PDY2"] * dfz) * fz, rel=1e-5)


def test_the_combined_slip_weights_are_one_without_the_other_slip(tmp_path) -> None:
    """``G_xa(alpha = 0) = 1`` and ``G_yk(kappa = 0) = 1`` with ``S_Vyk(0) = 0``: combined forces at one slip
    are the pure-slip ones (every coefficient of the full set acting, camber and pressure off nominal)."""
    tyre = _tyre(tmp_path, pressure=2.6e5)
    c = tyre.coefficients
    for fz, gamma in ((4000.0, 0.0), (8000.0, 0.03)):
        load = float(smooth_max(fz, 0.0, 1.0))  # the load as forces_iso smooths it (lift-off), 1/(4 fz) N above fz
        dfz, dpi = (load - FNOMIN) / FNOMIN, (2.6e5 - NOMPRES) / NOMPRES
        for kappa in (-0.1, 0.02, 0.15):
            fx, _ = tyre.forces_iso(kappa, 0.0, fz, gamma)
            assert float(fx) == pytest.approx(
                float(tyre.pure_longitudinal(kappa, load, gamma, dfz, dpi)["fx0"]), rel=1e-12
            )
        for alpha in (-0.1, 0.03, 0.2):
            _, fy = tyre.forces_iso(0.0, alpha, fz, gamma)
            want = tyre.pure_lateral(math.tan(alpha), load, gamma, dfz, dpi)["fy0"]
            assert float(fy) == pytest.approx(float(want), rel=1e-12)
        # and a second slip takes force away (the friction circle): |Fx| falls as alpha grows
        fx = [abs(float(tyre.forces_iso(0.1, a, fz, gamma)[0])) for a in (0.0, 0.05, 0.1, 0.2)]
        assert all(x > y for x, y in itertools.pairwise(fx))
    assert c["LMUY"] == 1.0  # scaling factors absent from the file are one


def test_inflation_pressure_scales_the_friction_as_mf61_says(tmp_path) -> None:
    """With the shape and stiffness terms held, the peak lateral force scales by ``1 + PPY3 dpi + PPY4 dpi^2``."""
    keep = ("PCY1", "PDY1", "PKY1", "PKY2", "PKY4", "PPY3", "PPY4", "RBY1", "RCY1", "RBX1", "RCX1", "PCX1",
            "PDX1", "PKX1")  # fmt: skip
    nominal = _zeroed(tmp_path, keep)
    path = tmp_path / "zeroed.tir"
    raised = mf.MagicFormula61(mf.MagicFormula61Params(file=str(path), pressure=1.3 * NOMPRES))
    slips = np.linspace(-0.6, 0.0, 3001)
    fz = 5000.0
    peaks = [max(abs(float(t.forces_iso(0.0, s, fz)[1])) for s in slips) for t in (nominal, raised)]
    dpi = 0.3
    assert peaks[1] / peaks[0] == pytest.approx(
        1 + COEFFICIENTS["PPY3"] * dpi + COEFFICIENTS["PPY4"] * dpi**2, rel=1e-5
    )


def test_racesim_signs_mirror_the_iso_axes_of_the_file(tmp_path) -> None:
    """racesim's wheel frame has y to the right, fz < 0 in contact and a positive slip angle pushing right: the
    same state is ISO-W's ``(kappa, alpha, -fz, gamma)`` with the lateral force negated. With the usual signs of
    a TNO file (PKY1 < 0, PKY6 < 0), a positive racesim slip angle pushes right, a wheel leaning its top to the
    right is pushed to the right, and a positive slip ratio drives forward."""
    tyre = _tyre(tmp_path)
    for kappa, alpha, fz, gamma in ((0.05, 0.04, -5000.0, 0.02), (-0.08, -0.1, -9000.0, -0.04)):
        ours = tyre.forces_cambered(kappa, alpha, fz, gamma)
        iso = tyre.forces_iso(kappa, alpha, -fz, gamma)
        assert (float(ours.fx), float(ours.fy)) == (float(iso[0]), -float(iso[1]))
    assert float(tyre.forces(0.0, 0.05, -6000.0).fy) > 0.0 > float(tyre.forces(0.0, -0.05, -6000.0).fy)
    lean_right = tyre.forces_cambered(0.0, 0.0, -6000.0, 0.05).fy - tyre.forces_cambered(0.0, 0.0, -6000.0, 0.0).fy
    assert float(lean_right) > 0.0
    assert float(tyre.forces(0.1, 0.0, -6000.0).fx) > 0.0 > float(tyre.forces(-0.1, 0.0, -6000.0).fx)


def test_derivatives_agree_with_finite_differences(tmp_path) -> None:
    tyre = _tyre(tmp_path, pressure=2.4e5)
    x = ca.SX.sym("x", 4)
    f = tyre.forces_cambered(x[0], x[1], x[2], x[3])
    out = ca.vertcat(f.fx, f.fy)
    fun = ca.Function("f", [x], [out, ca.jacobian(out, x)])
    rng = np.random.default_rng(3)
    for _ in range(10):
        x0 = np.array(
            [rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-9000, -2000), rng.uniform(-0.05, 0.05)]
        )
        jac = np.asarray(fun(x0)[1])
        steps = np.array([1e-6, 1e-6, 1e-2, 1e-6])
        for j in range(4):
            e = np.zeros(4)
            e[j] = steps[j]
            fd = (np.asarray(fun(x0 + e)[0]) - np.asarray(fun(x0 - e)[0])).ravel() / (2 * steps[j])
            assert np.allclose(jac[:, j], fd, rtol=1e-5, atol=1e-4 * np.abs(jac).max())


def test_the_shipped_files_match_the_paper_tyres_in_pure_slip() -> None:
    """cars/nascar_cup_mf61.yaml: each corner's .tir, fitted to the paper's tyre, has its pure-slip peaks, and
    the forces at the paper's peak slips, at the two reference loads within 3 % of the paper's peaks (the fit:
    examples/mf61_from_paper_tyres.py)."""
    paper, fitted = load_car(ROOT / "cars" / "nascar_cup.yaml"), load_car(ROOT / "cars" / "nascar_cup_mf61.yaml")
    slips = np.linspace(0.0, 0.2, 2001)
    for c in CORNERS:
        p = paper.tyres[c].params
        assert fitted.tyres[c].radius == pytest.approx(p.radius)
        for fz, mu_x, mu_y, kappa, alpha in ((p.fz1, p.mu_x1, p.mu_y1, p.kappa1, p.alpha1),
                                             (p.fz2, p.mu_x2, p.mu_y2, p.kappa2, p.alpha2)):  # fmt: skip
            fx = np.array([float(fitted.tyres[c].forces(s, 0.0, fz).fx) for s in slips])
            fy = np.array([float(fitted.tyres[c].forces(0.0, s, fz).fy) for s in slips])
            assert fx.max() / abs(fz) == pytest.approx(mu_x, rel=3e-2)
            assert fy.max() / abs(fz) == pytest.approx(mu_y, rel=3e-2)
            # at the paper's peak slips (the paper's curves are flat there, so the peak's place is loose)
            assert float(fitted.tyres[c].forces(kappa, 0.0, fz).fx) / abs(fz) == pytest.approx(mu_x, rel=3e-2)
            assert float(fitted.tyres[c].forces(0.0, alpha, fz).fy) / abs(fz) == pytest.approx(mu_y, rel=3e-2)


@pytest.mark.parametrize(
    ("changes", "key"),
    [
        ({("LATERAL_COEFFICIENTS", "PDY1"): None}, "[LATERAL_COEFFICIENTS] PDY1"),
        ({("VERTICAL", "FNOMIN"): None}, "[VERTICAL] FNOMIN"),
        ({("MODEL", "FITTYP"): 52}, "[MODEL] FITTYP"),
        ({("UNITS", "LENGTH"): "mm"}, "[UNITS] LENGTH"),
        ({("LONGITUDINAL_COEFFICIENTS", "PKX1"): "stiff"}, "[LONGITUDINAL_COEFFICIENTS] PKX1"),
        ({("VERTICAL", "FNOMIN"): -10.0}, "[VERTICAL] FNOMIN"),
    ],
)
def test_a_bad_property_file_names_the_file_section_and_key(tmp_path, changes, key) -> None:
    with pytest.raises(ConfigError) as err:
        _tyre(tmp_path, "bad.tir", changes=changes)
    assert str(tmp_path / "bad.tir") in str(err.value) and key in str(err.value)


def test_the_cli_refuses_a_car_whose_tir_file_misses_a_key(tmp_path) -> None:
    """``racesim check`` on a car naming a .tir without PKY1: one line naming the .tir and the key, exit 2."""
    text = SHIPPED.read_text().replace("PKY1", "XKY1")
    (tmp_path / "tyres").mkdir()
    (tmp_path / "tyres" / SHIPPED.name).write_text(text)
    car = (ROOT / "cars" / "nascar_cup_mf61.yaml").read_text()
    for c in ("fl", "rr", "rl"):
        name = f"nascar_cup_{c}_mf61.tir"
        (tmp_path / "tyres" / name).write_text((ROOT / "cars" / "tyres" / name).read_text())
    (tmp_path / "car.yaml").write_text(car)
    run = subprocess.run([sys.executable, "-m", "racesim", "check", str(tmp_path / "car.yaml")],
                         capture_output=True, text=True, timeout=120)  # fmt: skip
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in run.stderr
    assert SHIPPED.name in lines[0] and "[LATERAL_COEFFICIENTS] PKY1" in lines[0]
    (tmp_path / "tyres" / SHIPPED.name).write_text(SHIPPED.read_text())
    (tmp_path / "car.yaml").write_text(car.replace("tyres/nascar_cup_fl_mf61.tir", "tyres/missing.tir"))
    run = subprocess.run([sys.executable, "-m", "racesim", "check", str(tmp_path / "car.yaml")],
                         capture_output=True, text=True, timeout=120)  # fmt: skip
    assert run.returncode == 2 and "tyres.fl.file" in run.stderr and "missing.tir" in run.stderr
