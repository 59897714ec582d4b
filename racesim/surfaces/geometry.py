"""Exact road-surface geometry from the local track data ``q`` and the lateral offset ``n``.

Everything is expressed in the Darboux basis ``(t, n, m)`` at ``s`` (an orthonormal basis, so dot
and cross products are the plain ones of the component 3-vectors). The frame obeys
``d[t n m]/ds = [t n m] skew(Omega)`` (eq. 2 with s for t, eq. 4), so a vector with Darboux
components ``c(s)`` has s-derivative ``D c = dc/ds + Omega x c``. With
``x_P = x_C + n n + m(s, n) m`` (eq. 7) and ``x_C' = t`` this gives, exactly,

    d_s  x_P = (1 - n Oz + m Oy, -m Ox, n Ox + m_s)                           (eq. 29, exact)
    d_n  x_P = (0, 1, m_n)                                                     (eq. 30)
    d_ss x_P = d/ds(d_s x_P) + Omega x d_s x_P                                 (eq. 31, exact)
    d_sn x_P = (Oy m_n - Oz, -Ox m_n, Ox + m_sn)                               (eq. 32, exact)
    d_nn x_P = (0, 0, m_nn)                                                    (eq. 33, exact)

with ``m = sum_j a_j n^j`` (eq. 40) and its partial derivatives from ``a_j, a_j', a_j''``. Then the
normal (8), forms I (21) and II (27), co-heading offset (14), heading rates (15)/(16), J (22),
the kinematic maps (23) and (28) and gravity (Section 4) follow. No term is neglected.

Symbols: ``s`` (m), ``n`` (m, positive to the right), ``chi`` heading (rad, angle from d_s x_P to
the body x axis, positive turning right about the downward normal), ``xi`` co-heading (rad),
``u, v`` body-frame forward and rightward speeds (m/s), ``g`` gravity (m/s^2).
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.surfaces.local_data import LOCAL_DATA_NAMES

_IDX = {name: i for i, name in enumerate(LOCAL_DATA_NAMES)}


def as_casadi(x: Any) -> Any:
    """CasADi-friendly version of ``x`` (numpy arrays become DM, symbols pass through)."""
    if isinstance(x, (ca.SX, ca.MX, ca.DM)):
        return x
    return ca.DM(np.asarray(x, dtype=float))


def unpack(q: Any) -> dict[str, Any]:
    """Name -> entry of the local track data column ``q``."""
    q = as_casadi(q)
    return {name: q[i] for name, i in _IDX.items()}


def cross(a: Any, b: Any) -> Any:
    return ca.vertcat(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a: Any, b: Any) -> Any:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@attrs.frozen
class Camber:
    """``m(s, n)`` of eq. (40) and its partial derivatives at one ``(s, n)``, m (and 1/m ...)."""

    m: Any
    m_n: Any
    m_nn: Any
    m_s: Any
    m_sn: Any
    m_ss: Any


def camber(d: dict[str, Any], n: Any) -> Camber:
    """Eq. (40): ``m = a2 n^2 + a3 n^3 + a4 n^4`` and its s- and n-derivatives."""
    a2, a3, a4 = d["a2"], d["a3"], d["a4"]
    b2, b3, b4 = d["da2"], d["da3"], d["da4"]
    c2, c3, c4 = d["dda2"], d["dda3"], d["dda4"]
    n2 = n * n
    n3 = n2 * n
    return Camber(
        m=n2 * (a2 + n * (a3 + n * a4)),
        m_n=n * (2 * a2 + n * (3 * a3 + 4 * n * a4)),
        m_nn=2 * a2 + n * (6 * a3 + 12 * n * a4),
        m_s=n2 * (b2 + n * (b3 + n * b4)),
        m_sn=n * (2 * b2 + n * (3 * b3 + 4 * n * b4)),
        m_ss=n2 * (c2 + n * c3) + n3 * n * c4,
    )


@attrs.frozen
class Geometry:
    """Surface geometry at one ``(s, n)``; vectors are 3x1 columns of Darboux components (t, n, m).

    ``I11, I12, I22`` form the first fundamental form (21), ``II11, II12, II22`` the second (27).
    ``xi_offset = xi - chi`` (eq. 14). The heading rates are
    ``chi_dot = omega_z + chi_s s_dot + chi_n n_dot`` (15) and
    ``xi_dot = omega_z + xi_s s_dot + xi_n n_dot`` (16). ``e_zg`` is the inertial downward unit
    vector (gravity direction) in Darboux components.
    """

    d_s: Any
    d_n: Any
    d_ss: Any
    d_sn: Any
    d_nn: Any
    e_m: Any
    I11: Any
    I12: Any
    I22: Any
    II11: Any
    II12: Any
    II22: Any
    norm_s: Any
    norm_n: Any
    xi_offset: Any
    chi_s: Any
    chi_n: Any
    xi_s: Any
    xi_n: Any
    e_zg: Any
    camber: Camber
    approximation: str = "exact"

    @property
    def I(self) -> Any:  # noqa: E743 (the paper's symbol)
        return ca.blockcat([[self.I11, self.I12], [self.I12, self.I22]])

    @property
    def II(self) -> Any:
        return ca.blockcat([[self.II11, self.II12], [self.II12, self.II22]])


def gravity_direction(d: dict[str, Any]) -> Any:
    """Inertial ``e_z^g`` (downward) in Darboux components: third row of R, eq. (3)."""
    mu, phi = d["mu"], d["phi"]
    return ca.vertcat(-ca.sin(mu), ca.cos(mu) * ca.sin(phi), ca.cos(mu) * ca.cos(phi))


def exact_geometry(q: Any, n: Any) -> Geometry:
    """All surface quantities at ``(s, n)`` from the local data ``q(s)``, exactly (no neglected terms)."""
    d = unpack(q)
    Ox, Oy, Oz = d["Omega_x"], d["Omega_y"], d["Omega_z"]
    dOx, dOy, dOz = d["dOmega_x"], d["dOmega_y"], d["dOmega_z"]
    c = camber(d, n)
    m = c.m
    omega = ca.vertcat(Ox, Oy, Oz)
    d_s = ca.vertcat(1 - n * Oz + m * Oy, -m * Ox, n * Ox + c.m_s)  # eq. (29) exact
    d_n = ca.vertcat(0, 1, c.m_n)  # eq. (30)
    d_s_ds = ca.vertcat(-n * dOz + c.m_s * Oy + m * dOy, -c.m_s * Ox - m * dOx, n * dOx + c.m_ss)
    d_ss = d_s_ds + cross(omega, d_s)  # eq. (31) exact
    d_sn = ca.vertcat(Oy * c.m_n - Oz, -Ox * c.m_n, Ox + c.m_sn)  # eq. (32) exact
    d_nn = ca.vertcat(0, 0, c.m_nn)  # eq. (33) exact
    normal = cross(d_s, d_n)
    e_m = normal / ca.sqrt(dot(normal, normal))  # eq. (8)
    I11, I12, I22 = dot(d_s, d_s), dot(d_s, d_n), dot(d_n, d_n)  # eq. (21)
    norm_s, norm_n = ca.sqrt(I11), ca.sqrt(I22)
    area = ca.sqrt(I11 * I22 - I12 * I12)  # |d_s x d_n|
    return Geometry(
        d_s=d_s,
        d_n=d_n,
        d_ss=d_ss,
        d_sn=d_sn,
        d_nn=d_nn,
        e_m=e_m,
        I11=I11,
        I12=I12,
        I22=I22,
        II11=dot(e_m, d_ss),  # eq. (27)
        II12=dot(e_m, d_sn),
        II22=dot(e_m, d_nn),
        norm_s=norm_s,
        norm_n=norm_n,
        xi_offset=ca.atan2(I12, area),  # eq. (14): pi/2 - arccos(I12 / (|d_s| |d_n|))
        chi_s=dot(cross(d_ss, d_s), e_m) / I11,  # eq. (15)
        chi_n=dot(cross(d_sn, d_s), e_m) / I11,
        xi_s=dot(cross(d_sn, d_n), e_m) / I22,  # eq. (16)
        xi_n=dot(cross(d_nn, d_n), e_m) / I22,
        e_zg=gravity_direction(d),
        camber=c,
        approximation="exact",
    )


@attrs.frozen
class Kinematics:
    """Eq. (23), (28), (14), (15)/(16) at one state.

    ``s_dot`` (m/s), ``n_dot`` (m/s), ``chi_dot_minus_omega_z`` (rad/s: chi_dot = omega_z + this),
    ``xi_dot_minus_omega_z`` (rad/s), ``omega_x``, ``omega_y`` (rad/s, body roll and pitch rates
    imposed by the road), ``xi`` (rad).
    """

    s_dot: Any
    n_dot: Any
    chi_dot_minus_omega_z: Any
    xi_dot_minus_omega_z: Any
    omega_x: Any
    omega_y: Any
    xi: Any


def body_axes(geo: Geometry, chi: Any) -> tuple[Any, Any, Any]:
    """Body ``e_x, e_y, e_z`` (forward, right, down) in Darboux components, eqs. (9), (12)."""
    t_hat = geo.d_s / geo.norm_s
    b_hat = cross(geo.e_m, t_hat)
    c, s = ca.cos(chi), ca.sin(chi)
    return c * t_hat + s * b_hat, -s * t_hat + c * b_hat, geo.e_m


def kinematics(geo: Geometry, chi: Any, u: Any, v: Any) -> Kinematics:
    """Parametric rates from body velocities: eqs. (14), (22), (23), (15), (16), (28)."""
    xi = chi + geo.xi_offset  # eq. (14)
    J11, J12 = ca.cos(chi) * geo.norm_s, -ca.sin(chi) * geo.norm_s  # eq. (22)
    J21, J22 = ca.sin(xi) * geo.norm_n, ca.cos(xi) * geo.norm_n
    ju = J11 * u + J12 * v
    jv = J21 * u + J22 * v
    detI = geo.I11 * geo.I22 - geo.I12 * geo.I12
    s_dot = (geo.I22 * ju - geo.I12 * jv) / detI  # eq. (23)
    n_dot = (geo.I11 * jv - geo.I12 * ju) / detI
    r1 = geo.II11 * s_dot + geo.II12 * n_dot  # eq. (26)/(28): J [-wy, wx] = II [s_dot, n_dot]
    r2 = geo.II12 * s_dot + geo.II22 * n_dot
    detJ = J11 * J22 - J12 * J21
    minus_wy = (J22 * r1 - J12 * r2) / detJ
    wx = (J11 * r2 - J21 * r1) / detJ
    return Kinematics(
        s_dot=s_dot,
        n_dot=n_dot,
        chi_dot_minus_omega_z=geo.chi_s * s_dot + geo.chi_n * n_dot,  # eq. (15)
        xi_dot_minus_omega_z=geo.xi_s * s_dot + geo.xi_n * n_dot,  # eq. (16)
        omega_x=wx,
        omega_y=-minus_wy,
        xi=xi,
    )


@attrs.frozen
class Gravity:
    """Gravity per unit mass in body axes (m/s^2): x forward, y right, z down (G_z = +g when level)."""

    G_x: Any
    G_y: Any
    G_z: Any


def gravity(geo: Geometry, chi: Any, g: Any = 9.81) -> Gravity:
    """Section 4 gravity projections per unit mass.

    Exact: the body-axis components of ``g e_z^g``; its tangent-plane part is G_perp. With
    ``approximation == "paper"`` the printed G_perp (projections on d_s and d_n added as if they
    were orthogonal) is used for G_x, G_y. ``G_z = g e_z^g . e_z^b`` in both (the paper prints
    ``e_m . e_z^b``, which would be 1: a typo).
    """
    e_x, e_y, e_z = body_axes(geo, chi)
    ezg = geo.e_zg
    if geo.approximation == "paper":
        g_perp = g * (dot(ezg, geo.d_s) * geo.d_s / geo.I11 + dot(ezg, geo.d_n) * geo.d_n / geo.I22)
        return Gravity(G_x=dot(g_perp, e_x), G_y=dot(g_perp, e_y), G_z=g * dot(ezg, e_z))
    return Gravity(G_x=g * dot(ezg, e_x), G_y=g * dot(ezg, e_y), G_z=g * dot(ezg, e_z))
