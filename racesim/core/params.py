"""Parameter classes: frozen attrs classes whose fields carry units and a description.

A component's parameters are plain data. Each field is declared with :func:`quantity`
(a float with units, bounds and a description) or :func:`vector` (a fixed-length tuple of
floats), so the loader can check values, convert ``_deg`` keys and generate the YAML
reference from the metadata. :func:`from_mapping` builds a parameter object from a YAML
mapping and raises :class:`~racesim.core.errors.ConfigError` naming the file and key path.

Symbolic use: :func:`flatten` lays a parameter object out as a flat list of floats, and
:func:`symbolic_view` gives an object with the same attribute names whose values are
CasADi symbols taken from a vector. Equations written against ``params.name`` work with
either, which is how car data become NLP parameters (one compiled model, any car).
"""

from __future__ import annotations

import difflib
import math
import re
import types
from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeVar

import attrs

from racesim.core.errors import ConfigError

T = TypeVar("T")

_META = "racesim"


def _to_float(value: Any) -> float:
    if isinstance(value, bool):
        raise TypeError("a number, not a boolean")
    return float(value)


def _to_float_tuple(value: Any) -> tuple[float, ...]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence):
        raise TypeError("a list of numbers")
    return tuple(_to_float(v) for v in value)


def quantity(
    units: str,
    description: str,
    *,
    default: float | None = None,
    lower: float | None = None,
    upper: float | None = None,
    lower_open: bool = False,
    upper_open: bool = False,
    angle: bool = False,
) -> Any:
    """A float parameter with units, a description and an allowed range.

    ``angle=True`` marks a value in radians that YAML may also give as ``NAME_deg``.
    ``lower_open``/``upper_open`` make a bound strict (``> lower`` rather than ``>=``).
    """
    meta = {
        _META: {
            "units": units,
            "description": description,
            "lower": lower,
            "upper": upper,
            "lower_open": lower_open,
            "upper_open": upper_open,
            "angle": angle,
            "length": None,
        }
    }
    kwargs: dict[str, Any] = {"converter": _to_float, "metadata": meta}
    if default is not None:
        kwargs["default"] = float(default)
    return attrs.field(**kwargs)


def vector(
    units: str,
    description: str,
    *,
    length: int | None = None,
    default: Sequence[float] | None = None,
) -> Any:
    """A tuple-of-floats parameter (a point, a coefficient list, a table column)."""
    meta = {
        _META: {
            "units": units,
            "description": description,
            "lower": None,
            "upper": None,
            "lower_open": False,
            "upper_open": False,
            "angle": False,
            "length": length,
        }
    }
    kwargs: dict[str, Any] = {"converter": _to_float_tuple, "metadata": meta}
    if default is not None:
        kwargs["default"] = tuple(float(v) for v in default)
    return attrs.field(**kwargs)


def field_info(field: attrs.Attribute) -> dict[str, Any] | None:
    """The racesim metadata of an attrs field (units, description, bounds), if any."""
    return field.metadata.get(_META)


def _check_value(name: str, info: dict[str, Any], value: Any) -> None:
    values = value if isinstance(value, tuple) else (value,)
    if info["length"] is not None and len(values) != info["length"]:
        raise ValueError(f"a list of {info['length']} numbers|{len(values)} numbers")
    for v in values:
        if not math.isfinite(v):
            raise ValueError("a finite number|" + repr(v))
        lo, hi = info["lower"], info["upper"]
        if lo is not None and (v < lo or (info["lower_open"] and v == lo)):
            op = ">" if info["lower_open"] else ">="
            raise ValueError(f"a value {op} {lo} {info['units']}|{v!r}")
        if hi is not None and (v > hi or (info["upper_open"] and v == hi)):
            op = "<" if info["upper_open"] else "<="
            raise ValueError(f"a value {op} {hi} {info['units']}|{v!r}")


def validate(obj: Any) -> None:
    """Check every field of a parameter object against its metadata (raises ValueError)."""
    for f in attrs.fields(type(obj)):
        info = field_info(f)
        if info is not None:
            try:
                _check_value(f.name, info, getattr(obj, f.name))
            except ValueError as exc:
                raise ValueError(f"{f.name}|{exc}") from None


def parameter_names(cls: type) -> list[str]:
    return [f.name for f in attrs.fields(cls)]


