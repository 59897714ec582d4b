"""Fuzzing every CSV loader: telemetry (measured lap), wind tunnel (+ the aero fit), track surveys.

Inputs: structured tables (real column names, random cells: huge numbers, nan, inf, text, empty),
random text, random bytes in any encoding, empty files. Each must load or raise a RacesimError
with a one-line message.
"""

from __future__ import annotations

import random

from hypothesis import given
from hypothesis import strategies as st

from racesim.aero.fit import INPUT_COLUMNS, OUTPUT_COLUMNS, fit_csv
from racesim.fitting import survey
from racesim.io import csvio, telemetry
from tests.hardening.strategies import WIND_TUNNEL, fuzz, mutate_text, only_racesim_errors

_cell_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64).map(repr),
    st.floats(-1e3, 1e3).map(lambda v: f"{v:.6g}"),
    st.sampled_from(["1e308", "1e309", "-1e400", "nan", "inf", "-Infinity", "0x10", "1_000", " 7 ", "", '"3"']),
    st.integers(-(10**30), 10**30).map(str),
)
cells = st.one_of(_cell_numbers, st.text(max_size=6))


def _table(columns: list[str], rows: list[list[str]], comment: str | None) -> str:
    lines = [f"# {comment}"] if comment is not None else []
    lines.append(",".join(columns))
    lines += [",".join(r) for r in rows]
    return "\n".join(lines) + "\n"


def tables(columns: list[str], *, min_rows: int = 0, max_rows: int = 6):
    """CSV text: a random subset/permutation of ``columns`` (plus perhaps an unknown one) and random rows."""
    header = st.lists(st.sampled_from([*columns, "bogus", "", "1.5"]), min_size=1, max_size=len(columns) + 1)
    header = st.one_of(header, st.permutations(columns).map(list))
    return header.flatmap(
        lambda h: st.builds(
            _table,
            st.just(h),
            st.lists(
                st.lists(cells, min_size=max(len(h) - 1, 0), max_size=len(h) + 1), min_size=min_rows, max_size=max_rows
            ),
            st.one_of(st.none(), st.text(max_size=10)),
        )
    )


def _telemetry_path(p):
    return telemetry.load_lap_csv(p)


def _wind_tunnel_path(p):
    return fit_csv(p)


SURVEY_READERS = {
    "tum": lambda p: survey.read_tum(p),
    "edges3d": lambda p: survey.read_edges3d(p),
    "bounds3d": lambda p: survey.read_bounds3d(p),
    "cloud": lambda p: survey.read_cloud(p, p),
    "detected": lambda p: survey.read_survey(p, boundaries=p),
}
FILE_READERS = {
    "telemetry": _telemetry_path,
    "wind_tunnel": _wind_tunnel_path,
    "csvio": lambda p: csvio.read_csv(p, required=("x",)),
    **{f"survey:{k}": v for k, v in SURVEY_READERS.items()},
}


@fuzz(150)
@given(tables(list(telemetry.COLUMNS), max_rows=8))
def test_telemetry_tables(text):
    only_racesim_errors("csv:telemetry:table", lambda: telemetry.parse_lap_csv(text, file="lap.csv"))


@fuzz(40)
@given(
    st.lists(
        st.tuples(
            st.floats(0.01, 50.0),
            st.floats(-5.0, 80.0),
            st.sampled_from(["", "", "", "", "", "", "", "nan", "x", "1e999"]),
        ),
        min_size=0,
        max_size=12,
    ),
    st.booleans(),
)
def test_telemetry_nearly_valid_laps(samples, with_time):
    """Plausible laps (increasing distance, speeds around 0) with an occasional bad cell."""
    rows, s, t = [], 0.0, 0.0
    for ds, v, bad in samples:
        s += ds
        t += ds / max(abs(v), 1.0)
        cell = bad or f"{v:.6g}"
        rows.append(f"{s:.6g},{t:.6g},{cell}" if with_time else f"{s:.6g},{cell}")
    header = "distance_m,time_s,speed_mps" if with_time else "distance_m,speed_mps"
    text = header + "\n" + "\n".join(rows) + "\n"
    only_racesim_errors("csv:telemetry:lap", lambda: telemetry.parse_lap_csv(text, file="lap.csv"))


