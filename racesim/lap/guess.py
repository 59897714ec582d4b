"""Initial guesses of the lap solve: the quasi-steady lap (:mod:`racesim.qss`) on the minimum-curvature
or centre line, or an earlier ``solution.csv`` (a warm start, also after a parameter change).

Symbols: ``s`` distance along the centre line (m), ``t`` time (s), rates per second (1/s).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from racesim.core.errors import ConfigError
from racesim.io.csvio import read_csv
from racesim.model import CarOnTrack
from racesim.ocp import InitialGuess

#: clearance (m) the minimum-curvature guess line keeps from each boundary beyond the car's half track
LINE_CLEARANCE = 0.5


def guess_from_qss(model: CarOnTrack, step: float, line: str = "minimum_curvature") -> tuple[InitialGuess, Any]:
    """The quasi-steady lap at stations ``step`` m apart along ``line`` (``GUESS_LINES``) as an initial guess.

    Returns the guess and the :class:`~racesim.qss.profile.QSSResult` (lap time, failed stations).
    """
    from racesim.qss.profile import solve_qss, stations
    from racesim.qss.racing_line import minimum_curvature_line

    n_line = None
    if line == "minimum_curvature":
        ch = model.car.chassis
        n_line = minimum_curvature_line(model.surface, stations(model.surface.length, step),
                                        margin=max(ch.w_f, ch.w_r) + LINE_CLEARANCE)  # fmt: skip
    res = solve_qss(model, step=step, n_line=n_line)
    values = dict(res.states)
    values["t"] = res.t
    values.update(rates_along(res.t, res.lap_time_s, values))
    return InitialGuess(res.s, values), res


def describe_failed_stations(qss: Any, most: int = 6) -> str:
    """One line naming the quasi-steady stations that found no plausible steady state."""
    listed = ", ".join(f"{x:.0f}" for x in qss.failed_s[:most])
    more = f" and {len(qss.failed_s) - most} more" if len(qss.failed_s) > most else ""
    return (f"quasi-steady lap: no plausible steady state at {len(qss.failed_s)} of {len(qss.s)} stations "
            f"(s = {listed}{more} m): their states are interpolated from the neighbouring stations")  # fmt: skip


def rates_along(t: np.ndarray, lap_time: float, values: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The rate variables that a steady-state profile leaves out, as time derivatives along it.

    The steer rate ``delta_rate`` (rad/s) and acceleration ``delta_acc`` (rad/s^2) and the slip-ratio
    rates ``kappa_rate_*`` (1/s) from periodic central differences in the profile's time ``t`` (s, one
    lap ``lap_time``; second order on the uneven times). Without them the collocated rows ``delta' = delta_rate``, ``kappa' = kappa_rate``
    start far from zero (by up to 400 scaled units on a road course) wherever the profile's steer or
    slips change.
    """
    t_ext = np.concatenate([[t[-1] - lap_time], t, [t[0] + lap_time]])

    def rate(x: np.ndarray) -> np.ndarray:
        return np.gradient(np.concatenate([[x[-1]], x, [x[0]]]), t_ext)[1:-1]

    out = {}
    if "delta" in values:
        out["delta_rate"] = rate(values["delta"])
        out["delta_acc"] = rate(out["delta_rate"])
    for name in [k for k in values if k.startswith("kappa_")]:
        out[f"kappa_rate_{name[len('kappa_') :]}"] = rate(values[name])
    return out


def guess_from_csv(path: Path, model: CarOnTrack) -> InitialGuess:
    """A warm start from an earlier ``solution.csv`` (any grid; missing columns default)."""
    table = read_csv(path, required=["s"])
    values = {}
    names = [*model.states.names, *model.controls.names, *model.algebraics.names]
    for name in names:
        if name in table.header:
            values[name] = table.column(name)
    s = table.column("s")
    if len(s) < 4:
        raise ConfigError("too few rows for a warm start", file=path, expected="at least 4")
    return InitialGuess(s, values)
