"""Minimum-lap-time solve of a scenario (paper Section 5): glue between model, QSS and backend."""
