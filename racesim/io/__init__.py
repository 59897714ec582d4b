"""Files in and out: safe YAML and CSV reading, atomic writing, output folders, loading of
components from YAML, telemetry, plots and the rerun recording.

The only module that imports rerun is :mod:`racesim.io.recording` (see ``docs/architecture.md``).
"""
