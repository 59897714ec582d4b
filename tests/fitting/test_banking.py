"""Banking of TUM files as TUM defines it, checked by physics, and the guard against a reversed sign.

TUM's ``banking_rad`` is the road frame's roll in ISO 8855 axes: positive raises the LEFT edge, so
an anticlockwise oval banked up on the outside carries negative values; its widths are plan view
(:mod:`racesim.fitting.survey`). The project writes its own tracks in that convention
(:func:`racesim.fitting.generator.write_tum`) and must fit them back:

* a constant-radius banked ring (R = 250 m, 24 deg) must come back with its bank, and the car's
  steady cornering speed on the fitted track (the project's quasi-steady tools,
  :class:`racesim.qss.envelope.SteadyStates`) must obey the banked-turn relation
  ``v^2 = g R (sin b + mu cos b) / (cos b - mu sin b)``, with ``mu`` the car's effective friction
  measured the same way on the level ring, ``mu = v_level^2 / (g R)``. The relation is that of a
  body with load-independent Coulomb friction and no aero, so the car is the shipped one with what
  breaks that removed: zero aero coefficients, four identical tyres (the fr tyre) with their
  load-dependent coefficients held at the first reference load, and an open differential (a locked
  axle scrubs its tyres by a slip ratio of track / R, which costs more grip at 80 m/s than at 46).
  With that car the relation holds on the generating ring to about 0.1 % (the slip-angle geometry
  it leaves out). The tolerance, 0.3 %, is the speed change of a 0.12 deg bank error
  (``d ln v / d b`` = 1.4 per rad at 24 deg); the same ring read with the reversed sign would
  corner at 29 m/s instead of 72, read level at 46;
* the synthetic Darlington (flat variant) must come back with its banking and widths within the
  fit's accuracy targets of issue [C] (banking RMS 0.2 deg, centre line and half-widths 5 cm); the
  widths read along the road instead of in plan would be 0.7 m too wide in the 25 deg turns;
* the same Darlington file with its banking negated (the convention racesim used to write) must
  make ``racesim fit-track`` warn, in its output and in the report, naming ``--banking-sign
  reversed``; with that option the fit is the right one again, and the correct file never warns.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import attrs
import numpy as np
import pytest

from racesim.car import load_car
from racesim.cli import main
from racesim.fitting import generator, ocp, report, survey
from racesim.fitting.run import fit_survey
from racesim.io import yamlio
from racesim.io.csvio import format_csv, read_csv
from racesim.io.loading import load_component
from racesim.model import CarOnTrack
from racesim.qss.envelope import SteadyStates
from racesim.track import load_track
from tests.model.test_car_on_track import ring

ROOT = Path(__file__).resolve().parents[2]
CAR = ROOT / "cars" / "nascar_cup.yaml"
RADIUS, BANK = 250.0, math.radians(24.0)
#: Speed tolerance of the banked-turn relation (module docstring).
SPEED_REL = 3e-3
#: Issue [C]'s accuracy targets for a fitted Darlington.
BANKING_RMS_DEG, CENTRE_RMS_M, WIDTH_RMS_M = 0.2, 0.05, 0.05


def coulomb_car():
    """The shipped car without what the banked-turn relation leaves out (module docstring)."""
    data = yamlio.load(CAR)
    tyre = dict(data["tyres"]["fr"], radius=0.36)
    for key in ("mu_x", "mu_y", "kappa", "alpha"):
        tyre[f"{key}2"] = tyre[f"{key}1"]
    aero = dict(data["aero"], **{k: [0.0] * 35 for k in ("cd_x", "cd_y", "cd_z", "cm_x", "cm_y", "cm_z")})
    return attrs.evolve(
        load_car(CAR),
        aero=load_component("aero", aero, file=str(CAR), key="aero"),
        tyres={
            c: load_component("tyres", dict(tyre), file=str(CAR), key=f"tyres.{c}") for c in ("fr", "fl", "rr", "rl")
        },
        powertrain=load_component("powertrains", dict(data["powertrain"], k_diff=0.0), file=str(CAR), key="powertrain"),
    )


def steady_corner_speed(car, surface, s: float = 100.0) -> float:
    """The largest steady speed (a_x = 0) on the centre line at ``s``, m/s."""
    apex = SteadyStates(CarOnTrack(car, surface), np.array([s])).apex_speed()
    assert apex["success"]
    return float(apex["speed"][0])


def banked_turn_speed(g: float, radius: float, bank: float, mu: float) -> float:
    """``sqrt(g R (sin b + mu cos b) / (cos b - mu sin b))``, m/s (bank into the turn positive)."""
    return math.sqrt(g * radius * (math.sin(bank) + mu * math.cos(bank)) / (math.cos(bank) - mu * math.sin(bank)))


def test_banked_ring_fits_back_and_corners_at_the_banked_turn_speed(tmp_path):
    truth = ring(RADIUS, BANK)  # anticlockwise, outside (right) up: phi = -24 deg
    path = generator.write_tum(truth, tmp_path / "ring.csv", 5.0, label="banked ring")
    table = read_csv(path)
    assert np.allclose(table.column("banking_rad"), -BANK)  # TUM: negative raises the right (outer) edge
    assert np.allclose(table.column("w_tr_right_m"), 7.5 * math.cos(BANK))  # plan view
    rep = fit_survey(survey.read_tum(path), ocp.FitOptions(surface="flat"), tmp_path / "ring.yaml", log=lambda s: None)
    fitted = rep.pop("_surface")
    s = np.linspace(0.0, fitted.length, 60, endpoint=False)
    assert np.degrees(fitted.centre.euler(s)[:, 2]) == pytest.approx(-24.0, abs=0.05)
    assert fitted.plan_radius(s) == pytest.approx(RADIUS, rel=1e-4)
    assert rep["banking"]["inward_bank_deg"] == pytest.approx(24.0, abs=0.05) and not rep["banking"]["adverse"]
    car = coulomb_car()
    g = car.chassis.g
    mu = steady_corner_speed(car, ring(RADIUS, 0.0)) ** 2 / (g * RADIUS)
    assert 0.7 < mu < 1.0  # the fr tyre's peak friction 0.86, less what the slip-angle geometry costs
    expected = banked_turn_speed(g, RADIUS, BANK, mu)
    assert steady_corner_speed(car, fitted) == pytest.approx(expected, rel=SPEED_REL)


@pytest.fixture(scope="module")
def darlington_tum(tmp_path_factory):
    """The synthetic Darlington (flat variant) written as a TUM file every 5 m, and that truth."""
    truth = load_track(ROOT / "tracks" / "darlington.yaml").surface("flat")
    folder = tmp_path_factory.mktemp("darlington_tum")
    return generator.write_tum(truth, folder / "dar.csv", 5.0, label="of tracks/darlington.yaml"), truth


def fit_track(capsys, args: list[str]) -> tuple[int, str, dict]:
    """``racesim fit-track ARGS --quiet``: exit code, printed output and the fit report."""
    rc = main(["fit-track", *args, "--quiet"])
    out = capsys.readouterr().out
    out_yaml = Path(args[args.index("--out") + 1])
    return rc, out, json.loads(out_yaml.with_name(f"{out_yaml.stem}_fit_report.json").read_text())


def test_tum_darlington_fits_back_to_its_banking_and_plan_view_widths(tmp_path, capsys, darlington_tum):
    path, truth = darlington_tum
    rc, out, rep = fit_track(capsys, [str(path), "--out", str(tmp_path / "dar.yaml")])
    assert rc == 0, out
    assert "format tum (detected from the header)" in out and "chosen from the survey" in out
    assert rep["step"]["requested"] is False and rep["step"]["step_m"] == pytest.approx(5.0, rel=1e-3)
    acc = report.accuracy(load_track(tmp_path / "dar.yaml").surface("flat"), truth)
    assert acc["banking_rms_deg"] <= BANKING_RMS_DEG
    assert acc["centre_rms_m"] <= CENTRE_RMS_M
    assert acc["half_width_left_rms_m"] <= WIDTH_RMS_M and acc["half_width_right_rms_m"] <= WIDTH_RMS_M
    truth_bank = report.inward_bank(truth)["inward_bank_deg"]
    assert truth_bank > 20.0  # Darlington: 23-25 deg turns
    assert rep["banking"]["inward_bank_deg"] == pytest.approx(truth_bank, abs=BANKING_RMS_DEG)
    assert not rep["banking"]["adverse"] and "banking falls toward the outside" not in out


@pytest.mark.slow
def test_reversed_banking_warns_and_the_option_flips_it(tmp_path, capsys, darlington_tum):
    path, _ = darlington_tum
    table = read_csv(path)
    data = table.data.copy()
    data[:, table.header.index("banking_rad")] *= -1.0  # positive raising the right edge: racesim's old writing
    flipped = tmp_path / "flipped.csv"
    flipped.write_text(format_csv(table.header, data, table.comments, fmt="{:.6f}"))
    rc, out, rep = fit_track(capsys, [str(flipped), "--out", str(tmp_path / "bad.yaml")])
    assert rc == 0, out
    assert rep["banking"]["adverse"] and rep["banking"]["inward_bank_deg"] < -20.0
    warning = [w for w in rep["warnings"] if "banking falls toward the outside" in w]
    assert len(warning) == 1 and "--banking-sign reversed" in warning[0]
    assert f"warning: {warning[0]}" in out
    rc, out, rep = fit_track(capsys, [str(flipped), "--banking-sign", "reversed", "--out", str(tmp_path / "good.yaml")])
    assert rc == 0, out
    assert not rep["banking"]["adverse"] and rep["banking"]["inward_bank_deg"] > 20.0
    assert not any("banking falls" in w for w in rep["warnings"])
    assert rep["source"]["banking_sign"] == "reversed"
