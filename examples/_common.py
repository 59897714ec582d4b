"""Shared helpers of the examples: repository paths, the output folder and the small mode.

* Output folder: ``$RACESIM_EXAMPLES_OUT`` (default ``out/examples/`` under the repository); each
  example writes into its own sub-folder ``NN_name/``.
* Small mode (``--small`` or ``RACESIM_EXAMPLE_SMALL=1``): a few seconds per example for the test
  suite (coarse grids, few iterations); the full mode may take minutes.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CAR = ROOT / "cars" / "nascar_cup.yaml"
TRACK = ROOT / "tracks" / "darlington.yaml"
SCENARIO = ROOT / "scenarios" / "darlington.yaml"


def small() -> bool:
    """True in small mode (``--small`` on the command line or ``RACESIM_EXAMPLE_SMALL`` set, not 0)."""
    env = os.environ.get("RACESIM_EXAMPLE_SMALL", "")
    return "--small" in sys.argv[1:] or env not in ("", "0", "false", "no")


def examples_out() -> Path:
    """The examples' output root: ``$RACESIM_EXAMPLES_OUT`` or ``out/examples``."""
    env = os.environ.get("RACESIM_EXAMPLES_OUT")
    return Path(env) if env else ROOT / "out" / "examples"


def out_dir(name: str) -> Path:
    """``<examples out>/<name>/``, created if needed."""
    path = examples_out() / name
    path.mkdir(parents=True, exist_ok=True)
    return path


def pyplot():
    """matplotlib.pyplot on the Agg backend (PNG files, no display needed)."""
    from racesim.rigs import pyplot as _pyplot

    return _pyplot()


def save(fig, path: Path) -> Path:
    """Save a figure as PNG atomically, close it and say so."""
    from racesim.rigs import save_figure

    p = save_figure(fig, path)
    print(f"wrote {p}")
    return p
