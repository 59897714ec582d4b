"""The root of every plug-in component.

A component is a parameter object (a frozen attrs class, see :mod:`racesim.core.params`) plus
equations written as methods. Equations use only ``casadi`` functions so that they accept
floats, ``SX`` or ``MX`` alike: never numpy ufuncs or a Python ``if`` on a symbol.

Each component kind (``Surface``, ``Tyre``, ``Aero``, ``Suspension``, ``Powertrain``,
``Driver``) has a base class in its subpackage's ``base.py``; implementations subclass it,
set ``Params`` to their parameter class and register under the kind's entry-point group.
"""

from __future__ import annotations

import copy
from typing import Any, ClassVar

import attrs

from racesim.core import params as _params
from racesim.core.variables import Variable


class Component:
    """Base of all components: ``Params`` class, ``params`` instance, declared variables."""

    #: Entry-point group suffix of the component kind ("tyres", "aero", ...).
    kind: ClassVar[str] = ""
    #: The attrs parameter class of this implementation.
    Params: ClassVar[type] = type(None)
    #: Registry key the built-in registers under (informational).
    key: ClassVar[str] = ""

    def __init__(self, params: Any = None) -> None:
        if params is None:
            params = self.Params()
        if attrs.has(type(self.Params)) or attrs.has(self.Params):
            if not isinstance(params, self.Params):
                raise TypeError(f"{type(self).__name__} needs {self.Params.__name__}, got {type(params).__name__}")
            _params.validate(params)
        self.params = params

    @classmethod
    def from_mapping(
        cls, data: Any, *, file: str | None = None, key: str = "", ignore: tuple[str, ...] = ("model",)
    ) -> Component:
        """Build the component from its YAML mapping (the ``model`` key is ignored)."""
        return cls(_params.from_mapping(cls.Params, data, file=file, key=key, ignore=ignore))

    def to_mapping(self) -> dict[str, Any]:
        return {
            "model": self.key or f"{type(self).__module__}:{type(self).__qualname__}",
            **_params.to_mapping(self.params),
        }

    # --- variables a component adds to the assembled model -------------------------
    def states(self) -> list[Variable]:
        return []

    def controls(self) -> list[Variable]:
        return []

    def algebraics(self) -> list[Variable]:
        return []

    # --- symbolic parameters ------------------------------------------------------
    def parameter_vector(self) -> list[float]:
        """This component's numeric parameters as a flat list (see :func:`symbolic`)."""
        return _params.flatten(self.params)

    def replaced(self, name: str, value: Any, *, file: str | None = None, key: str | None = None) -> Component:
        """The same component with parameter ``name`` set to ``value``, checked as the loader checks a file's
        value (a ConfigError at ``key``); built as a loaded component is, ``type(self)(params)``."""
        return type(self)(_params.replaced(self.params, name, value, file=file, key=key))

    def symbolic(self, vector_sym: Any, offset: int = 0) -> tuple[Component, int]:
        """A copy whose ``params`` are CasADi symbols sliced from ``vector_sym``.

        Returns the copy and the next free offset. Equations evaluated on the copy become
        functions of the parameter vector, so one compiled model serves every car; the copy's
        ``params`` is of the component's own ``Params`` class (derived properties kept).
        """
        view, end = _params.symbolic_view(self.params, vector_sym, offset)
        twin = copy.copy(self)
        twin.params = view
        return twin, end

    def __eq__(self, other: object) -> bool:
        return type(self) is type(other) and self.params == other.params  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash((type(self), self.params))

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.params!r})"


@attrs.frozen
class PathConstraint:
    """A path constraint a component adds to the lap problem: ``lower <= expr <= upper``; ``nominal``
    scales it to order one in the NLP (used by powertrains, aero maps and plug-ins alike)."""

    name: str
    expr: Any
    lower: float
    upper: float
    nominal: float = 1.0
