"""Component rigs (PNG pictures and the numbers behind them) and the fit-aero / tyre-rig commands."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from racesim.aero.fit import INPUT_COLUMNS, OUTPUT_COLUMNS
from racesim.aero.polynomial import COEFFICIENTS, design_matrix
from racesim.car import car_from_mapping, load_car
from racesim.cli import main
from racesim.io import yamlio
from racesim.io.csvio import format_csv
from racesim.io.loading import load_component
from racesim.rigs import aero_rig, suspension_rig, tyre_rig

ROOT = Path(__file__).resolve().parents[2]
CAR = load_car(ROOT / "cars" / "nascar_cup.yaml")
PNG = b"\x89PNG\r\n\x1a\n"


def _is_png(path: Path) -> bool:
    return path.is_file() and path.stat().st_size > 5000 and path.read_bytes()[:8] == PNG


def test_tyre_rig_sweep_and_pictures(tmp_path):
    tyre = CAR.tyres["fl"]
    s = tyre_rig.sweep(tyre)
    p = tyre.params
    assert s.loads == (p.fz1, 0.5 * (p.fz1 + p.fz2), p.fz2)
    assert s.fx_pure[0].max() == pytest.approx(p.mu_x1 * abs(p.fz1), rel=1e-3)  # grid peak ~ mu |Fz|
    assert s.fy_pure[2].max() == pytest.approx(p.mu_y2 * abs(p.fz2), rel=1e-3)
    np.testing.assert_allclose(s.fy_pure[1], -s.fy_pure[1][::-1], atol=1e-9)  # odd in alpha
    ellipse = (s.fx_combined[2] / (p.mu_x2 * abs(p.fz2))) ** 2 + (s.fy_combined[2] / (p.mu_y2 * abs(p.fz2))) ** 2
    assert ellipse.max() <= 1.0 + 1e-6
    paths = tyre_rig.plot(tyre, tmp_path, name="fl")
    assert [x.name for x in paths] == ["fl_curves.png", "fl_ellipse.png"]
    assert all(_is_png(x) for x in paths)


def test_aero_rig_sweep_and_pictures(tmp_path):
    s = aero_rig.sweep(CAR.aero, n=5, m=4)
    (f0, _f1), (r0, r1), _, _ = CAR.aero.fit_range()
    assert s.front[0] == pytest.approx(f0) and s.rear[-1] == pytest.approx(r1)
    c = CAR.aero.coefficients(s.front[2], s.rear[1], 0.0, 0.0)
    np.testing.assert_allclose(s.coefficients[:, 1, 2], [float(getattr(c, n)) for n in COEFFICIENTS], rtol=1e-12)
    assert f0 == pytest.approx(0.015) and r0 == pytest.approx(0.090)  # the tunnel's ranges
    paths = aero_rig.plot(CAR.aero, tmp_path)
    assert [x.name for x in paths] == ["aero_coefficients.png", "aero_forces.png"]
    assert all(_is_png(x) for x in paths)


def test_suspension_rig_sweep_and_picture(tmp_path):
    s = suspension_rig.sweep(CAR.suspension, CAR.chassis, n=5)
    assert s.downforce[0, 0] == pytest.approx(CAR.chassis.p5[2])  # no added load: garage heights
    assert np.all(np.diff(s.downforce[:, 1]) < 0)  # rear ride height falls with load
    assert np.all(np.diff(s.lateral[:, 2]) > 0)  # roll grows with transfer to the right
    paths = suspension_rig.plot(CAR.suspension, CAR.chassis, tmp_path)
    assert _is_png(paths[0])


def _write_polynomial_csv(path: Path, k: int = 120, comment: str = "made-up test data") -> np.ndarray:
    rng = np.random.default_rng(11)
    x = np.column_stack(
        [
            rng.uniform(0.015, 0.06, k),
            rng.uniform(0.09, 0.15, k),
            rng.uniform(-0.03, 0.03, k),
            rng.uniform(-0.07, 0.07, k),
        ]
    )
    truth = rng.normal(size=(35, 6)) * 0.1
    y = design_matrix((x - [0.03, 0.12, 0.0, 0.0]) / np.array([0.03, 0.03, 0.03, 0.07])) @ truth
    path.write_text(format_csv(INPUT_COLUMNS + OUTPUT_COLUMNS, np.column_stack([x, y]), [comment], fmt="{!r}"))
    return np.column_stack([x, y])


def test_fit_aero_cli_writes_a_loadable_component(tmp_path, capsys):
    data = _write_polynomial_csv(tmp_path / "tunnel.csv")
    out = tmp_path / "aero.yaml"
    assert main(["fit-aero", str(tmp_path / "tunnel.csv"), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "CD_Z" in printed and "RMS" in printed and "downforce" in printed
    text = out.read_text()
    assert text.startswith("# made-up test data")
    aero = load_component("aero", str(out), file=None, key="aero")
    for row in data[:10]:
        c = aero.coefficients(*row[:4])
        np.testing.assert_allclose([float(getattr(c, n)) for n in COEFFICIENTS], row[4:], rtol=1e-9, atol=1e-11)
    assert max(aero.params.fit_rms) < 1e-12


def test_fit_aero_cli_updates_the_car_block_in_place(tmp_path):
    _write_polynomial_csv(tmp_path / "tunnel.csv")
    car_text = (ROOT / "cars" / "nascar_cup.yaml").read_text()
    car = tmp_path / "car.yaml"
    car.write_text(car_text)
    assert main(["fit-aero", str(tmp_path / "tunnel.csv"), "--car", str(car)]) == 0
    new = car.read_text()
    head, tail = car_text.split("# BEGIN aero")[0], car_text.split("# END aero")[1]
    assert new.startswith(head) and new.endswith(tail)  # the rest of the car file is untouched
    loaded = car_from_mapping(yamlio.load(car), file=str(car))
    assert loaded.aero != CAR.aero and loaded.suspension == CAR.suspension
    assert main(["fit-aero", str(tmp_path / "tunnel.csv"), "--car", str(car)]) == 0
    assert car.read_text() == new  # idempotent


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        ("front_ride_height_m,rear_ride_height_m\n0.1,0.2\n", "missing column 'roll_rad'"),
        (None, "line 9, column 5 ('CD_x'): bad value"),
    ],
)
def test_fit_aero_cli_bad_csv_exits_2(tmp_path, capsys, content, fragment):
    f = tmp_path / "bad.csv"
    if content is None:
        _write_polynomial_csv(f)
        lines = f.read_text().splitlines()
        cells = lines[8].split(",")
        cells[4] = "nan"
        lines[8] = ",".join(cells)
        f.write_text("\n".join(lines) + "\n")
    else:
        f.write_text(content)
    assert main(["fit-aero", str(f), "--out", str(tmp_path / "a.yaml")]) == 2
    err = capsys.readouterr().err
    assert fragment in err and str(f) in err
    assert not (tmp_path / "a.yaml").exists()


def test_tyre_rig_cli(tmp_path, capsys):
    assert main(["tyre-rig", str(ROOT / "cars" / "nascar_cup.yaml"), "--out", str(tmp_path), "--corner", "rr"]) == 0
    assert _is_png(tmp_path / "rr_curves.png") and _is_png(tmp_path / "rr_ellipse.png")
    assert not (tmp_path / "fr_curves.png").exists()
