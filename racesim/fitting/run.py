"""End-to-end track fit: survey -> initial guess -> OCP -> track YAML, fit report JSON and residual PNG.

Outputs beside ``out`` (``tracks/NAME.yaml``): ``NAME_fit_report.json`` and ``NAME_fit_residuals.png``.
Every file is written atomically (temporary file + rename) and only after the solve, so an
interrupted fit leaves nothing half-written; a fit stopped by ``should_stop`` (Ctrl-C in
``racesim fit-track``) writes its last iterate marked incomplete. The track YAML is written last and is re-loaded
through :func:`racesim.track.load_track` before the report is finalised (the loader's own
closure check must pass).

Data-sufficiency rules (ConfigError): at least one boundary station per two grid steps
(``stations >= N / 2``), and for a cloud at least two points per step on average.

Default step (``FitOptions.step`` None, ``racesim fit-track`` without ``--step``):
:func:`default_step` gives one grid node per survey station, ``h = L0 / N`` with
``N = min(stations, floor(L0 / MIN_DEFAULT_STEP), floor(cloud points / 2))`` (``L0`` the station
polyline's length): the station spacing (5 m on the TUM racetrack database), never finer than
:data:`MIN_DEFAULT_STEP`, and never finer than the data rules allow. On the TUM circuits a finer
grid changes nothing: at half the spacing the edge residuals of Spielberg, Norisring, Budapest,
Silverstone and Spa moved by at most 0.5 cm RMS and 4 cm max, for 1.5 to 2.1 times the fit time.
Their metre-sized maxima sit in 8-15 m hairpins and width steps of the data, where the curvature
and width penalties round the line: ``reg_euler`` 100 times smaller cut Spielberg's and
Norisring's centre-line maxima from 1.7 m to 0.3-0.5 m and their edge maxima by half.

Crossings: a plan-view survey of a lap that passes over itself (a bridge or tunnel,
:mod:`racesim.fitting.crossings`) fits like any other (its heading winds by 0 turns for a figure of
eight); each crossing is a warning and an entry of the report's ``crossings`` (``s`` of both passes
on the fitted track, the survey's arc length scaled to the fitted length).

Banking guard: every fit reports :func:`racesim.fitting.report.inward_bank` of the written track;
an adverse one (falling toward the outside of most of the turning) is a warning naming the option
that reads the survey's banking the other way.
"""

from __future__ import annotations

import math
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from racesim.core.errors import ConfigError
from racesim.fitting import report
from racesim.fitting.export import track_mapping
from racesim.fitting.ocp import FitOptions, FitResult, fit
from racesim.fitting.projection import initial_guess
from racesim.fitting.survey import Survey
from racesim.io import yamlio


def output_paths(out: str | Path) -> dict[str, Path]:
    p = Path(out)
    return {
        "track": p,
        "report": p.with_name(f"{p.stem}_fit_report.json"),
        "png": p.with_name(f"{p.stem}_fit_residuals.png"),
    }


#: Finest grid step the default takes, m: the ~2 m of MODEL_NOTES §6 at which the weights were
#: tuned on the synthetic Darlington's 1 m boundary survey.
MIN_DEFAULT_STEP = 2.0
#: Fewest grid nodes :func:`racesim.fitting.projection.initial_guess` accepts.
MIN_NODES = 16


def station_spacing(sv: Survey) -> float:
    """Mean distance between the survey's centre stations, m."""
    return sv.polyline_length() / sv.stations


