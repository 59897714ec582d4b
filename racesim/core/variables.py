"""Declared model variables: states, controls, algebraic variables and outputs.

Components declare the variables they add with :class:`Variable` (name, units, nominal
scale, bounds, description). :class:`VariableSet` lays declared variables out in one vector
and hands out slices by name, so nobody writes index offsets by hand.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence
from typing import Any

import attrs
import numpy as np


@attrs.frozen
class Variable:
    """One scalar model variable.

    ``nominal`` is the scale used to bring the variable to order one in the NLP;
    ``lower``/``upper`` are hard physical bounds (use +-inf for none).
    """

    name: str
    units: str
    description: str
    nominal: float = 1.0
    lower: float = -math.inf
    upper: float = math.inf
    kind: str = "state"


@attrs.define
class VariableSet:
    """An ordered set of variables with name-based access into flat vectors."""

    variables: list[Variable] = attrs.field(factory=list)

    def add(self, *items: Variable) -> VariableSet:
        for item in items:
            if item.name in self.index:
                raise ValueError(f"variable '{item.name}' declared twice")
            self.variables.append(item)
        return self

    def extend(self, items: Iterable[Variable]) -> VariableSet:
        return self.add(*items)

    @property
    def index(self) -> dict[str, int]:
        return {v.name: i for i, v in enumerate(self.variables)}

    @property
    def names(self) -> list[str]:
        return [v.name for v in self.variables]

    def __len__(self) -> int:
        return len(self.variables)

    def __iter__(self) -> Iterator[Variable]:
        return iter(self.variables)

    def __getitem__(self, name: str) -> Variable:
        return self.variables[self.index[name]]

    def nominal(self) -> np.ndarray:
        return np.array([v.nominal for v in self.variables], dtype=float)

    def lower(self) -> np.ndarray:
        return np.array([v.lower for v in self.variables], dtype=float)

    def upper(self) -> np.ndarray:
        return np.array([v.upper for v in self.variables], dtype=float)

    def unpack(self, vec: Any) -> dict[str, Any]:
        """Name -> entry of ``vec`` (a CasADi column or a 1-D array)."""
        return {v.name: vec[i] for i, v in enumerate(self.variables)}

    def pack(self, values: dict[str, Any], *, default: float | None = None) -> list[Any]:
        """A list in layout order from a name -> value mapping."""
        out = []
        for v in self.variables:
            if v.name in values:
                out.append(values[v.name])
            elif default is not None:
                out.append(default)
            else:
                raise KeyError(f"no value for variable '{v.name}'")
        return out

    def select(self, names: Sequence[str]) -> list[int]:
        idx = self.index
        return [idx[n] for n in names]
