"""Fit MF 6.1 property files (``.tir``) to the paper's four tyres and write a car that uses them.

The paper's tyres (Table A3, :mod:`racesim.tyres.perantoni`) are the only tyre data published for this car,
so the shipped ``.tir`` files (TNO's ISO-W signs: ``PKY1`` negative) are least-squares fits of MF 6.1's pure- and combined-slip force coefficients
to them: slip ratios and slip angles up to about twice their peaks and loads from half the first reference
load to 1.2 times the second, forces divided by the load. Camber, pressure and the shift terms are zero:
the paper's tyre has none (a user with a measured ``.tir`` names it instead). The printed RMS error is per
unit load (a friction-coefficient error).

    .venv/bin/python examples/mf61_from_paper_tyres.py            # writes cars/tyres/*.tir and cars/nascar_cup_mf61.yaml
"""

from __future__ import annotations

import argparse
from pathlib import Path

import casadi as ca
import numpy as np
from scipy.optimize import least_squares

from racesim.car import load_car
from racesim.chassis import CORNERS
from racesim.tyres import magic_formula as mf
from racesim.tyres.tir import write_tir

ROOT = Path(__file__).resolve().parents[1]
#: the coefficients fitted, with their starting values and bounds
FITTED = {
    "PCX1": (1.6, 1.0, 2.5), "PDX1": (1.0, 0.3, 2.0), "PDX2": (0.0, -1.0, 1.0), "PEX1": (0.0, -5.0, 0.99),
    "PEX2": (0.0, -3.0, 3.0), "PKX1": (25.0, 5.0, 80.0), "PKX2": (0.0, -30.0, 30.0),
    "PCY1": (1.4, 1.0, 2.5), "PDY1": (1.0, 0.3, 2.0), "PDY2": (0.0, -1.0, 1.0), "PEY1": (0.0, -5.0, 0.99),
    "PEY2": (0.0, -3.0, 3.0), "PKY1": (-20.0, -80.0, -3.0), "PKY2": (2.0, 0.3, 10.0),
    "RBX1": (10.0, 1.0, 40.0), "RCX1": (1.0, 0.5, 2.0), "RBY1": (10.0, 1.0, 40.0), "RCY1": (1.0, 0.5, 2.0),
}  # fmt: skip
#: fixed values of the coefficients not fitted (zero: shifts, camber and pressure terms; PKY4 = 2: MF's usual)
FIXED = {"PKY4": 2.0}
PRESSURE = 2.4e5  # Pa (35 psi, inside the 25-50 psi of Cup tyres): NOMPRES = INFLPRES, so dpi = 0


def _model(fnomin: float) -> tuple[mf.MagicFormula61, ca.SX]:
    theta = ca.SX.sym("theta", len(FITTED))
    coefficients: dict = {k: 0.0 for k in (*mf.LONGITUDINAL, *mf.LATERAL)}
    coefficients.update({k: 1.0 for k in mf.SCALING}, **FIXED, FNOMIN=fnomin, NOMPRES=PRESSURE,
                        INFLPRES=PRESSURE, UNLOADED_RADIUS=0.36)  # fmt: skip
    coefficients.update({k: theta[i] for i, k in enumerate(FITTED)})
    tyre = object.__new__(mf.MagicFormula61)
    tyre.coefficients = coefficients
    tyre.params = mf.MagicFormula61Params(file="-", radius=0.36, pressure=PRESSURE)
    return tyre, theta


def _least_squares(residual: ca.Function, names: list[str], x0: np.ndarray) -> np.ndarray:
    jac = ca.Function("j", residual.sx_in(), [ca.jacobian(residual(*residual.sx_in()), residual.sx_in()[0])])
    lo = np.array([FITTED[k][1] for k in names])
    hi = np.array([FITTED[k][2] for k in names])
    sol = least_squares(lambda x: np.asarray(residual(x)).ravel(), np.clip(x0, lo, hi), jac=lambda x: np.asarray(jac(x)),
                        bounds=(lo, hi), x_scale="jac")  # fmt: skip
    return sol.x