@fuzz(80)
@given(tables([*INPUT_COLUMNS, *OUTPUT_COLUMNS], max_rows=5))
def test_wind_tunnel_tables(text):
    only_racesim_errors(
        "csv:wind_tunnel:table",
        lambda: csvio.parse_csv(text, file="wt.csv", required=INPUT_COLUMNS + OUTPUT_COLUMNS),
    )


@fuzz(25)
@given(st.randoms(use_true_random=False), st.integers(1, 8))
def test_wind_tunnel_file_mutations_through_the_fit(tmp_path, rnd: random.Random, n):
    """Character edits of the shipped wind-tunnel CSV, then the whole fit (35-term least squares)."""
    lines = WIND_TUNNEL.read_text().splitlines(keepends=True)
    head = [line for line in lines if line.startswith("#")]
    body = [line for line in lines if not line.startswith("#")][:60]  # header + 59 samples: cheap, enough for 35
    text = mutate_text("".join(head + body), rnd, n)
    p = tmp_path / "wt.csv"
    p.write_text(text, encoding="utf-8", errors="surrogatepass")
    only_racesim_errors("csv:wind_tunnel:fit", lambda: fit_csv(p))


@fuzz(40)
@given(
    st.sampled_from(sorted(SURVEY_READERS)),
    st.integers(0, 40),
    st.floats(1.0, 1e6),
    st.sampled_from(["", "nan", "inf", "1e308", "-1", "0"]),
    st.integers(0, 40),
)
def test_survey_rings(tmp_path, fmt, n, radius, bad, bad_at):
    """Closed rings of survey stations (the real geometry path) with an occasional bad cell."""
    import numpy as np

    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    if fmt == "tum":
        cols = ["x_m", "y_m", "w_tr_right_m", "w_tr_left_m"]
        data = [[f"{radius * np.cos(t):.9g}", f"{radius * np.sin(t):.9g}", "5", "5"] for t in a]
    else:
        cols = list(survey.BOUNDS3D_REQUIRED if fmt == "bounds3d" else survey.EDGES_REQUIRED)
        data = [
            [
                f"{r * np.cos(t):.9g}" if k == 0 else f"{r * np.sin(t):.9g}" if k == 1 else "0"
                for r in (radius + 5, radius - 5)
                for k in range(3)
            ]
            for t in a
        ]
    if data and bad:
        data[bad_at % len(data)][0] = bad
    p = tmp_path / "survey.csv"
    p.write_text(_table(cols, data, None))
    only_racesim_errors(f"csv:survey:{fmt}", lambda: SURVEY_READERS[fmt](p))


@fuzz(60)
@given(st.sampled_from(sorted(SURVEY_READERS)), tables(["x_m", "y_m", "z_m", "w_tr_right_m", "w_tr_left_m", "x"]))
def test_survey_tables(tmp_path, fmt, text):
    p = tmp_path / "survey.csv"
    p.write_text(text)
    only_racesim_errors(f"csv:survey:{fmt}", lambda: SURVEY_READERS[fmt](p))


@fuzz(120)
@given(
    st.sampled_from(sorted(FILE_READERS)),
    st.one_of(
        st.binary(max_size=200),
        st.just(b""),
        st.text(max_size=80).map(lambda s: s.encode("utf-16")),
        st.text(max_size=80).map(lambda s: ("distance_m,speed_mps\n1," + s).encode("latin-1", errors="replace")),
        st.just("\ufeffdistance_m,speed_mps\n0,1\n1,2\n".encode()),
        st.just(b"x_m,y_m\n\x00,1\n"),
    ),
)
def test_random_bytes_every_csv_reader(tmp_path, reader, data):
    p = tmp_path / "random.csv"
    p.write_bytes(data)
    only_racesim_errors(f"csv:bytes:{reader.split(':')[0]}", lambda: FILE_READERS[reader](p))