def default_step(sv: Survey) -> float:
    """The grid step when none is given: one node per station, at least ``MIN_DEFAULT_STEP`` (module docstring), m."""
    length = sv.polyline_length()
    nodes = min(sv.stations, math.floor(length / MIN_DEFAULT_STEP))
    if sv.cloud is not None:
        nodes = min(nodes, len(sv.cloud) // 2)
    return length / max(nodes, MIN_NODES)  # too sparse a survey for 16 nodes: check_sufficient says so


def check_sufficient(sv: Survey, n_nodes: int, opt: FitOptions) -> None:
    """ConfigError when the survey is too sparse for the step (module docstring)."""
    spacing = station_spacing(sv)
    if sv.stations < n_nodes / 2:
        raise ConfigError(
            "too few survey stations for the step",
            file=sv.file,
            key="--step",
            expected=f"a step of at least {spacing / 2:.2f} m (stations every {spacing:.2f} m; without --step "
            f"the step is chosen from the spacing), or at least {int(np.ceil(n_nodes / 2))} stations",
            found=f"{sv.stations} stations for {n_nodes} steps of {opt.step} m",
            has_found=True,
        )
    if sv.cloud is not None and len(sv.cloud) < 2 * n_nodes:
        raise ConfigError(
            "too few cloud points for the step",
            file=sv.file,
            expected=f"at least {2 * n_nodes} points (2 per {opt.step} m step)",
            found=len(sv.cloud),
        )


def fit_survey(
    sv: Survey,
    opt: FitOptions,
    out: str | Path,
    *,
    name: str | None = None,
    reverse: bool = False,
    source: dict[str, Any] | None = None,
    log: Callable[[str], None] = print,
    should_stop: Callable[[], bool] | None = None,
) -> dict[str, Any]:
    """Fit ``sv`` and write the three files; returns the report mapping.

    ``should_stop`` (polled every IPOPT iteration, e.g. a Ctrl-C flag) ends the fit early: the
    files then hold the last iterate and are marked incomplete (report ``"incomplete": true``,
    a ``# INCOMPLETE`` header and ``generator.incomplete: true`` in the track YAML). If that
    iterate does not pass the track loader's checks, only the report is written (``"track": null``).
    """
    t0 = time.perf_counter()
    warnings = list(sv.warnings)
    if reverse:
        sv = sv.reversed()
    if opt.surface == "curved" and sv.cloud is None:
        warnings.append(
            "curved surface requested without a point cloud: two boundaries and a centre line do not determine "
            "the cross-section, so a_j stay near zero (regularised)"
        )
    if not sv.has_heights:
        warnings.append("the survey has no elevations: the track is fitted level (mu = phi = 0)")
    step = step_choice(sv, opt.step)
    opt = attrs.evolve(opt, step=step["step_m"])
    if not step["requested"]:
        log(f"fit-track: {step['rule']}")
    g = initial_guess(sv, opt.step)
    check_sufficient(sv, g.n, opt)
    log(
        f"fit-track: {sv.stations} stations, {0 if sv.cloud is None else len(sv.cloud)} cloud points, "
        f"{g.n} steps of {g.h:.4f} m, surface {opt.surface}"
    )
    res = fit(sv, g, opt, should_stop=should_stop)
    scale = res.length / sv.polyline_length()
    warnings += [c.warning(scale) for c in sv.crossings]
    if res.interrupted:
        warnings.append("INCOMPLETE: the fit was interrupted; the track is the last IPOPT iterate")
    elif not res.success:
        warnings.append(f"IPOPT did not converge ({res.status}); the track is the last iterate")
    if res.rejected_outside:
        warnings.append(f"{res.rejected_outside} cloud points beyond the boundaries (+{opt.outside_margin} m) rejected")
    paths = output_paths(out)
    track_name = name or paths["track"].stem
    source = dict(source or {}, reverse=bool(reverse))
    mapping = track_mapping(res, opt, name=track_name, source=source)
    if res.interrupted:
        mapping["generator"]["incomplete"] = True
    gap0 = close_exported(mapping)
    if gap0 > 1e-4:
        warnings.append(
            f"the exported spline centre line missed closure by {gap0:.4f} m; corrected by a smooth "
            "heading/inclination change of one period per lap"
        )
    # write the YAML to a temporary file first and load it back: the loader's checks must pass
    from racesim.track import load_track

    with tempfile.TemporaryDirectory() as tmp:
        probe = Path(tmp) / "probe.yaml"
        yamlio.dump(probe, mapping)
        try:
            track = load_track(probe)
        except ConfigError as exc:
            if not res.interrupted:
                raise
            return _interrupted_without_track(res, opt, warnings, time.perf_counter() - t0, paths, exc)
        surf = track.surface(opt.surface if opt.surface in track.variants else "flat")
    res_arrays = report.residuals(surf, sv, opt.huber_delta, res.cloud_used)
    bank = dict(report.inward_bank(surf), banking_sign=sv.banking_sign)
    if bank["adverse"]:
        warnings.append(adverse_banking_warning(sv, bank["inward_bank_deg"]))
    rep = _report(res, opt, surf, res_arrays, warnings, time.perf_counter() - t0, paths)
    rep["step"] = step
    rep["crossings"] = crossings_report(sv, scale)
    rep["banking"] = bank
    rep["source"] = source
    report.plot_residuals(res_arrays, paths["png"], title=f"{track_name}: fit residuals")
    report.write_json(paths["report"], rep)
    header = f"# Track fitted by 'racesim fit-track' (racesim.fitting); report: {paths['report'].name}\n"
    if res.interrupted:
        header += "# INCOMPLETE: the fit was interrupted; this is the last IPOPT iterate, not a converged fit.\n"
    header += "# Inertial axes z DOWN, n positive to the right, angles rad (see racesim/surfaces/base.py).\n"
    yamlio.dump(paths["track"], mapping, header=header)
    rep["_surface"] = surf
    return rep


def step_choice(sv: Survey, requested: float | None) -> dict[str, Any]:
    """The grid step to fit with (``requested``, or :func:`default_step`) and how it was chosen, for the report."""
    spacing = station_spacing(sv)
    if requested is not None:
        return {"step_m": requested, "requested": True, "station_spacing_m": spacing, "rule": "given (--step)"}
    step = default_step(sv)
    rule = (
        f"step {step:.3f} m chosen from the survey (one grid node per station, stations every {spacing:.3f} m; "
        f"at least {MIN_DEFAULT_STEP} m{'' if sv.cloud is None else ' and 2 cloud points per step'}); "
        "--step to override"
    )
    return {"step_m": step, "requested": False, "station_spacing_m": spacing, "rule": rule}


def crossings_report(sv: Survey, scale: float) -> list[dict[str, float]]:
    """The survey's bridge crossings for the report: both passes' ``s`` on the fitted track (m) and the angle (deg)."""
    return [{"s_a_m": c.s_a * scale, "s_b_m": c.s_b * scale, "angle_deg": c.angle_deg} for c in sv.crossings]


def adverse_banking_warning(sv: Survey, bank_deg: float) -> str:
    """The warning for a fitted track banked toward the outside of its turns, naming what flips it."""
    what = (
        f"the fitted banking falls toward the outside of the turns (curvature-weighted mean bank toward the "
        f"inside {bank_deg:+.1f} deg, below {report.ADVERSE_BANK_DEG} deg; no real circuit is banked so)"
    )
    if sv.banking_sign is not None:
        other = "tum" if sv.banking_sign == "reversed" else "reversed"
        return (
            f"{what}: the file's banking_rad was read with the {sv.banking_sign} sign (tum: positive raises the "
            f"LEFT edge); if it uses the other sign, fit again with --banking-sign {other}"
        )
    return (
        f"{what}: check that the file's z axis points up and that its left and right columns are the left "
        "and right of the running direction"
    )


def _interrupted_without_track(
    res: FitResult, opt: FitOptions, warnings: list[str], total: float, paths: dict[str, Path], exc: ConfigError
) -> dict[str, Any]:
    """The report of an interrupted fit whose last iterate is not a loadable track (no YAML, no PNG)."""
    warnings.append(f"the last iterate is not a valid track file, so none was written ({exc})")
    rep = {
        "track": None,
        "incomplete": True,
        "length_m": res.length,
        "nodes": res.n,
        "step_m": res.h,
        "surface": opt.surface,
        "residuals": {},
        "closure": {},
        "ipopt": _ipopt(res),
        "wall_time_s": total,
        "options": attrs.asdict(opt),
        "warnings": warnings,
    }
    report.write_json(paths["report"], rep)
    rep["_surface"] = None
    return rep


def _ipopt(res: FitResult) -> dict[str, Any]:
    return {
        "status": res.status,
        "success": res.success,
        "iterations": res.iterations,
        "solve_time_s": res.wall_time,
        "build_time_s": res.build_time,
    }


def _gap(mapping: dict[str, Any], dth: np.ndarray, dmu: np.ndarray) -> np.ndarray:
    from racesim.surfaces.centreline import CentreLine

    cl = mapping["centre_line"]
    s = np.asarray(cl["s"])
    c = CentreLine(
        s,
        np.asarray(cl["theta"]) + dth,
        np.asarray(cl["mu"]) + dmu,
        np.asarray(cl["phi"]),
        mapping["length"],
        cl["turns"],
        np.asarray(cl["origin"]),
        np.zeros((len(s), 0)),
    )
    return c.closure_error()


#: Relative singular-value cutoff of :func:`close_exported`'s least-norm steps.
CLOSE_RCOND = 1e-2


def close_exported(mapping: dict[str, Any]) -> float:
    """Close the exported centre line exactly (in place); returns the gap before, m.

    The OCP closes its Simpson-collocated line; the track file integrates a periodic quintic spline
    through the same nodes, which on a rough street circuit can differ by a centimetre per lap
    (the loader accepts 1 cm). The gap is removed by least-norm Gauss–Newton on
    ``theta += c1 sin(2 pi s/L) + c2 cos(2 pi s/L)``, ``mu += c3 sin + c4 cos`` (a smooth change of
    the order of gap / L rad). Each step is a truncated least-norm solve: directions along which the
    four coefficients move the end point by less than :data:`CLOSE_RCOND` of the best one are left
    out (a level track's z; the x of a figure of eight symmetric about its crossing, whose
    sensitivity is round-off): closing a gap along them would bend the line by a hundred or more
    times the gap, and that part of the gap stays for the loader's 1 cm check.
    """
    cl = mapping["centre_line"]
    s = np.asarray(cl["s"])
    basis = np.vstack([np.sin(2 * np.pi * s / mapping["length"]), np.cos(2 * np.pi * s / mapping["length"])])
    c = np.zeros(4)

    def gap(c: np.ndarray) -> np.ndarray:
        return _gap(mapping, c[:2] @ basis, c[2:] @ basis)

    g = gap(c)
    before = float(np.linalg.norm(g))
    for _ in range(3):
        if np.linalg.norm(g) < 1e-7:
            break
        J = np.column_stack([(gap(c + 1e-6 * e) - g) / 1e-6 for e in np.eye(4)])
        c = c - np.linalg.lstsq(J, g, rcond=CLOSE_RCOND)[0]
        g = gap(c)
    if before > 1e-7:
        cl["theta"] = [float(f"{v:.12g}") for v in np.asarray(cl["theta"]) + c[:2] @ basis]
        cl["mu"] = [float(f"{v:.12g}") for v in np.asarray(cl["mu"]) + c[2:] @ basis]
    return before


def _report(
    res: FitResult,
    opt: FitOptions,
    surf: Any,
    res_arrays: dict[str, Any],
    warnings: list[str],
    total: float,
    paths: dict[str, Path],
) -> dict[str, Any]:
    summ = report.summary(res_arrays, opt.huber_delta)
    out: dict[str, Any] = {
        "track": paths["track"].name,
        "incomplete": res.interrupted,
        "length_m": res.length,
        "nodes": res.n,
        "step_m": res.h,
        "surface": opt.surface,
        "residuals": summ,
        "closure": report.closure(surf),
        "ipopt": _ipopt(res),
        "wall_time_s": total,
        "cloud": {
            "rejected_outside_boundaries": res.rejected_outside,
            "down_weighted_outliers": summ.get("surface_height", {}).get("down_weighted_outliers", 0),
            "robust_loss": f"pseudo-Huber, delta {opt.huber_delta} m",
        },
        "options": attrs.asdict(opt),
        "warnings": warnings,
    }
    return out
