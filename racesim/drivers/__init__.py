"""racesim drivers."""
