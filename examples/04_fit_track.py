"""Example 4: fit a track to a survey in the TUM CSV format and look at the residuals.

Run: ``python examples/04_fit_track.py [--small]``. The paper fits its track functions to a
LiDAR survey by a secondary optimal-control problem (Sections 2-3); racesim's version is
:mod:`racesim.fitting` (also ``racesim fit-track SURVEY.csv --format tum --out tracks/NAME.yaml``).

1. A survey with a known answer: the synthetic Darlington sampled as a TUM file by
   :func:`racesim.fitting.generator.write_tum` (columns ``x_m, y_m, z_m, w_tr_right_m,
   w_tr_left_m, banking_rad`` in the surveyors' z-up frame, i.e. racesim's ``(x, -y, -z)``; TUM's
   convention: plan-view widths, banking positive raising the LEFT edge, so this anticlockwise
   oval's turns carry negative values; centre-line stations every ``station_step`` m with 1 cm of
   Gaussian noise on every coordinate and width, 0.05 deg on the banking). A TUM file has no
   cross-section shape, so the fit is the ``flat`` variant, and it is
   compared with the true flat Darlington: centre-line, banking, width and curvature errors
   (:func:`racesim.fitting.report.accuracy`).
2. If ``../shared/data/tracks/IMS.csv`` (the TUM racetrack database's Indianapolis, no elevation)
   is present beside the repository, it is fitted too (a level track, at the default step: the
   file's 5 m station spacing).

Residuals are the distances from each survey point to the fitted surface's centre line and
boundaries; each fit writes its track YAML, ``*_fit_report.json`` and ``*_fit_residuals.png``
into ``04_fit_track/``, plus ``darlington_banking.png`` (fitted against true banking along s).
Small mode: 5 m stations and a 10 m grid (a 2 m grid in full mode).
"""

from __future__ import annotations

import _common
import numpy as np

from racesim.fitting.generator import write_tum
from racesim.fitting.ocp import FitOptions
from racesim.fitting.report import accuracy
from racesim.fitting.run import fit_survey
from racesim.fitting.survey import read_tum
from racesim.track import load_track

IMS = _common.ROOT.parent / "shared" / "data" / "tracks" / "IMS.csv"


def show(rep: dict) -> None:
    ip = rep["ipopt"]
    print(f"  length {rep['length_m']:.3f} m, {rep['nodes']} nodes of {rep['step_m']:.3f} m; IPOPT {ip['status']} "
          f"in {ip['iterations']} iterations, {rep['wall_time_s']:.1f} s")  # fmt: skip
    for ch, v in rep["residuals"].items():
        print(f"  residual {ch:12s} RMS {v['rms_m'] * 100:6.2f} cm, max {v['max_m'] * 100:6.2f} cm "
              f"at s = {v['max_at_s_m']:.0f} m ({v['points']} points)")  # fmt: skip
    c = rep["closure"]
    print(f"  closure {c['position_gap_m']:.2e} m, heading turns {c['heading_turns']:+.6f}")
    b = rep["banking"]
    print(f"  banked toward the inside of the turns by {b['inward_bank_deg']:+.2f} deg (curvature-weighted mean)")
    for w in rep["warnings"]:
        print(f"  note: {w}")


def main() -> int:
    small = _common.small()
    out = _common.out_dir("04_fit_track")
    station_step, step = (5.0, 10.0) if small else (2.0, 2.0)
    max_iter = 100 if small else 300

    print(f"1. synthetic Darlington as a TUM survey (stations every {station_step} m), fitted on a {step} m grid")
    truth = load_track(_common.TRACK).surface("flat")
    csv = write_tum(truth, out / "darlington_tum.csv", station_step, noise=0.01, banking_noise=np.radians(0.05),
                    seed=3, label="of the synthetic Darlington (flat variant)")  # fmt: skip
    print(f"wrote {csv}")
    sv = read_tum(csv)
    opt = FitOptions(step=step, surface="flat", max_iter=max_iter)
    rep = fit_survey(sv, opt, out / "darlington_fit.yaml", name="Darlington (fitted to a synthetic TUM survey)",
                     source={"input": str(csv), "format": "tum"}, log=lambda line: print(f"  {line}"))  # fmt: skip
    fitted = rep.pop("_surface")
    show(rep)
    acc = accuracy(fitted, truth, ds=2.0)
    print("  against the true track (sampled every 2 m):")
    for k, v in acc.items():
        print(f"    {k:24s} {v:+.4g}")
    s = np.arange(0.0, truth.length, 2.0)
    plt = _common.pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(11, 5.5), sharex=True)
    sf = s * fitted.length / truth.length
    b_true = truth.lateral_slope_deg(s, 0.0)
    b_fit = fitted.lateral_slope_deg(sf, 0.0)
    ax1.plot(s, b_true, label="true")
    ax1.plot(s, b_fit, "--", label="fitted")
    ax1.set(ylabel="banking (deg)", title="synthetic Darlington from a TUM survey: banking along s")
    ax1.legend(fontsize=8)
    ax2.plot(s, b_fit - b_true)
    ax2.set(xlabel="s (m)", ylabel="fitted - true (deg)")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    _common.save(fig, out / "darlington_banking.png")
    print(f"wrote {out / 'darlington_fit.yaml'}, darlington_fit_fit_report.json, darlington_fit_fit_residuals.png")

    if IMS.is_file():
        ims_step = 20.0 if small else None  # None: the survey's 5 m station spacing
        print(f"\n2. {IMS} (TUM racetrack database), fitted on a {ims_step or 'default'} m grid")
        sv = read_tum(IMS)
        rep = fit_survey(sv, FitOptions(step=ims_step, surface="flat", max_iter=max_iter), out / "ims_fit.yaml",
                         name="Indianapolis (TUM)", source={"input": str(IMS), "format": "tum"},
                         log=lambda line: print(f"  {line}"))  # fmt: skip
        rep.pop("_surface")
        show(rep)
        print(f"wrote {out / 'ims_fit.yaml'}, ims_fit_fit_report.json, ims_fit_fit_residuals.png")
    else:
        print(f"\n2. {IMS} not found: skipping the Indianapolis fit")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
