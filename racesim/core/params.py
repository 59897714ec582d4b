"""Parameter classes: frozen attrs classes whose fields carry units and a description.

A component's parameters are plain data. Each field is declared with :func:`quantity`
(a float with units, bounds and a description) or :func:`vector` (a fixed-length tuple of
floats), so the loader can check values, convert ``_deg`` keys and generate the YAML
reference from the metadata. :func:`from_mapping` builds a parameter object from a YAML
mapping and raises :class:`~racesim.core.errors.ConfigError` naming the file and key path.

Symbolic use: :func:`flatten` lays a parameter object out as a flat list of floats
(:func:`parameter_entries` names each place: a :class:`ParameterLayout`), and
:func:`symbolic_view` gives a copy of the same class whose values are CasADi symbols taken
from a vector, derived properties included. Equations written against ``params.name`` work
with either, which is how car data become NLP parameters (one compiled model, any car).
:func:`replaced` changes one field with the loader's checks.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeVar

import attrs
import numpy as np

from racesim.core.errors import ConfigError

T = TypeVar("T")

#: attrs metadata key of every declared field (numbers here, the other kinds in racesim.core.fields)
META_KEY = "racesim"
_META = META_KEY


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
    auto: bool = False,
) -> Any:
    """A float parameter with units, a description and an allowed range.

    ``angle=True`` marks a value in radians that YAML may also give as ``NAME_deg``.
    ``lower_open``/``upper_open`` make a bound strict (``> lower`` rather than ``>=``).
    ``auto=True``: the default is ``None``, written ``auto`` in a file (derived when the work starts).
    """
    meta = {
        _META: {
            "kind": "number",
            "auto": auto,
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
    if auto:
        kwargs.update(default=None, converter=attrs.converters.optional(_to_float))
    elif default is not None:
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
            "kind": "vector",
            "auto": False,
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
    """The racesim metadata of a numeric field (units, description, bounds), if it is one: a
    :func:`quantity` or a :func:`vector`, the fields a car's parameter vector is made of."""
    info = field.metadata.get(_META)
    return info if info is not None and info.get("kind", "number") in ("number", "vector") else None


def declared_info(field: attrs.Attribute) -> dict[str, Any] | None:
    """The racesim metadata of any declared field: numeric, or a kind of :mod:`racesim.core.fields`."""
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
        if info is not None and not (info.get("auto") and getattr(obj, f.name) is None):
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
        values[name] = _field_value(fields[name], value, file, _join(key, name))
    try:
        return cls(**values)
    except (TypeError, ValueError) as exc:  # a check across fields (``__attrs_post_init__``)
        named = _field_named(str(exc), list(fields))
        raise ConfigError(str(exc), file=file, key=_join(key, named) if named else key or None) from None


def _field_value(f: attrs.Attribute, value: Any, file: str | None, key: str) -> Any:
    """The value field ``f`` holds for the file value ``value``, checked against its declaration
    (a ConfigError at ``key`` when refused)."""
    declared = declared_info(f)
    if declared is not None and declared.get("auto") and value in ("auto", None):
        return None  # derived when the work starts
    if declared is not None and "parse" in declared:
        return _parsed(declared["parse"], value, file, key)
    info = field_info(f)
    if info is None:
        return value
    try:
        converted = f.converter(value) if f.converter else value
    except (TypeError, ValueError, OverflowError) as exc:
        expected = "a list of numbers" if "list" in str(exc) else "a number"
        raise ConfigError("wrong type", file=file, key=key, expected=expected, found=value) from None
    try:
        _check_value(f.name, info, converted)
    except ValueError as exc:
        expected, _, found = str(exc).partition("|")
        raise ConfigError(
            "out of range" if "value" in expected else "bad value",
            file=file,
            key=key,
            expected=expected,
            found=found,
            has_found=True,
        ) from None
    return converted


def check_declared(obj: Any, *, file: str | None = None) -> None:
    """Check every declared field of ``obj`` as :func:`from_mapping` checks a file's value (for an object built
    in code, e.g. from command-line flags): a ConfigError naming the field. ``auto`` fields left ``None`` pass."""
    for f in attrs.fields(type(obj)):
        info = declared_info(f)
        value = getattr(obj, f.name)
        if info is not None and not (info.get("auto") and value is None):
            _field_value(f, value, file, f.name)


def replaced(obj: T, name: str, value: Any, *, file: str | None = None, key: str | None = None) -> T:
    """A copy of parameter object ``obj`` with field ``name`` set to ``value``, checked as
    :func:`from_mapping` checks a file's value (a ConfigError at ``key``, default ``name``)."""
    key = key or name
    fields = attrs.fields_dict(type(obj))
    if name not in fields:
        raise ConfigError("no such parameter path" + close_matches(name, list(fields)), file=file, key=key)
    new = _field_value(fields[name], value, file, key)
    try:
        return attrs.evolve(obj, **{name: new})
    except (TypeError, ValueError) as exc:  # a check across fields (``__attrs_post_init__``)
        raise ConfigError(str(exc), file=file, key=key) from None


def _parsed(parse: Callable[[Any], Any], value: Any, file: str | None, key: str) -> Any:
    """``parse(value)`` of a field of racesim.core.fields; its refusal as a ConfigError at ``key``."""
    from racesim.core.fields import FieldError

    try:
        return parse(value)
    except ConfigError as exc:  # a parser that loads a nested mapping names keys inside the value
        raise exc.at(file, key) from None
    except FieldError as exc:
        path = ".".join((key, *exc.inner))
        found = value
        for part in exc.inner:
            found = found.get(part) if isinstance(found, Mapping) else found
        shown = exc.message != "unknown key"
        raise ConfigError(exc.message, file=file, key=path, expected=exc.expected, found=found if shown else None,
                          has_found=shown) from None  # fmt: skip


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


