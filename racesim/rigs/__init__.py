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

from racesim.io.plotting import pyplot, save_figure

__all__ = ["pyplot", "save_figure"]
