"""Open-loop driver: user time series of steering, throttle and brake, linear in time, ends held.

YAML: ``driver: {model: open_loop, time: [0, 1, 2], steer: [0, 0.01, 0], throttle: [...], brake: [...]}``
(lists; a missing channel is zero) or ``driver: {model: open_loop, file: inputs.csv}`` with columns
``time`` (s), ``steer`` (rad, positive right), ``throttle``, ``brake`` (0..1). ``symbolic = True``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from racesim.core.errors import ConfigError
from racesim.core.fields import finite
from racesim.drivers.base import Driver
from racesim.drivers.lookup import Table
from racesim.io.csvio import read_csv
from racesim.io.loading import resolve_reference

CHANNELS = ("steer", "throttle", "brake")


class OpenLoop(Driver):
    """Time series of pedals and steering; registry key ``open_loop``."""

    key = "open_loop"
    longitudinal = "pedals"
    symbolic = True

    def __init__(self, series: dict[str, Any] | None = None) -> None:
        super().__init__(None)
        series = dict(series or {})
        if "time" not in series:
            raise ConfigError("open_loop needs a 'time' series", expected="time: [t0, t1, ...] (s)")
        time = np.asarray(series["time"], float)
        self.series = {"time": time}
        for ch in CHANNELS:
            self.series[ch] = np.asarray(series.get(ch, np.zeros_like(time)), float)
        self._tables = {ch: Table(time, self.series[ch], f"open_loop_{ch}") for ch in CHANNELS}

    @classmethod
    def from_mapping(cls, data: Any, *, file: str | None = None, key: str = "", ignore: tuple[str, ...] = ("model",)):
        data = {k: v for k, v in dict(data).items() if k not in ignore}
        allowed = {"file", "time", *CHANNELS}
        for k in data:
            if k not in allowed:
                raise ConfigError(
                    "unknown key", file=file, key=f"{key}.{k}" if key else k, expected=", ".join(sorted(allowed))
                )
        if "file" in data:
            table = read_csv(resolve_reference(data["file"], file, f"{key}.file"), required=("time",))
            series = {"time": table.column("time")}
            for ch in CHANNELS:
                if ch in table.header:
                    series[ch] = table.column(ch)
        else:
            series = {}
            for k, v in data.items():
                if not isinstance(v, list) or not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) for x in v
                ):
                    raise ConfigError("wrong type", file=file, key=f"{key}.{k}", expected="a list of numbers", found=v)
                if not all(finite(x) for x in v):  # an integer beyond float range counts as not finite
                    raise ConfigError("bad value", file=file, key=f"{key}.{k}", expected="a list of finite numbers",
                                      found=v)  # fmt: skip
                series[k] = v
            n = len(series.get("time", []))
            for k, v in series.items():
                if len(v) != n:
                    raise ConfigError(
                        "length differs from 'time'", file=file, key=f"{key}.{k}", expected=f"{n} values", found=len(v)
                    )
        try:
            return cls(series)
        except ConfigError as exc:
            raise exc.at(file, key) from None

    def to_mapping(self) -> dict[str, Any]:
        return {"model": self.key, **{k: v.tolist() for k, v in self.series.items()}}

    def targets(self, t: Any, state: dict[str, Any], outputs: dict[str, Any]) -> dict[str, Any]:
        return {ch: self._tables[ch](t) for ch in CHANNELS}
