"""The strict CSV reader: header required, first bad value reported by line and column."""

from __future__ import annotations

import numpy as np
import pytest

from racesim.core.errors import ConfigError
from racesim.io import csvio


def test_reads_comments_header_and_numbers(tmp_path):
    f = tmp_path / "t.csv"
    f.write_text("# synthetic\n#\n\na,b\n1,2.5\n-3e-2, 4\n\n")
    table = csvio.read_csv(f, required=["b"])
    assert table.header == ("a", "b")
    assert table.comments == ("synthetic", "")
    assert table.rows == 2
    np.testing.assert_array_equal(table.column("b"), [2.5, 4.0])
    np.testing.assert_array_equal(table.column("a"), [1.0, -0.03])


def test_format_round_trip():
    data = np.array([[0.1, -2.0e-7, 3.0], [1.0 / 3.0, 5.5, -1e12]])
    text = csvio.format_csv(["x", "y", "z"], data, ["hello"], fmt="{!r}")
    table = csvio.parse_csv(text)
    np.testing.assert_array_equal(table.data, data)
    assert table.comments == ("hello",)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("1,2\n3,4\n", "header row required"),
        ("", "no header row"),
        ("# only a comment\n", "no header row"),
        ("a,b\n", "no data rows"),
        ("a,a\n1,2\n", "duplicate column name 'a'"),
        ("a,,c\n1,2,3\n", "column 2: empty column name"),
        ("a,b\n1,2\n3\n", "line 3: wrong number of fields"),
        ("a,b\n1,2\n3,x\n", "line 3, column 2 ('b'): bad value"),
        ("a,b\n1,nan\n", "line 2, column 2 ('b'): bad value"),
        ("a,b\n1,2\n-inf,2\n", "line 3, column 1 ('a'): bad value"),
        ("a,b\n1,\n", "line 2, column 2 ('b')"),
        ("# c\na,b\n1,2\n1e999,0\n", "line 4, column 1 ('a')"),
    ],
)
def test_bad_text_names_line_and_column(text, fragment):
    with pytest.raises(ConfigError) as err:
        csvio.parse_csv(text, file="bad.csv")
    assert fragment in str(err.value)
    assert "bad.csv" in str(err.value)


def test_missing_required_column():
    with pytest.raises(ConfigError, match="missing column 'c'"):
        csvio.parse_csv("a,b\n1,2\n", required=["a", "c"])


def test_size_and_row_limits(tmp_path, monkeypatch):
    f = tmp_path / "big.csv"
    f.write_text("a\n" + "1\n" * 50)
    monkeypatch.setattr(csvio, "MAX_BYTES", 40)
    with pytest.raises(ConfigError, match="larger than"):
        csvio.read_csv(f)
    monkeypatch.setattr(csvio, "MAX_BYTES", 10_000)
    monkeypatch.setattr(csvio, "MAX_ROWS", 10)
    with pytest.raises(ConfigError, match="more than 10 data rows"):
        csvio.read_csv(f)


def test_file_errors(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        csvio.read_csv(tmp_path / "nope.csv")
    with pytest.raises(ConfigError, match="folder"):
        csvio.read_csv(tmp_path)
    f = tmp_path / "latin1.csv"
    f.write_bytes(b"a\n\xe9\n")
    with pytest.raises(ConfigError, match="UTF-8"):
        csvio.read_csv(f)
