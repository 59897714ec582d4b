"""The transcription-independent lap problem: what a model hands to an optimal-control backend.

A :class:`LapProblem` is a distance-domain DAE on a closed lap of length ``length`` (m),
written in implicit form (MODEL_NOTES §4)::

    F(x, x', z, u, q(s), p) = 0        (nx differential rows, then nz algebraic rows)
    g_lower <= g(x, z, u, q(s), p) <= g_upper
    J = ∮ L(x, z, u, q(s), p) ds

with ``x`` states, ``x' = dx/ds``, ``z`` algebraic variables (the tyre normal loads), ``u``
controls, ``q(s)`` the local track data at ``s`` (numeric per node, from ``local_data``) and
``p`` the car's parameter vector (NLP parameters, so one built NLP serves any car data).
Every state is periodic except those listed in ``non_periodic`` (the time state), which
start at ``initial`` values instead.
"""

from __future__ import annotations

from collections.abc import Callable

import attrs
import casadi as ca
import numpy as np

from racesim.core.variables import VariableSet


@attrs.frozen
class LapProblem:
    """Inputs of an optimal-control backend (all scaling information included)."""

    states: VariableSet
    controls: VariableSet
    algebraics: VariableSet
    #: (x, dx_ds, z, u, q, p) -> residual, nx + nz rows
    dae: ca.Function
    #: (x, z, u, q, p) -> g
    path: ca.Function
    path_names: tuple[str, ...]
    path_lower: np.ndarray
    path_upper: np.ndarray
    path_nominal: np.ndarray
    #: (x, z, u, q, p) -> cost integrand L (per metre)
    cost: ca.Function
    #: s grid (m, 1-D numpy) -> local track data, shape (nq, len(s))
    local_data: Callable[[np.ndarray], np.ndarray]
    length: float
    parameters: np.ndarray
    #: scale of each residual row (differential rows: nominal of x / reference length)
    residual_nominal: np.ndarray
    non_periodic: dict[str, float] = attrs.field(factory=dict)
    #: (x, z, u, q, p) -> named outputs (for solution files and plots)
    outputs: ca.Function | None = None
    output_names: tuple[str, ...] = ()
    #: scale of the cost J (the NLP minimises J / cost_nominal; e.g. a reference lap time)
    cost_nominal: float = 1.0
    #: ``(x, y)`` pairs whose residual row is ``dx/dt = y`` (``y`` a state or a control), in the order a
    #: guess can fill them (``y`` of one pair may be the ``x`` of a later one)
    rate_chains: tuple[tuple[str, str], ...] = ()
    #: the time state ``t`` (s), ``dt/ds = 1 / s_dot``: with it, a cold guess gives each chain's ``y`` the
    #: collocated time derivative of its ``x`` (:func:`racesim.ocp.guess.guess_on_mesh`)
    time_state: str | None = None

    @property
    def nx(self) -> int:
        return len(self.states)

    @property
    def nu(self) -> int:
        return len(self.controls)

    @property
    def nz(self) -> int:
        return len(self.algebraics)
