"""Driver component interface (forward simulation, :mod:`racesim.sim`).

A driver sees the time, the simulator state and the model's named outputs, and returns
**targets** for the actuator layer (:mod:`racesim.model.actuator`):

* ``longitudinal = "pedals"``: ``steer`` (rad, positive right), ``throttle`` and ``brake`` (0..1);
* ``longitudinal = "slips"``: ``steer`` and ``kappa_fr``, ``kappa_fl``, ``kappa_rr``, ``kappa_rl``.

Optional feed-forward targets (zero when absent): ``steer_rate`` (rad/s), ``steer_acc`` (rad/s^2) and,
in slips mode, ``kappa_rate_fr`` ... ``kappa_rate_rl`` (1/s): how fast the driver's references move,
so the actuator's trackers follow them without lag (:mod:`racesim.model.actuator`).

Set ``symbolic = True`` when :meth:`targets` uses only ``casadi`` functions (``ca.if_else``,
``ca.fmin``, interpolants, no Python ``if`` on the inputs): the simulator then compiles the driver
into the step Function and runs many steps per call (hundreds of times real time). Otherwise
``targets`` is called from Python once per step with floats (simple, slower).
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Any, ClassVar

from racesim.core.component import Component


class Driver(Component):
    """A driver: maps what it sees to actuator targets. Subclass and implement :meth:`targets`."""

    kind = "drivers"
    #: "pedals" (steer, throttle, brake) or "slips" (steer, kappa_*)
    longitudinal: ClassVar[str] = "pedals"
    #: True if :meth:`targets` accepts CasADi symbols (compiled into the step).
    symbolic: ClassVar[bool] = False

    def reset(self, model: Any, surface: Any) -> None:
        """Called once before a run with the assembled model and the road surface."""

    @abstractmethod
    def targets(self, t: Any, state: dict[str, Any], outputs: dict[str, Any]) -> dict[str, Any]:
        """Targets by name at time ``t`` (s) for the state (``s, u, v, n, chi, ...``) and the model outputs."""
