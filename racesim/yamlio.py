"""Safe YAML reading and atomic writing.

Only PyYAML's safe loader is used (no Python tags, nothing executes). Two limits guard
against hostile documents: files larger than :data:`MAX_BYTES` are refused before parsing,
and a document whose alias-expanded size exceeds :data:`MAX_NODES` nodes (an "alias bomb",
a billion-laughs document) is refused after composing and before constructing, so it
cannot exhaust memory. Both give a ConfigError naming the file.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from racesim.errors import ConfigError
from racesim.textfile import read_text_limited

#: Largest YAML file accepted, bytes (tracks with a few thousand grid points fit easily).
MAX_BYTES = 20 * 1024 * 1024
#: Largest alias-expanded node count accepted.
MAX_NODES = 2_000_000


class _Loader(yaml.SafeLoader):
    """Safe loader that keeps 'yes'/'no'/'on'/'off' as strings and 1e5 as a float."""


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
        raise ConfigError(f"file larger than the {MAX_BYTES // (1024 * 1024)} MiB limit", file=file)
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


def usual_permissions(path: str | Path) -> None:
    """Give a file made by ``tempfile.mkstemp`` (mode 0600) the mode a plain ``open`` would (umask)."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


def atomic_write(path: str | Path, write: Callable[[str], None], *, suffix: str = ".tmp") -> Path:
    """Create ``path`` atomically: ``write(tmp)`` fills a temporary file beside it, which is then
    renamed over ``path`` (never half a file; the temporary is removed on any failure).
    ``suffix`` ends the temporary's name, for writers that choose the format from it."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=suffix, dir=p.parent)
    os.close(fd)
    usual_permissions(tmp)
    try:
        write(tmp)
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return p


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` via a temporary file and a rename (never half a file)."""

    def write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())

    return atomic_write(path, write)


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temporary file and a rename (never half a file)."""
    return atomic_write(path, lambda tmp: Path(tmp).write_bytes(data))


def dump(path: str | Path, data: Any, header: str = "") -> Path:
    return atomic_write_text(path, header + dumps(data))
