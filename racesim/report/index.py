"""The report's index: ``index.png`` (lap-time table and page thumbnails), ``index.md`` and
``index.html`` (the same table and links to every page) and ``report.json`` (the key numbers).

Lap times are set beside the published ones of the track file's ``reference:``, which the solves
carry in their summaries (``reference_lap_times_s``); for Darlington that is the paper's Table 1:
measured 30.60 s, industrial simulation 29.78 s, optimal laterally flat 30.48 s, optimal laterally
curved 30.63 s.
"""

from __future__ import annotations

import html
import json
import math
from pathlib import Path
from typing import Any

import attrs

from racesim.io.atomic import atomic_write_text
from racesim.io.plotting import pyplot, save_figure
from racesim.report.discover import Results
from racesim.report.pages import TOPICS


def reference_laps(results: Results) -> dict[str, float]:
    """The published lap times (s) the folder's solves carry from their track file (empty when none do)."""
    return next(
        (r.summary["reference_lap_times_s"] for r in results.solves if r.summary.get("reference_lap_times_s")), {}
    )


@attrs.frozen
class LapRow:
    """One row of the lap-time table: the case, the paper's time (s), this report's time (s) and a note."""

    case: str
    paper_s: float | None
    report_s: float | None
    note: str = ""


def lap_rows(results: Results, telemetry: Any = None) -> list[LapRow]:
    """The lap-time table: the four published cases (with the matching run of this report) and the other runs."""
    published = reference_laps(results)
    by_surface = {r.summary.get("surface"): r for r in results.solves}
    tel_note = "no telemetry given"
    if telemetry is not None:
        tel_note = f"telemetry {Path(telemetry.file).name if telemetry.file else ''}".strip()
    rows = [
        LapRow(
            "Measured",
            published.get("measured"),
            None if telemetry is None else telemetry.lap_time,
            tel_note,
        ),
        LapRow("Industrial simulation", published.get("industrial"), None, "not reproduced (proprietary tool)"),
    ]
    for kind, case in (("flat", "Optimal - laterally flat"), ("curved", "Optimal - laterally curved")):
        run = by_surface.get(kind)
        rows.append(
            LapRow(
                case,
                published.get(f"optimal_{kind}"),
                None if run is None else run.lap_time,
                "no solve in this folder" if run is None else _solve_note(run.summary),
            )
        )
    for run in results.solves:
        if run.summary.get("surface") not in ("flat", "curved"):
            rows.append(LapRow(f"Optimal - {run.label}", None, run.lap_time, _solve_note(run.summary)))
    for run in results.sims:
        s = run.summary
        note = f"driver {s.get('driver', '?')}, stop {s.get('stop_reason', '?')}"
        if run.lap_time is None:
            note += ", no complete lap"
        rows.append(LapRow(f"Simulation - {run.label}", None, run.lap_time, note))
    return rows


def _solve_note(summary: dict[str, Any]) -> str:
    state = "converged" if summary.get("converged") else "NOT converged"
    return f"{state}, {summary.get('intervals', '?')} intervals, {summary.get('iterations', '?')} iterations"


def _fmt(x: float | None) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{x:.2f}"


def _topic(path: Path, out: Path) -> str:
    rel = path.relative_to(out)
    topic = TOPICS.get(path.name, path.stem)
    return f"{topic} [{rel.parent}]" if str(rel.parent) != "." else topic


