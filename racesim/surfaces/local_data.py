"""Layout of the local track data vector ``q(s)`` (the track at one mesh node).

In the distance-domain OCP ``s`` is known at every node, so the road enters the car model only
through this short numeric column (numbers per node) while ``n, chi, u, v`` stay symbolic. The
same layout serves every surface model (a flat ribbon has ``a_j = 0``), so an OCP built for one
variant accepts the other's data unchanged.

==================  =======  ==================================================================
name                units    meaning
==================  =======  ==================================================================
Omega_x..Omega_z    rad/m    Darboux-frame curvatures, eq. (4), components in (t, n, m)
dOmega_x..dOmega_z  rad/m^2  their s-derivatives
mu, phi             rad      inclination and camber (Euler) angles of the centre line, eq. (3);
                             gravity direction e_z^g = (-sin mu, cos mu sin phi, cos mu cos phi)
a2, a3, a4          m^1-j    coefficients of m(s, n) = sum_j a_j n^j, eq. (40)
da2..da4            m^-j     their first s-derivatives
dda2..dda4          m^-1-j   their second s-derivatives
half_width_left     m        distance from the centre line to the left boundary (at n < 0)
half_width_right    m        distance from the centre line to the right boundary (at n > 0)
==================  =======  ==================================================================
"""

from __future__ import annotations

from racesim.core.variables import Variable, VariableSet

_ROWS = [
    ("Omega_x", "rad/m", "Darboux curvature about t (eq. 4)", 1e-3),
    ("Omega_y", "rad/m", "Darboux curvature about n (eq. 4)", 1e-3),
    ("Omega_z", "rad/m", "Darboux curvature about m (eq. 4)", 1e-3),
    ("dOmega_x", "rad/m^2", "s-derivative of Omega_x", 1e-5),
    ("dOmega_y", "rad/m^2", "s-derivative of Omega_y", 1e-5),
    ("dOmega_z", "rad/m^2", "s-derivative of Omega_z", 1e-5),
    ("mu", "rad", "centre-line inclination (eq. 3)", 0.1),
    ("phi", "rad", "centre-line camber angle (eq. 3)", 0.1),
    ("a2", "1/m", "m(s,n) coefficient of n^2 (eq. 40)", 1e-3),
    ("a3", "1/m^2", "m(s,n) coefficient of n^3 (eq. 40)", 1e-4),
    ("a4", "1/m^3", "m(s,n) coefficient of n^4 (eq. 40)", 1e-5),
    ("da2", "1/m^2", "s-derivative of a2", 1e-5),
    ("da3", "1/m^3", "s-derivative of a3", 1e-6),
    ("da4", "1/m^4", "s-derivative of a4", 1e-7),
    ("dda2", "1/m^3", "second s-derivative of a2", 1e-7),
    ("dda3", "1/m^4", "second s-derivative of a3", 1e-8),
    ("dda4", "1/m^5", "second s-derivative of a4", 1e-9),
    ("half_width_left", "m", "centre line to left boundary (n = -half_width_left)", 7.5),
    ("half_width_right", "m", "centre line to right boundary (n = +half_width_right)", 7.5),
]

#: The local track data layout (``kind="track"``); ``LOCAL_DATA.index[name]`` is the row.
LOCAL_DATA = VariableSet([Variable(n, u, d, nominal=s, kind="track") for n, u, d, s in _ROWS])
#: Row names of ``q`` in order.
LOCAL_DATA_NAMES: tuple[str, ...] = tuple(LOCAL_DATA.names)
NQ = len(LOCAL_DATA_NAMES)
