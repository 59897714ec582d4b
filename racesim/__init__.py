"""racesim: minimum-lap-time optimal control and simulation of race cars on 3D tracks."""

__version__ = "0.1.0"
