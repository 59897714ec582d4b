"""Component test rigs: sweep one component on its own and plot its behaviour (PNG).

- :mod:`racesim.rigs.tyre_rig`: force curves in pure slip at several loads and the combined-slip
  friction ellipse (``racesim tyre-rig CAR --out DIR``);
- :mod:`racesim.rigs.aero_rig`: the six aero coefficients over the ride-height range, and
  drag/downforce at a speed;
- :mod:`racesim.rigs.suspension_rig`: ride heights, roll and pitch versus added load.

Each rig has a ``sweep_*`` function returning numpy arrays (used by the tests) and a ``plot_*``
function writing PNG files with matplotlib's Agg backend (atomically: temporary file, rename).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any


def save_figure(fig: Any, path: str | Path) -> Path:
    """Save a matplotlib figure as PNG via a temporary file and a rename, then close it."""
    import matplotlib.pyplot as plt

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".png", dir=p.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110, format="png")
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    finally:
        plt.close(fig)
    return p


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
