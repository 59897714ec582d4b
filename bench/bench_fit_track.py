"""Benchmark of ``racesim fit-track``: the synthetic Darlington survey fitted at a 2 m step (~1050 nodes).

Prints the wall time (target <= 30 s) and the accuracy figures against the analytic track
(targets: centre line RMS <= 5 cm, banking RMS <= 0.2 deg, edge camber RMS <= 0.5 deg, Omega_z RMS
relative error <= 2 %, half-width RMS <= 5 cm), then fits public TUM files of
../shared/data/tracks (5 m stations, plan view; ``--corpus``, default IMS, Norisring and Spielberg)
when present, at the default step (``racesim.fitting.run.default_step``: the station spacing) times
each ``--step-factors`` entry (default 1; ``1,0.5`` compares with half the spacing), printing fit
time and centre/edge residuals (target: a 5 km circuit in a few seconds). With ``--lap`` it also
solves the curved lap of scenarios/darlington.yaml on the generating and the fitted track (40
intervals, the procedure of racesim.fitting.lapcheck; target |gap| < 0.1 %; about a minute more).

    .venv/bin/python bench/bench_fit_track.py [--out DIR] [--lap] [--corpus A,B] [--step-factors 1,0.5]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from racesim.fitting import generator, ocp, report, survey
from racesim.fitting.run import default_step, fit_survey
from racesim.track import load_track

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "tracks"
TARGETS = {
    "centre_rms_m": 0.05,
    "banking_rms_deg": 0.2,
    "edge_camber_left_rms_deg": 0.5,
    "edge_camber_right_rms_deg": 0.5,
    "omega_z_rel_rms": 0.02,
    "half_width_left_rms_m": 0.05,
    "half_width_right_rms_m": 0.05,
}


def fit_corpus_circuit(path: Path, factor: float, out: Path) -> None:
    """Fit one TUM circuit (flat) at ``factor`` times the default step; print time and residuals (cm)."""
    t0 = time.perf_counter()
    sv = survey.read_tum(path)
    step = factor * default_step(sv)
    r = fit_survey(sv, ocp.FitOptions(step=step, surface="flat"), out / f"{path.stem.lower()}.yaml", log=lambda s: None)
    r.pop("_surface")
    res = r["residuals"]
    cm = {k: f"{v['rms_m'] * 100:.1f}/{v['max_m'] * 100:.0f}" for k, v in res.items()}
    print(
        f"{path.stem} (TUM, step {r['step_m']:.2f} m = {factor:g} x default): length {r['length_m']:.0f} m, "
        f"{r['nodes']} nodes, {r['ipopt']['status']} in {r['ipopt']['iterations']} it, "
        f"{time.perf_counter() - t0:.1f} s; RMS/max cm: centre {cm['centre']}, left {cm['left_edge']}, "
        f"right {cm['right_edge']}"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="folder for the fitted tracks and reports (default: a temporary one)")
    ap.add_argument("--lap", action="store_true", help="also compare the lap on the fitted and generating tracks")
    ap.add_argument("--corpus", default="IMS,Norisring,Spielberg", help="TUM circuits to fit (comma separated)")
    ap.add_argument("--step-factors", default="1", help="multiples of the default step to fit them at")
    args = ap.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="bench_fit_"))
    truth = load_track(ROOT / "tracks" / "darlington.yaml").surface("curved")
    e, c = generator.write(generator.sample(truth), out, "darlington_survey", "of tracks/darlington.yaml")
    t0 = time.perf_counter()
    sv = survey.read_cloud(c, e)
    rep = fit_survey(sv, ocp.FitOptions(step=2.0), out / "darlington_fit.yaml", log=print)
    wall = time.perf_counter() - t0
    surf = rep.pop("_surface")
    ip = rep["ipopt"]
    print(
        f"Darlington fit: {rep['nodes']} nodes, wall {wall:.1f} s (target <= 30 s): build {ip['build_time_s']:.1f} s, "
        f"IPOPT {ip['solve_time_s']:.1f} s, {ip['iterations']} iterations, {ip['status']}"
    )
    print(
        f"  cloud: {len(sv.cloud)} points, {rep['cloud']['down_weighted_outliers']} down-weighted as outliers "
        f"(1 % generated), {rep['cloud']['rejected_outside_boundaries']} rejected outside the boundaries"
    )
    for ch, v in rep["residuals"].items():
        print(f"  residual {ch:15s} RMS {v['rms_m'] * 100:6.2f} cm  max {v['max_m'] * 100:6.2f} cm")
    acc = report.accuracy(surf, truth)
    for k, v in acc.items():
        tgt = TARGETS.get(k)
        flag = "" if tgt is None else (f"  (target <= {tgt}) " + ("ok" if v <= tgt else "FAIL"))
        print(f"  {k:28s} {v:.4g}{flag}")
    if args.lap:
        from racesim.fitting.lapcheck import compare_laps
        from racesim.lap.options import SolverOptions
        from racesim.scenario import load_scenario

        t0 = time.perf_counter()
        opts = SolverOptions(intervals=40, degree=3, qss_step=50.0, output_step=5.0)
        lc = compare_laps(load_scenario(ROOT / "scenarios" / "darlington.yaml"), out / "darlington_fit.yaml", out, opts)
        laps = {
            k: ", ".join(f"{t:.4f}" + ("" if ok else " (not converged)") + f" <- {src}" for t, ok, src in v)
            for k, v in lc["laps"].items()
        }
        gap = "n/a" if lc["gap"] is None else f"{lc['gap']:+.4%}"
        print(
            f"Darlington lap (curved, 40 intervals; each solve <- its start): "
            f"generating [{laps['truth']}] s, fitted [{laps['fitted']}] s; best {lc['truth_s']:.4f} / "
            f"{lc['fitted_s']:.4f} s, gap {gap} (target |gap| < 0.1 %), {time.perf_counter() - t0:.0f} s"
        )
    factors = [float(f) for f in args.step_factors.split(",")]
    for name in args.corpus.split(","):
        path = DATA / f"{name}.csv"
        if not path.is_file():
            print(f"{name}: {path} absent, skipped")
            continue
        for factor in factors:
            fit_corpus_circuit(path, factor, out)
    print(f"outputs in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