def symbolic_view(obj: T, vector_sym: Any, offset: int = 0) -> tuple[T, int]:
    """A copy of ``obj``, of its own class, whose numeric fields are entries of ``vector_sym`` from ``offset`` on.

    Returns the copy and the next free offset. The copy keeps the class's methods and derived
    properties (``chassis.setup_mass`` of symbols is a symbol); converters, validators and
    ``__attrs_post_init__`` are not run on symbols. Non-numeric fields keep their values.
    """
    cls = type(obj)
    twin = object.__new__(cls)
    i = offset
    for f in attrs.fields(cls):
        value = getattr(obj, f.name)
        if field_info(f) is not None:
            if isinstance(value, tuple):
                value = tuple(vector_sym[i + k] for k in range(len(value)))
                i += len(value)
            else:
                value = vector_sym[i]
                i += 1
        object.__setattr__(twin, f.name, value)
    return twin, i


@attrs.frozen
class ParameterEntry:
    """One declared numeric field in a parameter vector: its dotted path, units, description, place and values."""

    name: str
    units: str
    description: str
    offset: int
    values: tuple[float, ...]
    #: a vector field (a tuple of numbers), even of one entry
    vector: bool = False

    @property
    def size(self) -> int:
        return len(self.values)

    @property
    def index(self) -> slice:
        return slice(self.offset, self.offset + self.size)


def parameter_entries(obj: Any, prefix: str, offset: int = 0) -> list[ParameterEntry]:
    """The numeric fields of parameter object ``obj`` as entries named ``prefix.field``, laid out from
    ``offset`` in field order (the order of :func:`flatten` and :func:`symbolic_view`)."""
    out = []
    for f in attrs.fields(type(obj)):
        info = field_info(f)
        if info is None:
            continue
        value = getattr(obj, f.name)
        values = tuple(float(v) for v in value) if isinstance(value, tuple) else (float(value),)
        entry = ParameterEntry(_join(prefix, f.name), info["units"], info["description"], offset, values,
                               vector=isinstance(value, tuple))  # fmt: skip
        out.append(entry)
        offset += len(values)
    return out


@attrs.frozen
class ParameterLayout:
    """A model's parameter vector by name: entries in order, each a dotted path (``suspension.k_rl``,
    ``tyres.fr.mu_x1``, ``aero.cd_x`` for a 35-entry vector) with units and values."""

    entries: tuple[ParameterEntry, ...]

    @property
    def size(self) -> int:
        return self.entries[-1].offset + self.entries[-1].size if self.entries else 0

    def __len__(self) -> int:
        return self.size

    @property
    def values(self) -> np.ndarray:
        """The parameter vector, shape (size,)."""
        return np.array([v for e in self.entries for v in e.values], dtype=float)

    @property
    def names(self) -> list[str]:
        """One name per vector entry: the path, with ``[k]`` for the entries of a vector field."""
        return [f"{e.name}[{k}]" if e.vector else e.name for e in self.entries for k in range(e.size)]

    def __contains__(self, name: object) -> bool:
        return any(e.name == name for e in self.entries)

    def entry(self, name: str) -> ParameterEntry:
        for e in self.entries:
            if e.name == name:
                return e
        raise KeyError(f"no parameter '{name}'" + close_matches(name, [e.name for e in self.entries]))

    def index(self, name: str) -> slice:
        """The slice of the vector that holds parameter ``name``."""
        return self.entry(name).index


def reference_rows(cls: type) -> list[dict[str, Any]]:
    """One row per declared field (name, type, units, default, range, description) for generated docs.

    ``default`` is the value as a file writes it (``auto`` for a derived one, ``{}`` for an empty
    mapping, None when the key is required); ``range`` is the interval of a number or the valid values
    of another kind.
    """
    rows = []
    for f in attrs.fields(cls):
        info = declared_info(f)
        if info is None:
            continue
        kind = info.get("kind", "number")
        if isinstance(f.default, attrs.Factory):  # type: ignore[arg-type]
            default: Any = "{}"
        elif f.default is attrs.NOTHING:
            default = None
        elif f.default is None and info.get("auto"):
            default = "auto"
        else:
            default = list(f.default) if isinstance(f.default, tuple) else f.default
        if "lower" in info:  # a quantity or a vector
            lo, hi = info["lower"], info["upper"]
            rng = ""
            if lo is not None or hi is not None:
                left = "(" if info["lower_open"] else "["
                right = ")" if info["upper_open"] else "]"
                rng = f"{left}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{right}"
            if info.get("auto"):
                rng = "`auto`, or " + (rng or "any")
            if kind == "vector":
                kind = f"list of {info['length']}" if info["length"] is not None else "list"
        else:
            rng = info["valid"]
        rows.append(
            {
                "name": f.name + (" (or _deg)" if info.get("angle") else ""),
                "type": kind,
                "units": info["units"],
                "default": default,
                "required": f.default is attrs.NOTHING,
                "range": rng,
                "description": info["description"],
                "angle": bool(info.get("angle")),
            }
        )
    return rows


Converter = Callable[[Any], Any]
