"""Declared option fields that are not plain numbers: whole counts, choices, flags, lists of choices,
text, mappings, and fields with a parser of their own.

Each declarator returns an attrs field whose metadata (under the same key as
:func:`racesim.core.params.quantity`) carries the description, the valid values as text, the type
shown in the generated reference, and a ``parse`` function. :func:`racesim.core.params.from_mapping`
calls ``parse`` on the YAML value, so every section of every file is validated by the one loader,
and :mod:`racesim.docgen` documents every key from these declarations alone.

A field declared with ``auto=True`` has the default ``None``, which a file writes as ``auto`` (the
value is derived when the work starts, e.g. from the track).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import attrs

from racesim.core.params import META_KEY


class FieldError(ValueError):
    """A value a field refuses: ``message`` (``wrong type``, ``bad value``, ``out of range``) and what was expected."""

    def __init__(self, message: str, expected: str) -> None:
        super().__init__(f"{message}: expected {expected}")
        self.message = message
        self.expected = expected
        #: key path inside the field's value (a mapping entry), outermost first
        self.inner: tuple[str, ...] = ()

    def at(self, name: str) -> FieldError:
        """The same refusal for the entry ``name`` inside the field's value (its key path grows by ``.name``)."""
        self.inner = (name, *self.inner)
        return self


def finite(value: Any) -> bool:
    """``math.isfinite`` that answers False, not OverflowError, for an int too large for a float."""
    try:
        return math.isfinite(value)
    except (OverflowError, TypeError):
        return False


