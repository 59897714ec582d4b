"""Options of the ``simulation:`` scenario section (declared with units and ranges)."""

from __future__ import annotations

from typing import Any

import attrs

from racesim.core import params as _params
from racesim.core.fields import choice, flag, names
from racesim.core.params import quantity

EVENTS = ("lap_complete", "off_track", "loss_of_control", "tyre_lift", "solver_failure")
METHODS = ("rk4", "idas")


@attrs.frozen
class SimulationOptions:
    """Time-stepper options (``simulation:`` section)."""

    step: float = quantity("s", "fixed time step (rk4) or driver sample time (idas)", default=0.005, lower=1e-5)
    method: str = choice("integrator: fixed-step RK4 (compiled) or CasADi's IDAS", METHODS, default="rk4")
    newton_iterations: float = quantity(
        "-",
        "Newton iterations on the loads at each RK4 stage, started from loads extrapolated from the last step's",
        default=1,
        lower=1,
        upper=20,
    )
    laps: float = quantity("-", "laps to run", default=1, lower=0, upper=1000)
    max_time: float = quantity("s", "stop after this much simulated time", default=600.0, lower=0.0)
    chunk_time: float = quantity("s", "simulated time per compiled call (compiled drivers)", default=0.5, lower=1e-3)
    output_interval: float = quantity("s", "trajectory row spacing (0: every step)", default=0.01, lower=0.0)
    progress_interval: float = quantity("s", "simulated time between progress lines", default=5.0, lower=0.0)
    start_speed: float = quantity("m/s", "initial forward speed u", default=40.0, lower=1.0)
    start_s: float = quantity("m", "initial distance s", default=0.0)
    start_n: float = quantity("m", "initial lateral position n", default=0.0)
    sideslip_limit: float = quantity("rad", "loss of control beyond this |side-slip|", default=0.25, angle=True)
    lift_load: float = quantity("N", "a tyre lifts when its load magnitude falls below this", default=0.0, lower=0.0)
    off_track_margin: float = quantity(
        "m",
        "a wheel is off when its contact point is beyond the edge by more than this (the optimal lap rides the "
        "edge at its collocation points and its interpolation crosses it by millimetres in between)",
        default=0.05,
        lower=0.0,
    )
    stop_on: tuple[str, ...] = names(
        "events that end the run (every event is recorded)",
        EVENTS,
        default=("off_track", "loss_of_control", "solver_failure"),
    )
    jit: bool = flag(
        "compile the step with the C compiler (cached by content hash); CasADi's virtual machine when false "
        "or when compiling fails",
        default=True,
    )
    idas_tolerance: float = quantity("-", "IDAS relative and absolute tolerance", default=1e-8, lower=1e-14)

    def __attrs_post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}")
        bad = [e for e in self.stop_on if e not in EVENTS]
        if bad:
            raise ValueError(f"unknown event {bad[0]!r} in stop_on")


def load_simulation(data: Any, file: str | None = None, key: str = "simulation") -> SimulationOptions:
    """Validate a ``simulation:`` mapping (ConfigError naming the key path)."""
    return _params.from_mapping(SimulationOptions, {} if data is None else data, file=file, key=key)
