"""Shared helpers for the file loaders: schema versions, component entries, file references."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from racesim.core import registry
from racesim.core.component import Component
from racesim.core.errors import ConfigError
from racesim.io import yamlio

SCHEMA_VERSION = 1


def check_schema(data: Any, file: str | None, kind: str) -> dict[str, Any]:
    """The top-level mapping of a ``kind`` file, with a supported ``schema_version``."""
    if not isinstance(data, Mapping):
        raise ConfigError(
            f"a {kind} file must be a mapping",
            file=file,
            expected="a mapping at the top level",
            found=f"a {type(data).__name__}",  # never the content: the file may not be the project's at all
            has_found=True,
        )
    if "schema_version" not in data:
        raise ConfigError("missing key", file=file, key="schema_version", expected=f"schema_version: {SCHEMA_VERSION}")
    version = data["schema_version"]
    if version != SCHEMA_VERSION or isinstance(version, bool):
        raise ConfigError(
            "unsupported schema version", file=file, key="schema_version", expected=str(SCHEMA_VERSION), found=version
        )
    return dict(data)


def check_keys(data: Mapping[str, Any], allowed: dict[str, bool], file: str | None, prefix: str = "") -> None:
    """Reject unknown keys (with close matches) and missing required ones (``allowed[key]`` is True)."""
    from racesim.core.params import close_matches

    for k in data:
        if k not in allowed:
            raise ConfigError(
                "unknown key" + close_matches(str(k), list(allowed)),
                file=file,
                key=f"{prefix}{k}",
                expected="one of: " + ", ".join(sorted(allowed)),
            )
    for k, required in allowed.items():
        if required and k not in data:
            raise ConfigError("missing key", file=file, key=f"{prefix}{k}")


def resolve_reference(value: str, file: str | None, key: str) -> Path:
    """A path named in a file, relative to that file's folder."""
    if not isinstance(value, str) or not value:
        raise ConfigError("wrong type", file=file, key=key, expected="a file path", found=value, has_found=True)
    base = Path(file).parent if file else Path.cwd()
    try:
        path = (base / value).resolve()
        found = path.is_file()
    except (ValueError, OSError):  # a NUL byte, a name too long for the file system, ...
        found = False
    except RuntimeError:  # a symbolic-link loop (pathlib's resolve before Python 3.13)
        raise ConfigError("symbolic link loop", file=file, key=key, expected="an existing file", found=value) from None
    if not found:
        raise ConfigError("referenced file not found", file=file, key=key, expected="an existing file", found=value)
    return path


def load_component(kind: str, value: Any, *, file: str | None, key: str) -> Component:
    """A component from its YAML entry: an inline mapping with ``model:`` or a file path."""
    entry_file = file
    if isinstance(value, str):
        path = resolve_reference(value, file, key)
        value = yamlio.load(path)
        entry_file = str(path)
        if isinstance(value, Mapping) and "schema_version" in value:
            value = check_schema(value, entry_file, kind)
            value.pop("schema_version")
        key_prefix = ""
    else:
        key_prefix = key
    if not isinstance(value, Mapping):
        raise ConfigError(
            "wrong type",
            file=entry_file,
            key=key_prefix or None,
            expected="a mapping with 'model:' or a file path",
            found=value,
        )
    if "model" not in value:
        raise ConfigError(
            "missing key",
            file=entry_file,
            key=f"{key_prefix}.model" if key_prefix else "model",
            expected="a registry key or 'package.module:Class'",
        )
    model_key = f"{key_prefix}.model" if key_prefix else "model"
    cls = registry.resolve(kind, value["model"], file=entry_file, key=model_key)
    try:
        return cls.from_mapping(value, file=entry_file, key=key_prefix)
    except ConfigError:
        raise
    except (TypeError, ValueError, KeyError) as exc:
        raise ConfigError(f"invalid parameters ({exc})", file=entry_file, key=key_prefix or None) from None
