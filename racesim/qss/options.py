"""Options of the ``qss:`` scenario section: the settings of ``racesim qss`` (its command line overrides them)."""

from __future__ import annotations

from typing import Any

import attrs

from racesim.core import params as _params
from racesim.core.errors import ConfigError
from racesim.core.params import quantity


@attrs.frozen
class QSSOptions:
    """Quasi-steady lap options (``qss:`` section; ``racesim qss --step`` overrides ``step``)."""

    step: float = quantity("m", "station spacing of the quasi-steady lap", default=10.0, lower=0.5, upper=1000.0)


def load_qss(data: Any, file: str | None = None, key: str = "qss") -> QSSOptions:
    """Validate a ``qss:`` mapping (ConfigError naming the key path: unknown keys, NaN and out-of-range values)."""
    if data is None:
        return QSSOptions()
    if not isinstance(data, dict):
        raise ConfigError("wrong type", file=file, key=key, expected="a mapping", found=data)
    return _params.from_mapping(QSSOptions, data, file=file, key=key)
