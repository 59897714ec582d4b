"""racesim tyres."""
