"""The assembled car-on-track model (paper Section 4)."""

from racesim.model.car_on_track import CarOnTrack

__all__ = ["CarOnTrack"]
