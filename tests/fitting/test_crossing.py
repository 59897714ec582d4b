"""A circuit that crosses itself (figure of eight, a bridge in a plan-view survey) fits, warns and drives.

The project's own figure of eight (:func:`racesim.fitting.generator.figure_eight`: a 2 km level
lemniscate of Gerono crossing itself at 90 deg, 6 m half-widths, its heading winding by 0 turns)
is written as a TUM file every 5 m with the start 10.13 % of the lap after the crossing, so the two
passes are at ``s = 0.8987 L`` and ``0.3987 L`` (797.4 m and 1797.4 m), between stations.

* ``racesim fit-track`` fits it (exit 0), prints and reports the crossing with both ``s`` (to a
  tenth of a station: the polyline of 5 m chords is 2 cm shorter than the curve) and its angle, and
  writes ``turns: 0``; the loaded track winds by 0 turns and closes. Every boundary point must be
  fitted within 5 cm: a station associated with the other pass at the crossing would be a half
  width (6 m) off, which is what the nearest-node association of a plan-view survey gives there
  (9.5 m maximum edge residual without the station windows of :mod:`racesim.fitting.projection`).
* Its lobes' tips have the lemniscate's tightest radius ``b^2 / a`` (``a = b`` at 90 deg), where
  the curvature is stationary; the fitted plan radius there must be that radius to 1e-4 (the level
  ring's fit accuracy, ``test_banking``), and the car's steady cornering speed (the project's
  quasi-steady tools) at each tip must be the speed on a level ring of that radius turning the same
  way to 1e-4 (``d ln v / d ln R`` is about 0.5: the radius tolerance, halved, with margin). The car
  is the shipped Cup car; it is not symmetric (different tyres left and right), so the left-turning
  tip is compared with the anticlockwise ring and the right-turning one with its mirror image.
* TUM's Suzuka (``../shared/data/tracks``, when present), the real figure of eight, fits with one
  crossing, about 60 deg, the two passes about 2.4 km apart, and winds by 0 turns.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from racesim.car import load_car
from racesim.cli import main
from racesim.fitting import generator, ocp, survey
from racesim.fitting.run import fit_survey
from racesim.io import yamlio
from racesim.model import CarOnTrack
from racesim.qss.envelope import SteadyStates
from racesim.surfaces.local_data import LOCAL_DATA_NAMES
from racesim.surfaces.road import heading_turns
from racesim.track import load_track
from tests.model.test_car_on_track import ring

ROOT = Path(__file__).resolve().parents[2]
SPEC = generator.EightSpec(start=0.1013)
STATION = 5.0
RADIUS_REL = 1e-4
SPEED_REL = 1e-4
EDGE_MAX_M = 0.05


@pytest.fixture(scope="module")
def eight_fit(tmp_path_factory):
    """The figure of eight fitted by ``racesim fit-track --quiet``: (exit code, output, report, track yaml)."""
    tmp = tmp_path_factory.mktemp("eight")
    csv = generator.write_tum(generator.figure_eight(SPEC), tmp / "eight.csv", STATION, label="figure of eight")
    out = tmp / "eight.yaml"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["fit-track", str(csv), "--out", str(out), "--quiet"])
    return rc, buf.getvalue(), json.loads((tmp / "eight_fit_report.json").read_text()), out


def test_figure_of_eight_fits_warns_about_the_crossing_and_loads(eight_fit):
    rc, out, rep, path = eight_fit
    assert rc == 0 and rep["ipopt"]["success"]
    length = rep["length_m"]
    assert length == pytest.approx(SPEC.length, abs=0.1)
    (crossing,) = rep["crossings"]
    assert crossing["s_a_m"] == pytest.approx((0.5 - SPEC.start) * length, abs=0.1 * STATION)
    assert crossing["s_b_m"] == pytest.approx((1.0 - SPEC.start) * length, abs=0.1 * STATION)
    assert crossing["angle_deg"] == pytest.approx(SPEC.crossing_deg, abs=0.1)
    warning = (
        "the circuit crosses itself at s = 797 m and s = 1797 m, at 90 deg (a bridge or tunnel in a plan-view survey)"
    )
    assert warning in rep["warnings"] and f"warning: {warning}" in out
    assert "heading turns +0.000000000 (figure of eight" in out
    assert yamlio.load(path)["centre_line"]["turns"] == 0
    surf = load_track(path).surface("flat")
    assert heading_turns(surf) == pytest.approx(0.0, abs=1e-9)
    assert np.linalg.norm(surf.closure_error()) < 1e-3
    for edge in ("left_edge", "right_edge"):
        assert rep["residuals"][edge]["max_m"] < EDGE_MAX_M, rep["residuals"]


def test_figure_of_eight_corners_like_a_ring_of_its_tip_radius(eight_fit):
    *_, path = eight_fit
    surf = load_track(path).surface("flat")
    radius = generator.eight_scale(SPEC) * SPEC.aspect**2  # b^2 / a
    tips = np.array([(0.25 - SPEC.start) % 1.0, (0.75 - SPEC.start) % 1.0]) * surf.length
    assert surf.plan_radius(tips) == pytest.approx(radius, rel=RADIUS_REL)
    car = load_car(ROOT / "cars" / "nascar_cup.yaml")

    def speed(surface, s: float) -> float:
        apex = SteadyStates(CarOnTrack(car, surface), np.array([s])).apex_speed()
        assert apex["success"]
        return float(apex["speed"][0])

    omega_z = surf.local_data_grid(tips)[LOCAL_DATA_NAMES.index("Omega_z")]
    anticlockwise = ring(radius, 0.0)
    for s, oz in zip(tips, omega_z):
        level_ring = anticlockwise if oz < 0 else anticlockwise.mirrored()  # a left turn has Omega_z < 0
        v = speed(surf, float(s))
        assert math.isfinite(v) and v == pytest.approx(speed(level_ring, 100.0), rel=SPEED_REL)


SUZUKA = ROOT.parent / "shared" / "data" / "tracks" / "Suzuka.csv"


@pytest.mark.skipif(not SUZUKA.is_file(), reason="public test data ../shared/data/tracks absent")
@pytest.mark.slow
def test_suzuka_figure_of_eight_fits(tmp_path):
    """TUM's Suzuka (5 m plan-view stations): the lap passes over itself once, 60 deg, 2.4 km after the first pass."""
    sv = survey.read_tum(SUZUKA)
    assert sv.turns == 0
    rep = fit_survey(sv, ocp.FitOptions(surface="flat"), tmp_path / "suzuka.yaml", log=lambda s: None)
    assert rep["ipopt"]["success"]
    assert 5790 < rep["length_m"] < 5810  # Suzuka: 5.807 km
    (c,) = rep["crossings"]
    assert 2300 < c["s_b_m"] - c["s_a_m"] < 2450 and 55 < c["angle_deg"] < 65
    assert rep["closure"]["heading_turns"] == pytest.approx(0.0, abs=1e-9)
    assert rep["residuals"]["centre"]["rms_m"] < 0.15  # as IMS (test_fit): the fit of a 5 m plan-view file
