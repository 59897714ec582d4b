"""racesim aero."""
