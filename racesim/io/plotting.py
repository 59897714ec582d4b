"""Matplotlib for racesim's PNG figures: the Agg backend and atomic saving, in one place."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from racesim.io.atomic import atomic_write


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: str | Path, *, dpi: int = 110) -> Path:
    """Save ``fig`` as PNG via a temporary file and a rename (never half a picture), then close it."""
    plt = pyplot()
    try:
        return atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format="png"), suffix=".png")
    finally:
        plt.close(fig)
