"""Quasi-steady-state lap solver: g-g-v envelope from the full model, then a speed profile."""
