"""Reader of tyre property files (``.tir``, the MF-Tyre / TNO text format).

A ``.tir`` file is a list of sections ``[NAME]``, each with lines ``KEY = value``; a value is a number or a
quoted string, and ``$`` or ``!`` starts a comment (whole-line or after the value)::

    [MODEL]
    FITTYP                   = 61                $Magic Formula Version number
    [DIMENSION]
    UNLOADED_RADIUS          = 0.364             $Free tyre radius

Keys are case-insensitive (kept upper case here) and the same key may sit in several sections, so a value
is looked up as ``(section, key)``. :func:`read_tir` returns the sections; :class:`TirFile` gives the values
with errors that name the file, the section and key (``[LATERAL_COEFFICIENTS] PDY1``) and what was
expected. Only SI units are read: a ``[UNITS]`` section naming anything else is refused.
"""

from __future__ import annotations

import math
from pathlib import Path

from racesim.core.errors import ConfigError

#: the ``[UNITS]`` values this reader accepts (others would need converting)
SI_UNITS = {
    "LENGTH": ("meter", "metre", "m"),
    "FORCE": ("newton", "n"),
    "ANGLE": ("radians", "radian", "rad"),
    "MASS": ("kg", "kilogram"),
    "TIME": ("second", "s", "sec"),
}


def _value(text: str) -> float | str:
    text = text.strip()
    if len(text) >= 2 and text[0] == text[-1] and text[0] in "'\"":
        return text[1:-1].strip()
    try:
        return float(text.replace("D", "E").replace("d", "e"))  # FORTRAN-style exponents appear in old files
    except ValueError:
        return text


def _strip_comment(line: str) -> str:
    """The line without a ``$`` or ``!`` comment (not inside a quoted string)."""
    quote = ""
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "'\"":
            quote = ch
        elif ch in "$!":
            return line[:i]
    return line


def read_tir(path: str | Path) -> dict[str, dict[str, float | str]]:
    """The sections of a ``.tir`` file: ``{SECTION: {KEY: number or string}}`` (names upper case).

    Raises :class:`ConfigError` naming the file and line for a line that is neither a section header, a
    ``KEY = value`` pair, a comment nor blank, for a key repeated within a section, and for an unreadable file.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise ConfigError(f"cannot read the tyre property file: {exc.strerror or exc}", file=str(path)) from None
    sections: dict[str, dict[str, float | str]] = {}
    current: dict[str, float | str] | None = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw).strip()
        if not line:
            continue
        if line.startswith("["):
            if not line.endswith("]") or len(line) < 3:
                raise ConfigError("malformed section header", file=str(path), key=f"line {number}",
                                  expected="[SECTION_NAME]", found=raw.strip())  # fmt: skip
            name = line[1:-1].strip().upper()
            current = sections.setdefault(name, {})
            continue
        key, sep, value = line.partition("=")
        key = key.strip().upper()
        if not sep or not key or current is None:
            raise ConfigError("not a section header or a KEY = value line", file=str(path), key=f"line {number}",
                              expected="[SECTION] or KEY = value", found=raw.strip())  # fmt: skip
        if key in current:
            raise ConfigError("key given twice in its section", file=str(path), key=f"line {number}",
                              expected=f"one {key}", found=raw.strip())  # fmt: skip
        current[key] = _value(value)
    if not sections:
        raise ConfigError("no sections: not a tyre property file", file=str(path), expected="[MODEL], [DIMENSION], ...")
    return sections


class TirFile:
    """The values of one ``.tir`` file, looked up by section and key with errors naming both."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.sections = read_tir(self.path)
        self._check_units()

    def _where(self, section: str, key: str) -> str:
        return f"[{section}] {key}"

    def has(self, section: str, key: str) -> bool:
        return key in self.sections.get(section, {})

    def number(self, section: str, key: str, default: float | None = None) -> float:
        """The finite number at ``[section] key``; ``default`` when it is absent (an error when None)."""
        values = self.sections.get(section, {})
        if key not in values:
            if default is not None:
                return float(default)
            raise ConfigError("missing key in the tyre property file", file=str(self.path),
                              key=self._where(section, key), expected="a number")  # fmt: skip
        value = values[key]
        if isinstance(value, str) or not math.isfinite(value):
            raise ConfigError("wrong value in the tyre property file", file=str(self.path),
                              key=self._where(section, key), expected="a finite number", found=value)  # fmt: skip
        return float(value)

    def text(self, section: str, key: str, default: str | None = None) -> str:
        values = self.sections.get(section, {})
        if key not in values:
            if default is not None:
                return default
            raise ConfigError("missing key in the tyre property file", file=str(self.path),
                              key=self._where(section, key), expected="a quoted string")  # fmt: skip
        value = values[key]
        return value if isinstance(value, str) else f"{value:g}"

    def _check_units(self) -> None:
        for key, accepted in SI_UNITS.items():
            if self.has("UNITS", key):
                unit = self.text("UNITS", key).strip().lower()
                if unit not in accepted:
                    raise ConfigError("only SI units are read", file=str(self.path), key=self._where("UNITS", key),
                                      expected=" or ".join(f"'{a}'" for a in accepted[:2]), found=unit)  # fmt: skip


def write_tir(path: str | Path, sections: dict[str, dict[str, float | str]], header: str = "") -> None:
    """Write ``sections`` as a ``.tir`` file (atomically); ``header`` lines become ``!`` comments on top.

    Strings are written quoted, numbers with 12 significant digits, so :func:`read_tir` gives them back.
    """
    from racesim.io.atomic import atomic_write_text

    lines = [f"! {line}".rstrip() for line in header.splitlines()]
    for name, values in sections.items():
        lines.append(f"[{name}]")
        for key, value in values.items():
            shown = f"'{value}'" if isinstance(value, str) else f"{value:.12g}"
            lines.append(f"{key:<26s}= {shown}")
    atomic_write_text(Path(path), "\n".join(lines) + "\n")
