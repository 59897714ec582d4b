"""Component registry: entry-point groups, lazy cached discovery, ``module:Class`` paths.

Built-in components register in racesim's own ``pyproject.toml`` under the same groups a
third-party plug-in uses (``racesim.surfaces``, ``racesim.tyres``, ``racesim.aero``,
``racesim.suspensions``, ``racesim.powertrains``, ``racesim.drivers``,
``racesim.ocp_backends``). Discovery runs once per group on first use; a plug-in whose
entry point fails to import gives a warning at discovery and a clear error when a file
names it.

A YAML ``model:`` value is a registry key or a ``package.module:Class`` path. **Naming a
module imports it** (and so runs its top-level code): set ``RACESIM_REGISTRY_ONLY=1`` or
call :func:`set_registry_only` to accept registry keys only, for files from people you do
not fully trust.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import inspect
import os
import re
import warnings
from typing import Any

from racesim.core.errors import ConfigError
from racesim.core.params import close_matches

GROUPS: dict[str, str] = {
    "surfaces": "racesim.surfaces",
    "tyres": "racesim.tyres",
    "aero": "racesim.aero",
    "suspensions": "racesim.suspensions",
    "powertrains": "racesim.powertrains",
    "drivers": "racesim.drivers",
    "ocp_backends": "racesim.ocp_backends",
}

_BASES: dict[str, str] = {
    "surfaces": "racesim.surfaces.base:Surface",
    "tyres": "racesim.tyres.base:Tyre",
    "aero": "racesim.aero.base:Aero",
    "suspensions": "racesim.suspensions.base:Suspension",
    "powertrains": "racesim.powertrains.base:Powertrain",
    "drivers": "racesim.drivers.base:Driver",
    "ocp_backends": "racesim.ocp.backend:OCPBackend",
}

_PATH = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*:[A-Za-z_][A-Za-z0-9_]*$")

_cache: dict[str, dict[str, Any]] = {}
_broken: dict[str, dict[str, str]] = {}
_extra: dict[str, dict[str, type]] = {}
_registry_only: bool | None = None


def set_registry_only(flag: bool) -> None:
    """Accept only registry keys (no ``module:Class`` paths) in files from now on."""
    global _registry_only
    _registry_only = flag


def registry_only() -> bool:
    if _registry_only is not None:
        return _registry_only
    return os.environ.get("RACESIM_REGISTRY_ONLY", "") not in ("", "0", "false", "no")


def base_class(kind: str) -> type:
    module, _, name = _BASES[kind].partition(":")
    return getattr(importlib.import_module(module), name)


def clear_cache() -> None:
    """Forget discovered entry points (tests use this after installing a plug-in)."""
    _cache.clear()
    _broken.clear()


def register(kind: str, key: str, cls: type) -> None:
    """Register a class under ``key`` at run time (for code that cannot use entry points)."""
    if kind not in GROUPS:
        raise ValueError(f"unknown component kind {kind!r}")
    _check_subclass(kind, cls, where=f"register({kind!r}, {key!r})")
    _extra.setdefault(kind, {})[key] = cls


def _entry_points(group: str) -> list[importlib.metadata.EntryPoint]:
    return list(importlib.metadata.entry_points(group=group))


def available(kind: str) -> dict[str, Any]:
    """Key -> entry point (not yet loaded) or class, discovered once and cached."""
    if kind not in _cache:
        found: dict[str, Any] = {}
        for ep in _entry_points(GROUPS[kind]):
            found.setdefault(ep.name, ep)
        _cache[kind] = found
    merged = dict(_cache[kind])
    merged.update(_extra.get(kind, {}))
    return merged


def _check_subclass(kind: str, obj: Any, where: str) -> None:
    base = base_class(kind)
    if not (isinstance(obj, type) and issubclass(obj, base)):
        what = "a class" if isinstance(obj, type) else type(obj).__name__
        raise TypeError(f"{where} is {what} {getattr(obj, '__qualname__', obj)!r}, not a subclass of {base.__name__}")
    if obj is base or inspect.isabstract(obj):
        raise TypeError(f"{where} is the abstract class {obj.__qualname__!r}, not a usable {base.__name__}")


def load_all(kind: str) -> tuple[dict[str, type], dict[str, str]]:
    """Load every registered class of a kind; broken plug-ins are warned about, not raised."""
    good: dict[str, type] = {}
    bad: dict[str, str] = {}
    for key, target in available(kind).items():
        try:
            good[key] = _load_target(kind, key, target)
        except Exception as exc:
            bad[key] = f"{type(exc).__name__}: {exc}"
            warnings.warn(f"racesim plug-in {GROUPS[kind]}:{key} is broken: {exc}", stacklevel=2)
    _broken[kind] = bad
    return good, bad


def _load_target(kind: str, key: str, target: Any) -> type:
    # an entry point (stdlib or the importlib_metadata backport some packages swap in) or a class
    obj = target.load() if not isinstance(target, type) and hasattr(target, "load") else target
    _check_subclass(kind, obj, where=f"entry point {GROUPS[kind]}:{key}")
    return obj


def resolve(kind: str, name: Any, *, file: str | None = None, key: str = "model") -> type:
    """The class a YAML ``model:`` value names: a registry key or ``module:Class``.

    Raises ConfigError naming the file and key for an unknown key (listing the registered
    ones), a path that does not import, or an object that is not a subclass of the kind's
    base class.
    """
    if not isinstance(name, str) or not name:
        raise ConfigError(
            "wrong type", file=file, key=key, expected="a registry key or 'package.module:Class'", found=name
        )
    registered = available(kind)
    if name in registered:
        try:
            return _load_target(kind, name, registered[name])
        except Exception as exc:
            raise ConfigError(
                f"the plug-in registered as '{name}' failed to load ({type(exc).__name__}: {exc})",
                file=file,
                key=key,
            ) from None
    if ":" not in name:
        names = ", ".join(sorted(registered)) or "(none)"
        raise ConfigError(
            f"unknown {kind[:-1] if kind.endswith('s') else kind} model '{name}'"
            + close_matches(name, list(registered)),
            file=file,
            key=key,
            expected=f"one of: {names}, or 'package.module:Class'",
        )
    if registry_only():
        raise ConfigError(
            "module paths are disabled (RACESIM_REGISTRY_ONLY is set)",
            file=file,
            key=key,
            expected="a registry key: " + ", ".join(sorted(registered)),
            found=name,
        )
    if not _PATH.match(name):
        raise ConfigError("malformed path", file=file, key=key, expected="'package.module:Class'", found=name)
    module_name, _, attr = name.partition(":")
    try:
        module = importlib.import_module(module_name)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # SystemExit too: a module whose import runs a program (unittest.__main__)
        raise ConfigError(
            f"cannot import module '{module_name}' ({type(exc).__name__}: {exc})", file=file, key=key
        ) from None
    if not hasattr(module, attr):
        raise ConfigError(f"module '{module_name}' has no attribute '{attr}'", file=file, key=key)
    obj = getattr(module, attr)
    try:
        _check_subclass(kind, obj, where=name)
    except TypeError as exc:
        raise ConfigError(str(exc), file=file, key=key) from None
    return obj


def describe() -> dict[str, dict[str, str]]:
    """Kind -> key -> 'module:Class' (or 'BROKEN: reason') for ``racesim plugins``."""
    out: dict[str, dict[str, str]] = {}
    for kind in GROUPS:
        good, bad = load_all(kind)
        rows = {k: f"{c.__module__}:{c.__qualname__}" for k, c in good.items()}
        rows.update({k: f"BROKEN: {why}" for k, why in bad.items()})
        out[kind] = dict(sorted(rows.items()))
    return out
