"""racesim suspensions."""
