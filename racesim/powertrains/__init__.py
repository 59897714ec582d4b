"""racesim powertrains."""