def close_matches(word: str, options: Sequence[str]) -> str:
    near = difflib.get_close_matches(word, list(options), n=3, cutoff=0.6)
    return f" (did you mean {', '.join(repr(n) for n in near)}?)" if near else ""


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def from_mapping(
    cls: type[T],
    data: Any,
    *,
    file: str | None = None,
    key: str = "",
    ignore: Sequence[str] = (),
) -> T:
    """Build parameter class ``cls`` from a YAML mapping.

    Rejects unknown keys (listing close matches), missing required keys, wrong types,
    non-finite numbers and out-of-range values, each as a ConfigError naming ``file``
    and the full key path. ``NAME_deg`` keys are converted to radians for angle fields.
    """
    if not isinstance(data, Mapping):
        raise ConfigError("wrong type", file=file, key=key or None, expected="a mapping", found=data)
    fields = {f.name: f for f in attrs.fields(cls)}
    values: dict[str, Any] = {}
    for raw_key, raw_value in data.items():
        if raw_key in ignore:
            continue
        if not isinstance(raw_key, str):
            raise ConfigError("keys must be strings", file=file, key=key or None, found=raw_key)
        name = raw_key
        value = raw_value
        if raw_key.endswith("_deg") and raw_key[:-4] in fields:
            name = raw_key[:-4]
            info = field_info(fields[name])
            if info is None or not info["angle"]:
                raise ConfigError(
                    "this parameter is not an angle",
                    file=file,
                    key=_join(key, raw_key),
                    expected=f"'{name}' in its own units",
                )
            value = _degrees_to_radians(raw_value, file, _join(key, raw_key))
        if name not in fields:
            expected = ", ".join(sorted(fields))
            raise ConfigError(
                "unknown key" + close_matches(name, list(fields)),
                file=file,
                key=_join(key, raw_key),
                expected=f"one of: {expected}",
            )
        if name in values:
            raise ConfigError("given twice (with and without _deg)", file=file, key=_join(key, name))
        values[name] = value
    missing = [n for n, f in fields.items() if n not in values and f.default is attrs.NOTHING]
    if missing:
        raise ConfigError(
            "missing key" + ("s" if len(missing) > 1 else ""),
            file=file,
            key=_join(key, missing[0]),
            expected="all of: " + ", ".join(missing),
        )
    for name, value in values.items():
        f = fields[name]
        if field_info(f) is None:
            continue
        try:
            values[name] = f.converter(value) if f.converter else value
        except (TypeError, ValueError, OverflowError) as exc:
            expected = "a list of numbers" if "list" in str(exc) else "a number"
            raise ConfigError("wrong type", file=file, key=_join(key, name), expected=expected, found=value) from None
        try:
            _check_value(name, field_info(f), values[name])
        except ValueError as exc:
            expected, _, found = str(exc).partition("|")
            raise ConfigError(
                "out of range" if "value" in expected else "bad value",
                file=file,
                key=_join(key, name),
                expected=expected,
                found=found,
                has_found=True,
            ) from None
    try:
        return cls(**values)
    except (TypeError, ValueError) as exc:  # a check across fields (``__attrs_post_init__``)
        named = _field_named(str(exc), list(fields))
        raise ConfigError(str(exc), file=file, key=_join(key, named) if named else key or None) from None


def _field_named(message: str, names: Sequence[str]) -> str | None:
    """The first field that a check's message names (as a whole word), so the error names its key path."""
    words = re.findall(r"[A-Za-z_][A-Za-z0-9_]*", message)
    return next((w for w in words if w in names), None)


def _degrees_to_radians(value: Any, file: str | None, key: str) -> Any:
    try:
        if isinstance(value, (list, tuple)):
            return [math.radians(_to_float(v)) for v in value]
        return math.radians(_to_float(value))
    except (TypeError, ValueError, OverflowError):
        raise ConfigError("wrong type", file=file, key=key, expected="a number", found=value) from None


def to_mapping(obj: Any) -> dict[str, Any]:
    """A parameter object as a plain YAML-ready mapping (SI units, radians)."""
    out: dict[str, Any] = {}
    for f in attrs.fields(type(obj)):
        value = getattr(obj, f.name)
        if attrs.has(type(value)):
            value = to_mapping(value)
        elif isinstance(value, tuple):
            value = [float(v) for v in value]
        out[f.name] = value
    return out


def flatten(obj: Any) -> list[float]:
    """The numeric fields of a parameter object as one flat list, in field order."""
    flat: list[float] = []
    for f in attrs.fields(type(obj)):
        if field_info(f) is None:
            continue
        value = getattr(obj, f.name)
        if isinstance(value, tuple):
            flat.extend(float(v) for v in value)
        else:
            flat.append(float(value))
    return flat


def symbolic_view(obj: Any, vector_sym: Any, offset: int = 0) -> tuple[types.SimpleNamespace, int]:
    """A namespace with ``obj``'s field names whose numeric values are slices of ``vector_sym``.

    Returns the namespace and the next free offset. Non-numeric fields keep their values.
    """
    ns: dict[str, Any] = {}
    i = offset
    for f in attrs.fields(type(obj)):
        value = getattr(obj, f.name)
        if field_info(f) is None:
            ns[f.name] = value
        elif isinstance(value, tuple):
            ns[f.name] = tuple(vector_sym[i + k] for k in range(len(value)))
            i += len(value)
        else:
            ns[f.name] = vector_sym[i]
            i += 1
    return types.SimpleNamespace(**ns), i


def reference_rows(cls: type) -> list[dict[str, Any]]:
    """One row per field (name, units, default, range, description) for generated docs."""
    rows = []
    for f in attrs.fields(cls):
        info = field_info(f)
        if info is None:
            continue
        default = None if f.default is attrs.NOTHING else f.default
        lo, hi = info["lower"], info["upper"]
        rng = ""
        if lo is not None or hi is not None:
            left = "(" if info["lower_open"] else "["
            right = ")" if info["upper_open"] else "]"
            rng = f"{left}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{right}"
        rows.append(
            {
                "name": f.name + (" (or _deg)" if info["angle"] else ""),
                "units": info["units"],
                "default": default,
                "range": rng,
                "description": info["description"],
            }
        )
    return rows


Converter = Callable[[Any], Any]
