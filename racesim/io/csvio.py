"""A small strict reader for numeric CSV files (wind-tunnel data, reference tables).

Format:

- UTF-8 text, comma separated, optional double quotes (the :mod:`csv` module's dialect);
- any number of leading comment lines starting with ``#`` (kept in :attr:`CsvTable.comments`);
  blank lines are skipped;
- then one **header row** of unique, non-empty column names (required);
- then at least one data row, each with exactly as many fields as the header and every field a
  finite number (no ``nan``, ``inf`` or empty field).

The first problem found is reported as a :class:`~racesim.core.errors.ConfigError` naming the file,
the line, the column number and name, and the offending text. Files larger than
:data:`MAX_BYTES` (20 MiB) or with more than :data:`MAX_ROWS` data rows are refused.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path

import attrs
import numpy as np

from racesim.core.errors import ConfigError
from racesim.io.textfile import read_text_limited, size_text

#: Largest CSV file accepted, bytes.
MAX_BYTES = 20 * 1024 * 1024
#: Most data rows accepted.
MAX_ROWS = 1_000_000


@attrs.frozen
class CsvTable:
    """Header, comment lines and the data as one float array per column."""

    header: tuple[str, ...]
    data: np.ndarray = attrs.field(eq=False)  # shape (rows, columns)
    comments: tuple[str, ...] = ()
    file: str | None = None

    @property
    def rows(self) -> int:
        return int(self.data.shape[0])

    def column(self, name: str) -> np.ndarray:
        """One column by name (a copy); ConfigError if it does not exist."""
        if name not in self.header:
            raise ConfigError(f"missing column '{name}'", file=self.file, expected="columns " + ", ".join(self.header))
        return self.data[:, self.header.index(name)].copy()


def number(text: str) -> float:
    """A CSV field as a float; NaN when it is not a plain decimal number (Python's ``float`` also reads
    ``1_000`` as 1000, which in a data file is a typing error, not a thousands separator to trust)."""
    if "_" in text:
        return math.nan
    try:
        return float(text)
    except ValueError:
        return math.nan


def parse_csv(text: str, *, file: str | Path | None = None, required: Sequence[str] = ()) -> CsvTable:
    """Parse CSV text strictly (format in the module docstring); ``required`` columns must exist."""
    where = str(file) if file is not None else None
    if len(text.encode("utf-8", errors="replace")) > MAX_BYTES:
        raise ConfigError(f"file larger than the {size_text(MAX_BYTES)} limit", file=where)
    lines = text.splitlines()
    comments: list[str] = []
    start = 0
    while start < len(lines) and (not lines[start].strip() or lines[start].lstrip().startswith("#")):
        if lines[start].strip():
            comments.append(lines[start].lstrip()[1:].strip())
        start += 1
    if start >= len(lines):
        raise ConfigError("no header row", file=where, expected="a header row of column names")
    try:
        header = next(csv.reader([lines[start]]))
    except csv.Error as exc:
        raise ConfigError(f"line {start + 1}: bad CSV header ({exc})", file=where) from None
    header = [h.strip() for h in header]
    for j, name in enumerate(header):
        if not name:
            raise ConfigError(f"line {start + 1}, column {j + 1}: empty column name", file=where)
        try:
            float(name)
        except ValueError:
            pass
        else:
            raise ConfigError(
                f"line {start + 1}, column {j + 1}: header row required, found a number",
                file=where,
                expected="a header row of column names",
                found=name,
            )
        if name in header[:j]:
            raise ConfigError(f"line {start + 1}, column {j + 1}: duplicate column name '{name}'", file=where)
    for name in required:
        if name not in header:
            raise ConfigError(
                f"missing column '{name}'", file=where, expected="columns " + ", ".join(required), found=header
            )
    width = len(header)
    rows: list[list[float]] = []
    reader = csv.reader(io.StringIO("\n".join(lines[start + 1 :])))
    try:
        for offset, fields in enumerate(reader):
            line = start + 2 + offset
            if not fields or all(not f.strip() for f in fields):
                continue
            if len(fields) != width:
                raise ConfigError(
                    f"line {line}: wrong number of fields", file=where, expected=f"{width} fields", found=len(fields)
                )
            row = []
            for j, raw in enumerate(fields):
                value = number(raw)
                if not math.isfinite(value):
                    raise ConfigError(
                        f"line {line}, column {j + 1} ('{header[j]}'): bad value",
                        file=where,
                        expected="a finite number",
                        found=raw,
                    )
                row.append(value)
            rows.append(row)
            if len(rows) > MAX_ROWS:
                raise ConfigError(f"more than {MAX_ROWS} data rows", file=where)
    except csv.Error as exc:
        raise ConfigError(f"bad CSV ({exc})", file=where) from None
    if not rows:
        raise ConfigError("no data rows after the header", file=where)
    return CsvTable(header=tuple(header), data=np.array(rows, dtype=float), comments=tuple(comments), file=where)


def read_csv(path: str | Path, *, required: Sequence[str] = ()) -> CsvTable:
    """Read a CSV file strictly; missing, unreadable, oversized or non-UTF-8 files are ConfigErrors."""
    p = Path(path)
    text = read_text_limited(p, MAX_BYTES)
    return parse_csv(text, file=p, required=required)


def format_csv(header: Sequence[str], data: np.ndarray, comments: Sequence[str] = (), fmt: str = "{:.9g}") -> str:
    """CSV text with ``# `` comment lines, a header row and ``fmt``-formatted numbers (read back exactly
    with :func:`parse_csv` up to the format's precision)."""
    out = io.StringIO()
    for c in comments:
        out.write(f"# {c}\n" if c else "#\n")
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(list(header))
    for row in np.asarray(data, dtype=float):
        writer.writerow([fmt.format(float(v)) for v in row])
    return out.getvalue()