def write_index_png(out: Path, rows: list[LapRow], pages: list[Path], title: str) -> Path:
    """``index.png``: the lap-time table above a grid of page thumbnails."""
    plt = pyplot()
    cols = 3
    nrows = max(1, math.ceil(len(pages) / cols))
    fig = plt.figure(figsize=(13, 2.2 + 0.32 * len(rows) + 3.2 * nrows))
    grid = fig.add_gridspec(nrows + 1, cols, height_ratios=[0.7 + 0.3 * len(rows) / 3] + [3.0] * nrows)
    ax = fig.add_subplot(grid[0, :])
    ax.axis("off")
    ax.set_title(title, fontsize=13, loc="left")
    cells = [[r.case, _fmt(r.paper_s), _fmt(r.report_s), r.note] for r in rows]
    table = ax.table(
        cellText=cells,
        colLabels=["case", "paper Table 1 (s)", "this report (s)", "note"],
        loc="center",
        cellLoc="left",
        colWidths=[0.25, 0.13, 0.13, 0.49],
    )
    table.auto_set_font_size(False)
    table.set_fontsize(9)
    for k, path in enumerate(pages):
        a = fig.add_subplot(grid[1 + k // cols, k % cols])
        a.imshow(plt.imread(path))
        a.set_title(_topic(path, out), fontsize=8)
        a.axis("off")
    fig.tight_layout()
    return save_figure(fig, out / "index.png")


def write_index(
    out: Path, results: Results, pages: list[Path], rows: list[LapRow], notes: list[str]
) -> dict[str, Path]:
    """Write ``index.png``, ``index.md``, ``index.html`` and ``report.json`` into ``out``."""
    title = f"racesim report: {results.folder}"
    png = write_index_png(out, rows, pages, title)
    rel = [p.relative_to(out).as_posix() for p in pages]
    md = [f"# {title}", "", "![index](index.png)", "", "## Lap times", ""]
    md += ["| case | paper Table 1 (s) | this report (s) | note |", "|---|---|---|---|"]
    md += [f"| {r.case} | {_fmt(r.paper_s)} | {_fmt(r.report_s)} | {r.note} |" for r in rows]
    md += ["", "## Runs", ""]
    md += [f"- {r.label}: {r.kind}, `{r.folder}`" for r in results.runs]
    md += ["", "## Pages", ""]
    md += [f"- [{_topic(p, out)}]({q})" for p, q in zip(pages, rel)]
    if notes:
        md += ["", "## Notes", "", *[f"- {n}" for n in notes]]
    atomic_write_text(out / "index.md", "\n".join(md) + "\n")

    e = html.escape
    body = [f"<h1>{e(title)}</h1>", "<h2>Lap times</h2>", "<table border='1' cellpadding='4'>"]
    body.append("<tr><th>case</th><th>paper Table 1 (s)</th><th>this report (s)</th><th>note</th></tr>")
    for r in rows:
        body.append(
            f"<tr><td>{e(r.case)}</td><td>{_fmt(r.paper_s)}</td><td>{_fmt(r.report_s)}</td><td>{e(r.note)}</td></tr>"
        )
    body += ["</table>", "<h2>Runs</h2>", "<ul>"]
    body += [f"<li>{e(r.label)}: {e(r.kind)}, <code>{e(str(r.folder))}</code></li>" for r in results.runs]
    body += ["</ul>", "<h2>Pages</h2>"]
    for p, q in zip(pages, rel):
        body.append(
            f"<h3><a href='{e(q)}'>{e(_topic(p, out))}</a></h3><a href='{e(q)}'><img src='{e(q)}' width='900'></a>"
        )
    if notes:
        body += ["<h2>Notes</h2>", "<ul>", *[f"<li>{e(n)}</li>" for n in notes], "</ul>"]
    doc = "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>" + e(title) + "</title></head><body>\n"
    atomic_write_text(out / "index.html", doc + "\n".join(body) + "\n</body></html>\n")

    data = {
        "folder": str(results.folder),
        "runs": [
            {"label": r.label, "kind": r.kind, "folder": str(r.folder), "lap_time_s": r.lap_time} for r in results.runs
        ],
        "lap_times": [attrs.asdict(r) for r in rows],
        "reference_lap_times_s": reference_laps(results),
        "pages": rel,
        "notes": notes,
    }
    atomic_write_text(out / "report.json", json.dumps(data, indent=2) + "\n")
    return {"png": png, "md": out / "index.md", "html": out / "index.html", "json": out / "report.json"}
