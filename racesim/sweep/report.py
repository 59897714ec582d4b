"""Sweep summaries: the best points (printed and ``best.csv``) and the sensitivity plot (PNG).

Symbols: ``t_lap`` lap time (s), ``dt = t_lap - t_lap,nominal`` (s).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from racesim.sweep.store import write_csv


def _ok(row: dict[str, Any]) -> bool:
    t = row.get("lap_time_s")
    return bool(row.get("converged")) and isinstance(t, float) and math.isfinite(t)


def best_rows(rows: Sequence[dict[str, Any]], n: int) -> list[dict[str, Any]]:
    """The ``n`` converged points with the shortest lap time."""
    return sorted((r for r in rows if _ok(r)), key=lambda r: r["lap_time_s"])[:n]


def best_table(rows: Sequence[dict[str, Any]], paths: Sequence[str], n: int, out: Path) -> str:
    """Write ``best.csv`` and return the same table as text for the terminal."""
    best = best_rows(rows, n)
    columns = ["point", *paths, "lap_time_s", "delta_lap_s", "iterations"]
    write_csv(out / "best.csv", best, columns)
    if not best:
        return "no converged point"
    shown = [
        [
            str(r["point"]),
            *(f"{r[p]:.6g}" for p in paths),
            f"{r['lap_time_s']:.4f}",
            f"{r['delta_lap_s']:+.4f}",
            str(r["iterations"]),
        ]
        for r in best
    ]
    head = ["point", *paths, "lap (s)", "dt (s)", "iter"]
    widths = [max(len(h), *(len(s[i]) for s in shown)) for i, h in enumerate(head)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(head, widths))]
    lines += ["  ".join(c.ljust(w) for c, w in zip(s, widths)) for s in shown]
    return "\n".join(lines)


def sensitivity_plot(
    rows: Sequence[dict[str, Any]], paths: Sequence[str], nominal: dict[str, Any], out: Path, title: str = ""
) -> Path | None:
    """Lap time against each swept parameter (converged points; failed ones marked at the bottom)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not paths:
        return None
    n = len(paths)
    cols = min(n, 3)
    nrows = math.ceil(n / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.4 * nrows), squeeze=False)
    ok = [r for r in rows if _ok(r)]
    bad = [r for r in rows if not _ok(r)]
    t_nom = nominal.get("lap_time_s")
    for ax, path in zip(axes.flat, paths):
        xs = [r[path] for r in ok]
        ys = [r["lap_time_s"] for r in ok]
        ax.scatter(xs, ys, s=14, color="tab:blue", label="converged")
        if bad:
            y0 = min(ys) if ys else (t_nom or 0.0)
            ax.scatter([r[path] for r in bad], [y0] * len(bad), marker="x", color="tab:red", label="failed")
        if t_nom is not None:
            ax.axhline(t_nom, color="0.5", lw=0.8, ls="--", label="nominal")
        nominal_value = nominal.get("values", {}).get(path)
        if nominal_value is not None:
            ax.axvline(nominal_value, color="0.5", lw=0.8, ls=":")
        ax.set_xlabel(path.removeprefix("car."))
        ax.set_ylabel("lap time (s)")
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    from racesim.io.plotting import save_figure

    return save_figure(fig, out / "sensitivity.png")
