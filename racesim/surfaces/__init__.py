"""racesim surfaces."""
