"""Events of a forward run, each with time ``t`` (s) and distance ``s`` (m).

=================  ====================================================================
kind               condition (first row where it becomes true; reported once per episode)
=================  ====================================================================
lap_complete       ``s`` crosses the start line ``k L`` (time interpolated at the line)
off_track          a wheel's ``wheel_n_ij`` beyond ``half_width_right`` or ``-half_width_left``
loss_of_control    ``|side-slip| > sideslip_limit`` or ``|chi| > pi/2``
tyre_lift          a load ``F_ijz > -lift_load`` (negative in contact)
solver_failure     a non-finite state, a Newton residual above 1e-4 or ``u < 1 m/s``
=================  ====================================================================
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import attrs
import numpy as np

from racesim.chassis import CORNERS

#: Newton residual (scaled, :class:`racesim.model.stepper.StageSolver`) above which a step has failed.
RESIDUAL_LIMIT = 1e-4


@attrs.define
class Event:
    kind: str
    t: float
    s: float
    detail: str = ""

    def to_mapping(self) -> dict[str, Any]:
        return {"kind": self.kind, "time_s": self.t, "distance_m": self.s, "detail": self.detail}


class EventDetector:
    """Scans recorded rows chunk by chunk; keeps laps and events; says where to stop."""

    def __init__(self, sim: Any, s0: float) -> None:
        self.opts = sim.options
        self.h = float(self.opts.step)
        self.length = float(sim.surface.length)
        cols = sim.columns
        self.c = {k: cols.index(k) for k in ("time", "s", "u", "chi", "sideslip", "newton_residual")}
        self.wheel = [cols.index(f"wheel_n_{c}") for c in CORNERS]
        self.fz = [cols.index(f"fz_{c}") for c in CORNERS]
        self.hwl, self.hwr = cols.index("half_width_left"), cols.index("half_width_right")
        self.next_line = self.length * (math.floor(s0 / self.length + 1e-12) + 1)
        self.start_t = 0.0
        self.crossings: list[float] = []
        self.lines: list[float] = []
        self.events: list[Event] = []
        self.active: dict[str, bool] = {}
        self.nx = len(sim.state_names)

    def lap_times(self) -> list[float]:
        times = [self.start_t, *self.crossings]
        return [b - a for a, b in itertools.pairwise(times)]

    def _flags(self, rows: np.ndarray) -> dict[str, np.ndarray]:
        c, o = self.c, self.opts
        out: dict[str, np.ndarray] = {}
        wn = rows[:, self.wheel]
        margin = o.off_track_margin
        off = (wn > rows[:, [self.hwr]] + margin) | (wn < -rows[:, [self.hwl]] - margin)
        for j, corner in enumerate(CORNERS):
            out[f"off_track:{corner}"] = off[:, j]
            out[f"tyre_lift:{corner}"] = rows[:, self.fz[j]] > -o.lift_load
        out["loss_of_control:sideslip"] = np.abs(rows[:, c["sideslip"]]) > o.sideslip_limit
        out["loss_of_control:heading"] = np.abs(rows[:, c["chi"]]) > math.pi / 2
        bad = (
            ~np.all(np.isfinite(rows), axis=1)
            | (rows[:, c["newton_residual"]] > RESIDUAL_LIMIT)
            | (rows[:, c["u"]] < 1.0)
        )
        out["solver_failure:step"] = bad
        return out

    def scan(self, rows: np.ndarray, x_next: np.ndarray) -> tuple[int | None, str]:
        """Record events in ``rows``; the row index to stop at (inclusive) and why, or ``(None, '')``."""
        stop: int | None = None
        why = ""
        flags = self._flags(rows)
        first: list[tuple[int, str, str]] = []
        for name, f in flags.items():
            kind, _, detail = name.partition(":")
            was = self.active.get(name, False)
            rising = np.flatnonzero(f & ~np.r_[was, f[:-1]])
            for i in rising:
                first.append((int(i), kind, detail))
            self.active[name] = bool(f[-1])
        # lap lines between consecutive rows (and to the state after the chunk)
        s = np.r_[rows[:, self.c["s"]], x_next[0] if np.all(np.isfinite(x_next)) else np.nan]
        t = np.r_[rows[:, self.c["time"]], rows[-1, self.c["time"]] + self.h]
        laps_wanted = int(self.opts.laps)
        with np.errstate(invalid="ignore"):
            while True:  # vectorised: the first row pair that straddles the next line, one line at a time
                hit = np.flatnonzero((s[:-1] < self.next_line) & (self.next_line <= s[1:]) & np.isfinite(s[1:]))
                if not len(hit):
                    break
                i = int(hit[0])
                frac = (self.next_line - s[i]) / (s[i + 1] - s[i])
                tc = float(t[i] + frac * (t[i + 1] - t[i]))
                self.crossings.append(tc)
                self.lines.append(self.next_line)
                first.append((i, "lap_complete", f"lap {len(self.crossings)}"))
                self.next_line += self.length
        first.sort(key=lambda e: e[0])
        for i, kind, detail in first:
            if stop is not None and i > stop:
                break
            if kind == "lap_complete":
                n = int(detail.split()[-1])
                self.events.append(Event(kind, self.crossings[n - 1], float(self.lines[n - 1]), detail))
                if laps_wanted > 0 and n >= laps_wanted and stop is None:
                    stop, why = min(i + 1, len(rows) - 1), "laps_complete"
            else:
                self.events.append(Event(kind, float(rows[i, self.c["time"]]), float(rows[i, self.c["s"]]), detail))
                if kind in self.opts.stop_on and stop is None:
                    stop, why = i, kind
        return stop, why
