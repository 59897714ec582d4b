"""Example racesim plug-in: a brush-theory tyre registered under ``racesim.tyres: brush``."""
