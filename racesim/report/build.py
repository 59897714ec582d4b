"""``build_report``: every page of the results in a folder, an index, and the telemetry overlay."""

from __future__ import annotations

from pathlib import Path

import attrs

from racesim.io.telemetry import MeasuredLap, load_lap_csv
from racesim.report.discover import Results, find_results, surface_of
from racesim.report.index import LapRow, lap_rows, write_index
from racesim.report.overlay import Comparison, comparisons
from racesim.report.pages import TOPICS, reused_pages, simulation_pages, solve_pages, telemetry_page


@attrs.frozen(eq=False)
class Report:
    """What :func:`build_report` wrote: the pages, the index files, the lap-time table and the comparisons."""

    out: Path
    results: Results
    pages: list[Path]
    index: dict[str, Path]
    rows: list[LapRow]
    comparisons: list[Comparison]
    notes: list[str]


def prepare(folder: str | Path, telemetry: str | Path | None = None) -> tuple[Results, MeasuredLap | None]:
    """Read the results and the telemetry lap (all input errors surface here, before anything is written)."""
    results = find_results(folder)
    lap = None
    if telemetry is not None:
        lap = load_lap_csv(telemetry)
        comparisons(results.reference(), [], lap)  # ConfigError when it shares no distance with the reference
    return results, lap


def build_report(
    folder: str | Path,
    out: str | Path,
    telemetry: str | Path | MeasuredLap | None = None,
    *,
    prepared: tuple[Results, MeasuredLap | None] | None = None,
) -> Report:
    """Render the results found in ``folder`` into ``out`` (created): one PNG per topic and the index."""
    if prepared is None:
        prepared = prepare(folder, None if isinstance(telemetry, MeasuredLap) else telemetry)
    results, lap = prepared
    if isinstance(telemetry, MeasuredLap):
        lap = telemetry
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    notes: list[str] = []
    pages: list[Path] = []
    if results.solves:
        surface = surface_of(results.solves[0])
        if surface is None:
            notes.append("track not found from summary.json: racing-line page drawn without the track edges")
        order = list(TOPICS)
        pages += sorted(solve_pages(results.solves, out, surface), key=lambda p: order.index(p.name))
    if results.sims:
        pages += simulation_pages(results.sims, out, references=results.solves)
        sub = out / "simulation" if results.solves else out
        pages += reused_pages(results.sims, sub, surface_of(results.sims[0]))
    reference = results.reference()
    comps = comparisons(reference, results.runs, lap) if (lap is not None or len(results.runs) > 1) else []
    if comps:
        pages.append(telemetry_page(reference, comps, out))
        for c in comps:
            notes.append(
                f"{c.label}: {c.lap.lap_time:.3f} s from first to last sample, delta to {reference.label} {c.delta.delta[-1]:+.3f} s "
                f"over {c.delta.s[0]:.0f}-{c.delta.s[-1]:.0f} m"
            )
    rows = lap_rows(results, lap)
    index = write_index(out, results, pages, rows, notes)
    return Report(out, results, pages, index, rows, comps, notes)


def solve_telemetry(
    out: Path, results: dict, lap: MeasuredLap, rrd: Path | None = None, *, name: str = "racesim"
) -> Path:
    """``racesim solve --telemetry``: ``telemetry_overlay.png`` in ``out`` (the lap against the curved
    result, else the first) and, with ``rrd``, the recording with the telemetry overlay.
    ``results``: surface kind -> :class:`racesim.lap.solve.LapResult`."""
    from racesim.report.discover import RunData
    from racesim.report.record import record_solve

    runs = [RunData("solve", k, Path(out), r.summary, r.table) for k, r in results.items()]
    ref = next((r for r in runs if r.label == "curved"), runs[0])
    page = telemetry_page(ref, comparisons(ref, runs, lap), Path(out))
    print(f"wrote {page}")
    if rrd is not None:
        first = next(iter(results.values()))
        record_solve(rrd, first.model.surface, runs, lap, ref, name)
        print(f"wrote {rrd}")
    return page
