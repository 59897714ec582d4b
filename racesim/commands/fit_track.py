"""``racesim fit-track INPUT.csv [--format tum|edges3d|bounds3d|cloud] --out tracks/NAME.yaml``: fit a track to a survey.

The paper's secondary optimal-control problem (Sections 2–3; :mod:`racesim.fitting.ocp`) solved
with CasADi + IPOPT; IPOPT prints one line per iteration on stdout. Writes the track YAML
(loadable by :func:`racesim.track.load_track`), ``NAME_fit_report.json`` and
``NAME_fit_residuals.png`` beside it, atomically and only after the solve. Ctrl-C or SIGTERM
(handler installed before the survey is read: :class:`racesim.core.interrupts.SignalGuard`) stops
IPOPT at its next iteration, writes the last iterate marked incomplete (``"incomplete": true`` in
the report, ``# INCOMPLETE`` in the YAML), leaves no file half-written and exits 130; a signal
before the fit starts exits 130 without writing. Survey frames and formats: :mod:`racesim.fitting.survey`.

Without ``--format`` the layout is told by the file's header (:func:`racesim.fitting.survey.detect_format`,
printed); without ``--step`` the step comes from the survey's station spacing
(:func:`racesim.fitting.run.default_step`, printed and in the report). ``--banking-sign reversed``
reads a tum ``banking_rad`` column whose sign is the opposite of TUM's; a fitted track banked toward
the outside of its turns is a warning that names it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import attrs

from racesim.core import exit_codes
from racesim.core.errors import ConfigError
from racesim.core.params import declared_info
from racesim.fitting.ocp import FitOptions
from racesim.fitting.run import fit_survey, output_paths
from racesim.fitting.survey import BANKING_SIGNS, FORMATS, detect_format, read_survey
from racesim.surfaces.road import winding_sense

NAME = "fit-track"
HELP = "fit a track (centre line, widths, camber) to survey data by a secondary OCP"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    d = FitOptions()
    parser.add_argument("input", help="survey CSV (header row required)")
    parser.add_argument(
        "--format", choices=FORMATS, help="survey format (default: told by the file's header, docs/model.md §3.1)"
    )
    parser.add_argument("--boundaries", help="boundary CSV (tum, edges3d or bounds3d) for --format cloud")
    parser.add_argument(
        "--banking-sign",
        choices=BANKING_SIGNS,
        default="tum",
        help="sign of a tum file's banking_rad: tum (TUM's own: positive raises the LEFT edge; default) "
        "or reversed (positive raises the right edge)",
    )
    parser.add_argument("--out", required=True, help="track YAML to write (report and PNG go beside it)")
    parser.add_argument(
        "--force", action="store_true", help="replace an existing track file at --out and its report and plot"
    )
    parser.add_argument("--reverse", action="store_true", help="fit for the opposite running direction (Appendix 1)")
    parser.add_argument(
        "--step",
        type=float,
        default=d.step,
        help="grid step in s, m (default: the survey's station spacing, at least 2 m; printed)",
    )
    parser.add_argument(
        "--surface", choices=("flat", "curved"), help="surface variant to fit (default curved with a cloud, else flat)"
    )
    parser.add_argument("--name", help="track name written in the file (default: the output file's stem)")
    for key in ("w_centre", "w_edge", "w_cloud", "reg_euler", "reg_bank", "reg_width", "reg_camber", "huber_delta"):
        info = declared_info(attrs.fields_dict(FitOptions)[key])
        parser.add_argument(
            f"--{key.replace('_', '-')}", type=float, default=getattr(d, key),
            help=f"{info['description']}, {info['units']}",
        )  # fmt: skip
    parser.add_argument("--max-iter", type=int, default=d.max_iter, help="IPOPT iteration limit")
    parser.add_argument("--quiet", action="store_true", help="no IPOPT iteration lines")


def run(args: argparse.Namespace) -> int:
    import sys

    from racesim.core.interrupts import SignalGuard

    with SignalGuard() as guard:
        try:
            return _run(args, guard)
        except KeyboardInterrupt:
            guard.caught()
            print("racesim fit-track: interrupted before the fit started; nothing written", file=sys.stderr)
            return exit_codes.INTERRUPTED


def _refuse_to_replace(out: Path, force: bool) -> None:
    """``--out`` must name a file, and its track, report and plot replace earlier ones only with ``--force``."""
    if out.is_dir():
        raise ConfigError("is a folder; --out names the track YAML file to write", file=out, key="--out")
    if not force:
        for path in output_paths(out).values():
            if path.exists():
                raise ConfigError("exists (use --force to replace it, or choose another --out)", file=path)


def _run(args: argparse.Namespace, guard) -> int:
    import sys

    _refuse_to_replace(Path(args.out), args.force)
    fmt = args.format
    if fmt is None:
        fmt = detect_format(args.input)
        print(f"fit-track: {args.input}: format {fmt} (detected from the header)")
    sv = read_survey(args.input, fmt, args.boundaries, args.banking_sign)
    surface = args.surface or ("curved" if sv.cloud is not None else "flat")
    opt = FitOptions(
        step=args.step,
        surface=surface,
        w_centre=args.w_centre,
        w_edge=args.w_edge,
        w_cloud=args.w_cloud,
        reg_euler=args.reg_euler,
        reg_bank=args.reg_bank,
        reg_width=args.reg_width,
        reg_camber=args.reg_camber,
        huber_delta=args.huber_delta,
        max_iter=args.max_iter,
        print_level=0 if args.quiet else 5,
    )
    source = {"input": str(args.input), "format": fmt, "format_detected": args.format is None}
    if sv.banking_sign is not None:
        source["banking_sign"] = sv.banking_sign
    if args.boundaries:
        source["boundaries"] = str(args.boundaries)
    guard.set_mode("flag")  # a signal now stops IPOPT at its next iteration; the files still get written whole
    rep = fit_survey(sv, opt, args.out, name=args.name, reverse=args.reverse, source=source, should_stop=guard.stopped)
    rep.pop("_surface", None)
    paths = output_paths(args.out)
    if rep["track"] is None:  # interrupted, and the last iterate is not a valid track
        for w in rep["warnings"]:
            print(f"warning: {w}")
        print(f"racesim fit-track: interrupted; wrote {paths['report']} only (incomplete)", file=sys.stderr)
        return exit_codes.INTERRUPTED
    r = rep["residuals"]
    print(
        f"length {rep['length_m']:.3f} m, {rep['nodes']} nodes of {rep['step_m']:.3f} m "
        f"({'--step' if rep['step']['requested'] else 'step chosen from the survey'}); IPOPT {rep['ipopt']['status']} in "
        f"{rep['ipopt']['iterations']} iterations, {rep['wall_time_s']:.1f} s"
    )
    for ch, v in r.items():
        print(f"  {ch:15s} RMS {v['rms_m'] * 100:7.2f} cm, max {v['max_m'] * 100:7.2f} cm ({v['points']} points)")
    c = rep["closure"]
    sense = winding_sense(c["heading_turns"])
    print(f"  closure: {c['position_gap_m']:.2e} m, heading turns {c['heading_turns']:+.9f} ({sense})")
    for w in rep["warnings"]:
        print(f"warning: {w}")
    for k in ("track", "report", "png"):
        print(f"wrote {Path(paths[k])}")
    if rep["incomplete"]:
        print("racesim fit-track: interrupted; the files hold the last iterate (incomplete)", file=sys.stderr)
        return exit_codes.INTERRUPTED
    return 0 if rep["ipopt"]["success"] else 3
