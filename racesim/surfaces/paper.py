"""The paper's truncated Darlington geometry, eqs. (29)–(39), as an option to compare with the exact one.

Section 3.3 neglects ``d_s m, d_sn m, d_nn m, Ox Oy m, Ox^2 m, Oy^2 m, Oy Oz m``, cubic curvature
terms, ``(d_n m)^2`` and ``m d_n m``. This module implements the printed results literally, with
one reading: eq. (30) ``d_n x_P = n + m d_n m`` is taken as ``n + (d_n m) m`` (the m-component of
d_n x_P is ``d_n m``; the printed product is a typo). As the paper does, the heading rate (15) is
replaced by the co-heading rate (35) and ``chi`` and ``xi`` are related by (36).

Symbols as in :mod:`racesim.surfaces.geometry`; ``a = sqrt(n^2 Ox^2 + (1 - n Oz)^2 + 2 m Oy)``.
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from racesim.surfaces.geometry import Geometry, camber, gravity_direction, unpack


def paper_geometry(q: Any, n: Any) -> Geometry:
    """Eqs. (29)–(39) at ``(s, n)`` from the local data ``q(s)``."""
    d = unpack(q)
    Ox, Oy, Oz = d["Omega_x"], d["Omega_y"], d["Omega_z"]
    dOx, dOy, dOz = d["dOmega_x"], d["dOmega_y"], d["dOmega_z"]
    c = camber(d, n)
    m, m_n = c.m, c.m_n
    d_s = ca.vertcat(1 + Oy * m - n * Oz, -m * Ox, n * Ox)  # eq. (29)
    d_n = ca.vertcat(0, 1, m_n)  # eq. (30)
    d_ss = ca.vertcat(  # eq. (31)
        m * dOy - n * dOz + Ox * (n * Oy + m * Oz),
        Oz - m * dOx - n * (Ox * Ox + Oz * Oz),
        n * (dOx + Oy * Oz) - Oy,
    )
    d_sn = ca.vertcat(Oy * m_n - Oz, -Ox * m_n, Ox)  # eq. (32)
    d_nn = ca.vertcat(0, 0, 0)  # eq. (33)
    e_raw = ca.vertcat(-n * Ox, m_n * (n * Oz - 1), 1 + m * Oy - n * Oz)  # eq. (34)
    e_m = e_raw / ca.sqrt(e_raw[0] ** 2 + e_raw[1] ** 2 + e_raw[2] ** 2)
    a2 = n * n * Ox * Ox + (1 - n * Oz) ** 2 + 2 * m * Oy
    a = ca.sqrt(a2)
    I12 = Ox * (n * m_n - m)  # eq. (37)
    f = Ox * (1 - n * Oy * m_n)
    II11 = (n * dOx + n * n * (Ox * dOz - Oz * dOx) + n * m * (Oy * dOx - Ox * dOy) - Oy * (1 - n * Oz) ** 2) / a
    xi_s = (n * (Ox * Ox + Oz * Oz) - Oz + Oy * m_n * (1 - n * Oz)) / a  # eq. (35)
    return Geometry(
        d_s=d_s,
        d_n=d_n,
        d_ss=d_ss,
        d_sn=d_sn,
        d_nn=d_nn,
        e_m=e_m,
        I11=a2,
        I12=I12,
        I22=1,
        II11=II11,  # eq. (39)
        II12=f / a,
        II22=0,
        norm_s=a,
        norm_n=1,
        xi_offset=ca.asin(I12 / a),  # eq. (36): chi = arccos(I12/a) - pi/2 + xi
        chi_s=xi_s,  # the paper uses (35) for the heading too
        chi_n=0,
        xi_s=xi_s,
        xi_n=0,
        e_zg=gravity_direction(d),
        camber=c,
        approximation="paper",
    )
