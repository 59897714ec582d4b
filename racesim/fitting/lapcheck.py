"""Lap-time check of a fitted track against the track that generated its survey.

The minimum-lap-time problem of a scenario is solved on the scenario's own track (the truth) and on
the fitted track with identical solver settings (:func:`racesim.lap.solve.solve_scenario`).

On a coarse lap mesh the NLP of a cambered oval has several local optima a few tenths of a percent
apart (on the synthetic Darlington at 40 intervals they differ in how far out the line runs
through Turns 3-4), and which one IPOPT reaches from the quasi-steady guess changes with
sub-centimetre changes of the road. Two arbitrary local optima would measure IPOPT's path, not
the fit. So each track is solved from its own quasi-steady guess, then warm-started from the other
track's best solution so far, back and forth until neither best changes (at most ``rounds``
rounds), and the best converged laps are compared: both are then the best optimum found from the
same set of starting lines.

Symbols: ``t`` lap time (s); ``gap = (t_fitted - t_truth) / t_truth``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import attrs

from racesim.lap.options import SolverOptions
from racesim.lap.solve import solve_scenario

#: A warm-started lap replaces a track's best only when faster by more than this fraction (so the
#: back-and-forth stops once the two tracks hand each other the same optimum).
IMPROVEMENT = 1e-5


def compare_laps(
    scenario: Any,
    fitted_track: str | Path,
    out: str | Path,
    opts: SolverOptions,
    surface: str = "curved",
    rounds: int = 3,
) -> dict[str, Any]:
    """Solve ``scenario`` on its track and on ``fitted_track`` (results in ``out/<name>_<k>``).

    Returns ``laps`` ({"truth", "fitted"}: list of ``(lap s, converged, start)``, the quasi-steady
    start first), ``truth_s`` and ``fitted_s`` (best converged lap, s, or None) and ``gap``
    (fraction, or None when a track has no converged lap).
    """
    out = Path(out)
    scenarios = {"truth": scenario, "fitted": attrs.evolve(scenario, track_path=Path(fitted_track))}
    car = scenario.car()
    laps: dict[str, list[tuple[float, bool, str]]] = {"truth": [], "fitted": []}
    best: dict[str, tuple[float, Path] | None] = {"truth": None, "fitted": None}
    tried: dict[str, set[Path]] = {"truth": set(), "fitted": set()}

    def solve(name: str, warm: Path | None) -> None:
        folder = out / f"{name}_{len(laps[name])}"
        folder.mkdir(parents=True, exist_ok=True)
        res = solve_scenario(
            scenarios[name], surface, folder, opts=opts, warm_start=warm, progress=lambda line: None, car=car
        )
        t, ok = float(res.summary["lap_time_s"]), bool(res.summary["converged"])
        laps[name].append((t, ok, "quasi-steady" if warm is None else warm.name))
        if ok and (best[name] is None or t < best[name][0] * (1 - IMPROVEMENT)):
            best[name] = (t, folder)

    for name in scenarios:
        solve(name, None)
    for _ in range(rounds):
        new = False
        for name, other in (("truth", "fitted"), ("fitted", "truth")):
            src = best[other]
            if src is not None and src[1] not in tried[name]:
                tried[name].add(src[1])
                solve(name, src[1])
                new = True
        if not new:
            break
    t_truth = best["truth"][0] if best["truth"] else None
    t_fit = best["fitted"][0] if best["fitted"] else None
    gap = None if t_truth is None or t_fit is None else (t_fit - t_truth) / t_truth
    return {"laps": laps, "truth_s": t_truth, "fitted_s": t_fit, "gap": gap}