def fit_corner(paper) -> tuple[dict[str, float], float, float]:
    """One corner's fitted coefficients and the RMS force errors per unit load, pure and combined slip.

    The pure-slip coefficients (``P..``) are fitted first to the pure-slip curves, then the combined-slip
    ones (``R..``) to the combined grid with the pure ones held: the peaks and slopes of the pure-slip
    curves are matched closely and the combined shape as well as MF's weighting functions allow."""
    p = paper.params
    fnomin = 0.5 * (abs(p.fz1) + abs(p.fz2))
    tyre, theta = _model(fnomin)
    kappa, alpha, load = ca.SX.sym("k"), ca.SX.sym("a"), ca.SX.sym("fz")
    got = tyre.forces(kappa, alpha, -load)
    f = ca.Function("f", [theta, kappa, alpha, load], [ca.vertcat(got.fx, got.fy) / load])
    peak_k, peak_a = max(p.kappa1, p.kappa2), max(p.alpha1, p.alpha2)
    loads = np.linspace(0.5 * abs(p.fz1), 1.2 * abs(p.fz2), 6)
    slips_k, slips_a = np.linspace(-2.5 * peak_k, 2.5 * peak_k, 21), np.linspace(-2.5 * peak_a, 2.5 * peak_a, 21)
    pure = np.array([[k, 0.0, fz] for fz in loads for k in slips_k] + [[0.0, a, fz] for fz in loads for a in slips_a]).T
    combined = np.array(np.meshgrid(slips_k[::2], slips_a[::2], loads)).reshape(3, -1)

    def residual(grid: np.ndarray, names: list[str], held: dict[str, float]) -> tuple[ca.Function, np.ndarray]:
        want = np.array([[float(paper.forces(k, a, -fz).fx) / fz, float(paper.forces(k, a, -fz).fy) / fz]
                         for k, a, fz in grid.T]).T  # fmt: skip
        x = ca.SX.sym("x", len(names))
        full = [x[names.index(k)] if k in names else held[k] for k in FITTED]
        fm = f.map(grid.shape[1])
        r = ca.vec(fm(ca.repmat(ca.vertcat(*full), 1, grid.shape[1]), grid[0], grid[1], grid[2]) - want)
        return ca.Function("r", [x], [r]), want

    start = {k: v[0] for k, v in FITTED.items()}
    pure_names = [k for k in FITTED if k.startswith("P")]
    r_pure, _ = residual(pure, pure_names, start)
    values = dict(start)
    values.update(zip(pure_names, _least_squares(r_pure, pure_names, np.array([start[k] for k in pure_names]))))
    comb_names = [k for k in FITTED if k.startswith("R")]
    r_comb, _ = residual(combined, comb_names, values)
    values.update(zip(comb_names, _least_squares(r_comb, comb_names, np.array([start[k] for k in comb_names]))))
    rms_pure = float(np.sqrt(np.mean(np.asarray(r_pure([values[k] for k in pure_names])) ** 2)))
    rms_comb = float(np.sqrt(np.mean(np.asarray(r_comb([values[k] for k in comb_names])) ** 2)))
    return {k: float(v) for k, v in values.items()} | FIXED | {"FNOMIN": fnomin}, rms_pure, rms_comb


def tir_sections(fitted: dict[str, float], radius: float, corner: str) -> dict[str, dict]:
    lon = {k: fitted.get(k, 0.0) for k in mf.LONGITUDINAL}
    lat = {k: fitted.get(k, 0.0) for k in mf.LATERAL}
    return {
        "MDI_HEADER": {"FILE_TYPE": "tir", "FILE_VERSION": 3.0, "FILE_FORMAT": "ASCII"},
        "UNITS": {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radians", "MASS": "kg", "TIME": "second"},
        "MODEL": {"FITTYP": 61, "TYRESIDE": "RIGHT" if corner.endswith("r") else "LEFT", "LONGVL": 60.0},
        "DIMENSION": {"UNLOADED_RADIUS": radius},
        "OPERATING_CONDITIONS": {"INFLPRES": PRESSURE, "NOMPRES": PRESSURE},
        "VERTICAL": {"FNOMIN": fitted["FNOMIN"]},
        "SCALING_COEFFICIENTS": {k: 1.0 for k in mf.SCALING},
        "LONGITUDINAL_COEFFICIENTS": lon,
        "LATERAL_COEFFICIENTS": lat,
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--car", type=Path, default=ROOT / "cars" / "nascar_cup.yaml")
    ap.add_argument("--out", type=Path, default=ROOT / "cars")
    args = ap.parse_args()
    car = load_car(args.car)
    (args.out / "tyres").mkdir(parents=True, exist_ok=True)
    entries = {}
    for c in CORNERS:
        paper = car.tyres[c]
        fitted, rms, rms_combined = fit_corner(paper)
        name = f"nascar_cup_{c}_mf61.tir"
        header = (f"MF 6.1 fitted to the paper's {c} tyre (Table A3; racesim/tyres/perantoni.py) by\n"
                  f"examples/mf61_from_paper_tyres.py: RMS force error per unit load {rms:.4f} in pure slip,\n"
                  f"{rms_combined:.4f} in combined slip.\n"
                  "Not a measured tyre: camber, pressure and shift coefficients are zero.")  # fmt: skip
        write_tir(args.out / "tyres" / name, tir_sections(fitted, float(paper.params.radius), c), header)
        entries[c] = f"  {c}: {{model: mf61, file: tyres/{name}, radius: {float(paper.params.radius)}}}"
        print(
            f"{c}: RMS error per unit load {rms:.4f} pure, {rms_combined:.4f} combined -> {args.out / 'tyres' / name}"
        )
    text = args.car.read_text()
    start = text.index("tyres:\n")
    end = text.index("# BEGIN aero")
    head = ("# The paper's car with MF 6.1 tyres read from .tir files (fitted to the paper's tyres by\n"
            "# examples/mf61_from_paper_tyres.py; regenerate with it). Everything else as cars/nascar_cup.yaml.\n")  # fmt: skip
    body = text[:start] + "tyres:\n" + "\n".join(entries[c] for c in CORNERS) + "\n" + text[end:]
    (args.out / "nascar_cup_mf61.yaml").write_text(head + body)
    print(f"car -> {args.out / 'nascar_cup_mf61.yaml'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
