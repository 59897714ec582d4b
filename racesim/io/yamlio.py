"""Safe YAML reading and writing (files are written atomically: :mod:`racesim.io.atomic`).

Only PyYAML's safe loader is used (no Python tags, nothing executes). Two limits guard
against hostile documents: files larger than :data:`MAX_BYTES` are refused before parsing,
and a document whose alias-expanded size exceeds :data:`MAX_NODES` nodes (an "alias bomb",
a billion-laughs document) is refused after composing and before constructing, so it
cannot exhaust memory. Both give a ConfigError naming the file.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from racesim.core.errors import ConfigError
from racesim.io.atomic import atomic_write_text
from racesim.io.textfile import read_text_limited, size_text

#: Largest YAML file accepted, bytes: 30 times the largest real track file (a fitted 7 km Spa, 0.12 MB).
#: Parsing time and memory grow with the size: at 20 MiB a 4 MB file took 27 s and 744 MB with
#: PyYAML's pure-Python parser; with libyaml's (used when PyYAML has it) a 2.9 MB one takes a few seconds.
MAX_BYTES = 4 * 1024 * 1024
#: Largest alias-expanded node count accepted.
MAX_NODES = 2_000_000


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """Safe loader (libyaml's parser when PyYAML has it, about 6x faster) that reads 1e5 as a float and
    refuses duplicate keys, base-60 numbers and digit separators."""


# YAML 1.1 reads '1e5' (no dot) as a string; accept it as a float.
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    __import__("re").compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+][0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        __import__("re").X,
    ),
    list("-+0123456789."),
)


def _no_duplicate_keys(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    """A mapping whose keys are unique: a key written twice (the last would silently win) is an error."""
    seen: dict[Any, yaml.Node] = {}
    for key_node, _ in node.value:  # the keys as written: a merged-in key (``<<: *base``) may be overridden
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=True)
        try:
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    f"while reading the mapping that starts at line {node.start_mark.line + 1}",
                    node.start_mark,
                    f"key '{key}' appears twice (lines {seen[key].start_mark.line + 1} and "
                    f"{key_node.start_mark.line + 1}): one of them would be silently ignored",
                    key_node.start_mark,
                )
        except TypeError:  # an unhashable key: the base constructor reports it
            break
        seen[key] = key_node
    return yaml.constructor.SafeConstructor.construct_mapping(loader, node, deep=deep)


def _no_base_60(kind: str) -> Callable[[yaml.SafeLoader, yaml.ScalarNode], Any]:
    """The YAML 1.1 ``int`` or ``float`` constructor, refusing base-60 numbers (``190:20:30`` reads as
    685230) and digit separators (``1_000``): in a car or track file they are typing errors."""
    base = getattr(yaml.constructor.SafeConstructor, f"construct_yaml_{kind}")

    def construct(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> Any:
        text = str(node.value)
        for mark, what in ((":", "a YAML 1.1 base-60 (sexagesimal) number"), ("_", "a number with '_' separators")):
            if mark in text:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"{text!r} is {what}: write the plain number, or quote it if it is text",
                    node.start_mark,
                )
        return base(loader, node)

    return construct


_Loader.add_constructor("tag:yaml.org,2002:map", _no_duplicate_keys)
_Loader.add_constructor("tag:yaml.org,2002:int", _no_base_60("int"))
_Loader.add_constructor("tag:yaml.org,2002:float", _no_base_60("float"))


def _expanded_size(node: yaml.Node, memo: dict[int, int], limit: int) -> int:
    key = id(node)
    if key in memo:
        return memo[key]
    memo[key] = 1  # guards against recursive structures
    size = 1
    if isinstance(node, yaml.SequenceNode):
        for child in node.value:
            size += _expanded_size(child, memo, limit)
            if size > limit:
                break
    elif isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            size += _expanded_size(k, memo, limit) + _expanded_size(v, memo, limit)
            if size > limit:
                break
    memo[key] = size
    return size


def loads(text: str, *, file: str | Path | None = None) -> Any:
    """Parse one YAML document safely (limits as in the module docstring)."""
    if len(text.encode("utf-8", errors="replace")) > MAX_BYTES:
        raise ConfigError(f"file larger than the {size_text(MAX_BYTES)} limit", file=file)
    try:
        loader = _Loader(text)
        try:
            node = loader.get_single_node()
            if node is None:
                return None
            size = _expanded_size(node, {}, MAX_NODES)
            if size > MAX_NODES:
                raise ConfigError(f"document expands to more than {MAX_NODES} nodes (alias bomb?)", file=file)
            data = loader.construct_document(node)
        finally:
            loader.dispose()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"not valid YAML{where}: {problem}", file=file) from None
    except RecursionError:
        raise ConfigError("document nests too deeply", file=file) from None
    return data


def load(path: str | Path) -> Any:
    """Read and safely parse a YAML file; missing or unreadable files are ConfigErrors."""
    p = Path(path)
    text = read_text_limited(p, MAX_BYTES)
    return loads(text, file=p)


def plain(value: Any) -> Any:
    """``value`` with numpy scalars as Python ones and tuples as lists (for YAML and JSON output)."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if hasattr(value, "item") and callable(value.item):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return value
    return value


def dumps(data: Any) -> str:
    return yaml.safe_dump(plain(data), sort_keys=False, default_flow_style=None, width=100)


def dump(path: str | Path, data: Any, header: str = "") -> Path:
    return atomic_write_text(path, header + dumps(data))
