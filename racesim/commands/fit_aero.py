"""``racesim fit-aero DATA.csv --out FILE [--car CAR.yaml]``: fit the polynomial aero map (Appendix 3).

``--out`` writes an aero component file (``model: polynomial``) that a car file can name
(``aero: my_aero.yaml``). ``--car`` writes the same mapping inline into a car file, replacing
the block between the lines ``# BEGIN aero ...`` and ``# END aero`` (appended at the end when
the file has neither the markers nor an ``aero:`` key); the rest of the file is kept byte for
byte. The CSV's ``#`` comment lines are copied into the header, so a synthetic data set stays
labelled as such. Prints the residual norm (A6) and RMS of each coefficient, and drag and
downforce at 70 m/s at the middle of the data range.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from racesim.aero.fit import fit_csv
from racesim.aero.polynomial import COEFFICIENTS, PolynomialAero
from racesim.cliargs import finite
from racesim.core.component import Component
from racesim.core.errors import ConfigError
from racesim.io import atomic, yamlio

NAME = "fit-aero"
HELP = "fit the polynomial aero map (paper Appendix 3) to a wind-tunnel CSV"
#: Ride heights (front, rear) the paper reports on track (Fig. 9), m: the report's nominal point.
NOMINAL_RIDE_HEIGHTS = (0.035, 0.130)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("data", help="wind-tunnel CSV (columns front_ride_height_m, ..., CD_x, ..., CM_z)")
    parser.add_argument("--out", help="aero component YAML file to write")
    parser.add_argument("--car", help="car YAML file whose generated aero block to replace")
    parser.add_argument(
        "--rho",
        type=finite(0.0, 10.0, unit="kg/m^3", above=True),
        default=1.156,
        help="air density, kg/m^3 (Table A2: 1.156)",
    )
    parser.add_argument(
        "--area",
        type=finite(0.0, 100.0, unit="m^2", above=True),
        default=2.24,
        help="frontal area A_f, m^2 (Table A2: 2.24)",
    )
    parser.add_argument(
        "--moment-arm",
        type=finite(0.0, 100.0, unit="m", above=True),
        default=2.794,
        help="moment arm M_arm, m (Table A2: 2.794)",
    )


def _header(data: str, fit_samples: int, aero: PolynomialAero, comments: tuple[str, ...], report: list[str]) -> str:
    lines = list(comments)  # the data's own label first (e.g. SYNTHETIC)
    lines += [f"Polynomial aero map (paper Appendix 3) fitted by 'racesim fit-aero {data}' to {fit_samples} samples."]
    lines += [
        "Inputs normalised as z = (x - input_offset) / input_scale, x = (front ride height m, rear ride",
        "height m, roll rad, side-slip rad); monomial order: racesim/aero/polynomial.py (graded, lex).",
        "Fit range: input_offset +- input_scale.",
        *report,
    ]
    return "".join(f"# {line}\n" for line in lines)


BEGIN, END = "# BEGIN aero", "# END aero"


def inline_block(car_text: str, block: str, *, file: str | None = None) -> str:
    """``car_text`` with the lines from ``# BEGIN aero`` to ``# END aero`` replaced by ``block``."""
    lines = car_text.splitlines(keepends=True)
    starts = [i for i, line in enumerate(lines) if line.startswith(BEGIN)]
    ends = [i for i, line in enumerate(lines) if line.startswith(END)]
    if not starts and not ends:
        if any(line.startswith("aero:") for line in lines):
            raise ConfigError(
                "the car file has an 'aero:' entry outside the generated block",
                file=file,
                key="aero",
                expected=f"no aero entry, or one between '{BEGIN}' and '{END}' lines",
            )
        text = car_text if car_text.endswith("\n") or not car_text else car_text + "\n"
        return text + block
    if len(starts) != 1 or len(ends) != 1 or ends[0] < starts[0]:
        raise ConfigError(f"expected one '{BEGIN}' line followed by one '{END}' line", file=file, key="aero")
    return "".join(lines[: starts[0]]) + block + "".join(lines[ends[0] + 1 :])


def run(args: argparse.Namespace) -> int:
    if not args.out and not args.car:
        raise ConfigError("nothing to write", expected="--out FILE and/or --car CAR.yaml")
    fit, table = fit_csv(args.data)
    aero = fit.aero(rho=args.rho, area=args.area, moment_arm=args.moment_arm)
    Component.__init__(aero, aero.params)  # validate the parameters as a loaded file would be
    report = ["Fit error per coefficient: residual norm (A6), RMS = (A6)/sqrt(k):"]
    for name in COEFFICIENTS:
        f = fit.fits[name]
        report.append(f"  {name.upper():5s} (A6) {f.residual_norm:.6f}  RMS {f.rms:.6f}")
    mid = aero.params.input_offset
    for label, (f_rh, r_rh) in (("mid-range", mid[:2]), ("paper Fig. 9 on track", NOMINAL_RIDE_HEIGHTS)):
        ld = aero.loads(70.0, f_rh, r_rh, 0.0, 0.0)
        report.append(
            f"At 70 m/s, f_rh {f_rh * 1e3:.1f} mm, r_rh {r_rh * 1e3:.1f} mm ({label}), no roll or slip: "
            f"drag {-float(ld.f_ax):.0f} N, downforce {-float(ld.f_az):.0f} N"
        )
    header = _header(args.data, fit.samples, aero, table.comments, report)
    for line in report:
        print(line)
    if args.out:
        data = {"schema_version": 1, **aero.to_mapping()}
        print(f"wrote {yamlio.dump(Path(args.out), data, header=header)}")
    if args.car:
        car = Path(args.car)
        try:
            text = car.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError(f"cannot read the car file ({exc})", file=car) from None
        block = f"{BEGIN} (generated by racesim fit-aero {args.data}; do not edit by hand)\n"
        block += header + yamlio.dumps({"aero": aero.to_mapping()}) + END + "\n"
        new_text = inline_block(text, block, file=str(car))
        yamlio.loads(new_text, file=car)  # still valid YAML
        print(f"wrote {atomic.atomic_write_text(car, new_text)}")
    return 0
