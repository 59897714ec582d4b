"""Result reports (issue [H]): figure pages, an index and telemetry overlays from solve / simulate folders.

- :mod:`racesim.report.discover`: find solve (``summary.json`` + ``solution.csv``, possibly in
  ``curved/`` and ``flat/``) and simulation (``summary.json`` + ``trajectory.csv``) folders;
- :mod:`racesim.report.overlay`: measured-lap delta traces against a reference run;
- :mod:`racesim.report.pages`: the simulation and telemetry pages (the solve pages are
  :mod:`racesim.lap.figures`);
- :mod:`racesim.report.index`: ``index.png``, ``index.md``, ``index.html``;
- :mod:`racesim.report.build`: :func:`build_report`, used by ``racesim report``;
- :mod:`racesim.report.record`: rerun recordings of several runs plus a telemetry overlay;
- :mod:`racesim.report.synthetic`: a synthetic (not measured) telemetry lap for tests and demos.
"""

from racesim.report.build import build_report

__all__ = ["build_report"]
