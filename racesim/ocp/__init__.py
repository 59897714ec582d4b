"""racesim ocp."""