def is_number(value: Any) -> bool:
    """A YAML number (an int or a float, not a boolean)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _metadata(kind: str, description: str, parse: Callable[[Any], Any], valid: str, *, units: str = "-",
              auto: bool = False) -> dict[str, Any]:  # fmt: skip
    return {
        META_KEY: {
            "kind": kind,
            "units": units,
            "description": description,
            "valid": valid,
            "parse": parse,
            "auto": auto,
        }
    }


def _field(default: Any, metadata: dict[str, Any], converter: Callable[[Any], Any] | None = None,
           validator: Any = None) -> Any:  # fmt: skip
    kwargs: dict[str, Any] = {"metadata": metadata}
    if converter is not None:
        kwargs["converter"] = converter
    if validator is not None:
        kwargs["validator"] = validator
    if isinstance(default, attrs.Factory):  # type: ignore[arg-type]
        kwargs["factory"] = default.factory
    elif default is not attrs.NOTHING:
        kwargs["default"] = default
    return attrs.field(**kwargs)


def _span(lower: float | None, upper: float | None) -> str:
    if lower is not None and upper is not None:
        return f"from {lower} to {upper}"
    if lower is not None:
        return f">= {lower}"
    if upper is not None:
        return f"<= {upper}"
    return ""


def integer(
    units: str,
    description: str,
    *,
    default: Any = attrs.NOTHING,
    lower: int | None = None,
    upper: int | None = None,
    auto: bool = False,
) -> Any:
    """A whole number (a fraction is refused, not truncated) in ``[lower, upper]``; ``default=None``: optional
    (None when not given), no default: required."""
    span = _span(lower, upper)
    expected = "a whole number" + (f" {span}" if span else "")

    def parse(value: Any) -> int:
        if not is_number(value):
            raise FieldError("wrong type", expected)
        if not finite(value) or value != int(value):
            raise FieldError("bad value", expected)
        if (lower is not None and value < lower) or (upper is not None and value > upper):
            raise FieldError("out of range", expected)
        return int(value)

    valid = ("`auto`, or " if auto else "") + (span or "any")
    convert = attrs.converters.optional(int) if auto or default is None else int
    if isinstance(default, (int, float)) and not isinstance(default, bool):
        default = int(default)
    return _field(None if auto else default, _metadata("integer", description, parse, valid, units=units, auto=auto),
                  convert)  # fmt: skip


def choice(description: str, options: Sequence[str], *, default: Any = attrs.NOTHING) -> Any:
    """One of ``options`` (text); ``default=None``: optional (None when not given), no default: required."""
    options = tuple(options)
    expected = " or ".join(options)

    def parse(value: Any) -> str:
        if value not in options:
            raise FieldError("bad value", expected)
        return value

    valid = ", ".join(f"`{o}`" for o in options)
    check = attrs.validators.in_(options)
    return _field(default, _metadata("choice", description, parse, valid),
                  validator=attrs.validators.optional(check) if default is None else check)  # fmt: skip


def flag(description: str, *, default: bool | None = None, auto: bool = False) -> Any:
    """``true`` or ``false`` (``auto`` too when ``auto=True``)."""

    def parse(value: Any) -> bool:
        if not isinstance(value, bool):
            raise FieldError("wrong type", "true or false")
        return value

    valid = "`auto`, true or false" if auto else "true or false"
    return _field(None if auto else default, _metadata("true/false", description, parse, valid, auto=auto))


def names(description: str, options: Sequence[str], *, default: Sequence[str] = ()) -> Any:
    """A list of names, each one of ``options``; held as a tuple."""
    options = tuple(options)
    expected = "a list of: " + ", ".join(options)

    def parse(value: Any) -> tuple[str, ...]:
        if not isinstance(value, list) or any(v not in options for v in value):
            raise FieldError("bad value", expected)
        return tuple(value)

    valid = "a list of " + ", ".join(f"`{o}`" for o in options)
    return _field(tuple(default), _metadata("list", description, parse, valid), tuple)


def text(description: str, *, default: Any = attrs.NOTHING, valid: str = "text") -> Any:
    """A string; ``default=None``: optional (None when not given), no default: required."""

    def parse(value: Any) -> str:
        if not isinstance(value, str):
            raise FieldError("wrong type", valid)
        return value

    return _field(default, _metadata("text", description, parse, valid))


def table(
    description: str,
    *,
    keys: Sequence[str] | None = None,
    value: Callable[[Any], Any] | None = None,
    valid: str = "name: value",
) -> Any:
    """A mapping of names (strings; only ``keys`` when given) to values checked by ``value`` (raising
    :class:`FieldError`). Its key path in an error is the entry's (``solver.ipopt.tol``)."""

    def parse(data: Any) -> dict[str, Any]:
        if not isinstance(data, Mapping) or not all(isinstance(k, str) for k in data):
            raise FieldError("wrong type", "a mapping of names to values")
        out = {}
        for name, item in data.items():
            if keys is not None and name not in keys:
                raise FieldError("unknown key", ", ".join(keys)).at(name)
            try:
                out[name] = value(item) if value is not None else item
            except FieldError as exc:
                raise exc.at(name) from None
        return out

    return _field(attrs.Factory(dict), _metadata("mapping", description, parse, valid))


def custom(
    description: str,
    parse: Callable[[Any], Any],
    *,
    kind: str,
    valid: str,
    default: Any = attrs.NOTHING,
    auto: bool = False,
    converter: Callable[[Any], Any] | None = None,
) -> Any:
    """A field with its own ``parse`` (raising :class:`FieldError`); ``kind`` and ``valid`` are what the reference shows."""
    return _field(None if auto else default, _metadata(kind, description, parse, valid, auto=auto), converter)


def number_at_least(lower: float) -> Callable[[Any], float]:
    """A value check for :func:`table`: a finite number >= ``lower``."""

    def check(value: Any) -> float:
        if not is_number(value) or not finite(value) or value < lower:
            raise FieldError("bad value", f"a finite number >= {lower:g}")
        return value

    return check


def scalar(value: Any) -> Any:
    """A value check for :func:`table`: a finite number or a string (a solver option's value)."""
    if isinstance(value, str) or (is_number(value) and finite(value)):
        return value
    raise FieldError("bad value", "a finite number or a string")
