"""Run the forward simulation of a scenario and write its results (mirrors :mod:`racesim.lap.solve`).

Pipeline: scenario -> the ``simulation:`` section (:func:`simulation_options`) -> the car on the
track (:meth:`racesim.scenario.Scenario.model`) and the driver (:meth:`~racesim.scenario.Scenario.driver`)
-> :class:`~racesim.sim.simulator.Simulator` (the step compiled once, cached) -> ``summary.json``
then ``trajectory.csv`` (:func:`racesim.sim.output.write_run`). ``racesim simulate`` maps its
arguments onto :func:`simulate_scenario` and prints; signal handling stays in the command, which
passes the contexts the run and the writing are entered in.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import attrs

from racesim.core.errors import ConfigError
from racesim.sim.options import SimulationOptions
from racesim.sim.output import write_run
from racesim.sim.simulator import Simulator


@attrs.frozen
class SimRun:
    """One simulation: the model, the driver's key, the options, the simulator's result and the summary written."""

    model: Any
    driver: str
    options: SimulationOptions
    result: Any
    summary: dict[str, Any]


def driver_key(driver: Any) -> str:
    """The registry key of a driver object, else its ``module:Class`` path."""
    key = getattr(type(driver), "key", "")
    return key or f"{type(driver).__module__}:{type(driver).__qualname__}"


def simulation_options(scenario: Any, laps: float | None = None) -> SimulationOptions:
    """The scenario's ``simulation:`` section (defaults when it has none); ``laps`` overrides its ``laps``."""
    opts = scenario.section("simulation") or SimulationOptions()
    if laps is not None:
        if laps < 0:
            raise ConfigError("--laps must be >= 0", found=laps)
        opts = attrs.evolve(opts, laps=float(laps))
    return opts


def simulate_scenario(
    scenario: Any,
    out: Path,
    opts: SimulationOptions,
    *,
    driver: Any = None,
    say: Callable[[str], None] = print,
    progress: Callable[[float, float, int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    running: Any = None,
    writing: Any = None,
    extra: dict[str, Any] | None = None,
) -> SimRun:
    """Simulate ``scenario`` with ``driver`` (a driver object, from :meth:`~racesim.scenario.Scenario.driver`;
    default: the scenario's ``driver:`` section) into ``out`` (prepared by the caller).

    ``progress(t, s, laps)`` is called once a chunk (t simulated time, s; s distance, m); ``should_stop()``
    ends the run at the next chunk, keeping the rows so far. ``running`` and ``writing`` are optional
    context managers entered while the simulator runs and while the results are written (the CLI's
    let a signal stop the run, then defer it until the result set is whole). ``extra`` goes into
    ``summary.json``.
    """
    chosen = driver if driver is not None else scenario.driver()
    name = driver_key(chosen)
    say(f"simulate: {scenario.name}, driver {name}, step {opts.step * 1e3:g} ms, {opts.method}, laps {int(opts.laps)}")
    model = scenario.model()
    sim = Simulator(model, chosen, opts)
    with running if running is not None else contextlib.nullcontext():
        result = sim.run(should_stop=should_stop, progress=progress)
    with writing if writing is not None else contextlib.nullcontext():
        summary = write_run(out, result, model.surface, **(extra or {}))
    return SimRun(model=model, driver=name, options=opts, result=result, summary=summary)
