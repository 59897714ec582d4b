"""Polynomial aero map of the paper's Appendix 3: six coefficients, each cubic in four variables.

Symbols:

==============  ==============================================================  =======
symbol          meaning                                                         units
==============  ==============================================================  =======
f_rh            front ride height: height of the splitter point P5              m
r_rh            rear ride height: mean height of P3 and P4                      m
phi             chassis roll (positive: right side down, A14)                   rad
beta            side-slip, ``atan(v/u)`` (positive: velocity right of heading)  rad
CD_x, CD_y,     force coefficients (``CD_x < 0`` drag, ``CD_z < 0`` downforce)  -
CD_z
CM_x, CM_y,     moment coefficients, referred to ``M_arm``                      -
CM_z
rho, A_f,       air density, frontal area, moment arm (Table A2)                kg/m^3,
M_arm                                                                           m^2, m
c_i, s_i        input offsets and scales (normalisation)                        as x_i
==============  ==============================================================  =======

Each coefficient is ``C(x) = sum_k p_k z^{a_k}`` over the 35 monomials of degree <= 3 in the
**normalised** inputs ``z_i = (x_i - c_i) / s_i`` with ``x = (f_rh, r_rh, phi, beta)``. The
offsets ``c`` and scales ``s`` are stored with the coefficients, so evaluation reproduces the
fit exactly; the fitter (:mod:`racesim.aero.fit`) sets ``c`` to the middle of the data range
and ``s`` to its half-width, so ``c_i +- s_i`` is the range the map was fitted on (outside it
the cubic extrapolates).

Monomial order (:func:`exponents`), as (A1) lists them, ``[1, x1, x2, ..., x_n^d]``: graded
by total degree ``|a|`` ascending, and within one degree in **descending lexicographic order**
(``x^a`` before ``x^b`` when ``x^a >_lex x^b``, i.e. the leftmost non-zero entry of ``a - b`` is
positive). For four variables and degree 3 this gives ``1; x1, x2, x3, x4; x1^2, x1 x2, x1 x3,
x1 x4, x2^2, x2 x3, x2 x4, x3^2, x3 x4, x4^2; x1^3, x1^2 x2, ..., x4^3`` (35 terms).

Forces and moments (A7)-(A12), with ``q = rho A_f u^2 / 2``: ``F_a = q CD``, ``M_a = q CM M_arm``.
Moments use the sign convention of the paper's moment equations (44)-(46), into which they enter
with a plus sign.
"""

from __future__ import annotations

import itertools
import math
from functools import cache
from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.aero.base import Aero, AeroCoefficients, AeroLoads
from racesim.core.component import PathConstraint
from racesim.core.params import quantity, vector

#: Names of the six coefficients, in storage order.
COEFFICIENTS: tuple[str, ...] = ("cd_x", "cd_y", "cd_z", "cm_x", "cm_y", "cm_z")
#: Names of the four inputs, in monomial order.
INPUTS: tuple[str, ...] = ("front_ride_height", "rear_ride_height", "roll", "sideslip")
#: Number of variables and degree of the paper's map.
N_VARIABLES, DEGREE = 4, 3


@cache
def exponents(n: int = N_VARIABLES, d: int = DEGREE) -> tuple[tuple[int, ...], ...]:
    """Exponent tuples of all monomials of degree <= ``d`` in ``n`` variables, in the order above.

    Their number is ``(n + d)! / (n! d!)`` (35 for n = 4, d = 3).
    """
    out: list[tuple[int, ...]] = []
    for degree in range(d + 1):
        same = [a for a in itertools.product(range(degree + 1), repeat=n) if sum(a) == degree]
        out.extend(sorted(same, reverse=True))  # Python tuple order is lexicographic
    return tuple(out)


def monomials(z: Any, n: int = N_VARIABLES, d: int = DEGREE) -> list[Any]:
    """The monomials ``z^a`` (floats or CasADi symbols) for the inputs ``z[0..n-1]``."""
    powers = [[1.0, z[i]] + [None] * (d - 1) for i in range(n)]
    for i in range(n):
        for k in range(2, d + 1):
            powers[i][k] = powers[i][k - 1] * z[i]
    out = []
    for a in exponents(n, d):
        term: Any = 1.0
        for i, ai in enumerate(a):
            if ai:
                term = term * powers[i][ai]
        out.append(term)
    return out


def design_matrix(z: np.ndarray, n: int = N_VARIABLES, d: int = DEGREE) -> np.ndarray:
    """``Phi`` of (A2): one row of monomials per sample of the (normalised) inputs ``z`` (k x n)."""
    z = np.asarray(z, dtype=float)
    cols = [np.prod([z[:, i] ** ai for i, ai in enumerate(a)], axis=0) for a in exponents(n, d)]
    return np.column_stack(cols)


_Q = len(exponents())


@attrs.frozen
class PolynomialAeroParams:
    """Table A2 aero data, the input normalisation and 35 monomial coefficients per aero coefficient."""

    cd_x: tuple[float, ...] = vector("-", "CD_x monomial coefficients (drag, negative)", length=_Q)
    cd_y: tuple[float, ...] = vector("-", "CD_y monomial coefficients (side force)", length=_Q)
    cd_z: tuple[float, ...] = vector("-", "CD_z monomial coefficients (downforce, negative)", length=_Q)
    cm_x: tuple[float, ...] = vector("-", "CM_x monomial coefficients (roll moment)", length=_Q)
    cm_y: tuple[float, ...] = vector("-", "CM_y monomial coefficients (pitch moment)", length=_Q)
    cm_z: tuple[float, ...] = vector("-", "CM_z monomial coefficients (yaw moment)", length=_Q)
    rho: float = quantity("kg/m^3", "air density rho (Table A2)", default=1.156, lower=0.0, lower_open=True)
    area: float = quantity("m^2", "frontal area A_f (Table A2)", default=2.24, lower=0.0, lower_open=True)
    moment_arm: float = quantity("m", "aerodynamic moment arm M_arm (Table A2)", default=2.794, lower=0.0)
    input_offset: tuple[float, ...] = vector(
        "m, m, rad, rad", "normalisation offsets c of (f_rh, r_rh, roll, side-slip)", length=4, default=(0, 0, 0, 0)
    )
    input_scale: tuple[float, ...] = vector(
        "m, m, rad, rad", "normalisation scales s of (f_rh, r_rh, roll, side-slip)", length=4, default=(1, 1, 1, 1)
    )
    fit_rms: tuple[float, ...] = vector(
        "-", "RMS fit error of each coefficient, ||e||_2/sqrt(k) with (A6) (informational)", length=6,
        default=(0, 0, 0, 0, 0, 0),
    )  # fmt: skip
    fit_samples: float = quantity("-", "number of wind-tunnel samples k of the fit (informational)", default=0, lower=0)
    min_front_ride_height: float = quantity(
        "m",
        "lowest splitter height (P5) the lap problem allows, a path constraint: 0 is the road; the shipped car"
        " uses the wind tunnel's lowest sample, below which the fitted polynomial extrapolates",
        default=0.0,
    )

    extrapolation: float = quantity(
        "-",
        "how far beyond the fitted side-slip range the map follows its polynomial, as a fraction of the range's "
        "half-width: the normalised side-slip levels off smoothly (C2) at most this far outside [-1, 1], so the "
        "map never extrapolates its side force far from its data (inf: the raw polynomial everywhere)",
        default=0.25,
        lower=0.0,
        lower_open=True,
    )

    def __attrs_post_init__(self) -> None:
        if any(s <= 0 for s in self.input_scale):
            raise ValueError("input_scale entries must be positive")


def level_off(z: Any, margin: Any) -> Any:
    """``z`` inside ``[-1, 1]``; beyond it ``sign(z) (1 + margin tanh((|z| - 1) / margin))``.

    Value, slope and curvature are continuous at ``|z| = 1`` (C2), and the result never leaves
    ``[-1 - margin, 1 + margin]``: a normalised map input past its data levels off instead of driving
    the polynomial further out. The synthetic map's side force grows with the cube of the side-slip
    (``racesim/aero/synthetic.py``): extrapolated from its +-4 deg data to 15 deg it gave 4 kN of
    cornering force at 60 m/s, and road-course laps "drifted" the car to use it (rear tyres at four
    times their peak slip angle). An infinite ``margin`` returns ``z``.
    """
    if isinstance(margin, (int, float)) and math.isinf(margin):
        return z
    over = ca.fmax(ca.fabs(z) - 1.0, 0.0)
    return ca.if_else(ca.fabs(z) <= 1.0, z, ca.sign(z) * (1.0 + margin * ca.tanh(over / margin)))


class PolynomialAero(Aero):
    """The paper's polynomial aero map; registry key ``polynomial``."""

    key = "polynomial"
    Params = PolynomialAeroParams

    def normalised_inputs(self, front_ride_height: Any, rear_ride_height: Any, roll: Any, sideslip: Any) -> list[Any]:
        """``z_i = (x_i - c_i) / s_i``."""
        p = self.params
        x = (front_ride_height, rear_ride_height, roll, sideslip)
        return [(x[i] - p.input_offset[i]) / p.input_scale[i] for i in range(4)]

    def coefficients(self, front_ride_height: Any, rear_ride_height: Any, roll: Any, sideslip: Any) -> AeroCoefficients:
        """(A1)-(A6) at the normalised inputs, the side-slip levelled off beyond its data range (``extrapolation``).

        Only the side-slip: the ride heights have the splitter constraint in the lap problem and follow the
        loads in the simulator, whose Newton iterations on the loads lost convergence in a slide when the
        ride-height inputs levelled off too (tests/sim/test_sim.py).
        """
        p = self.params
        z = self.normalised_inputs(front_ride_height, rear_ride_height, roll, sideslip)
        terms = monomials([*z[:3], level_off(z[3], p.extrapolation)])
        values = {}
        for name in COEFFICIENTS:
            c = getattr(p, name)
            total: Any = 0.0
            for ck, term in zip(c, terms):
                total = total + ck * term
            values[name] = total
        return AeroCoefficients(**values)

    def loads(self, speed: Any, front_ride_height: Any, rear_ride_height: Any, roll: Any, sideslip: Any) -> AeroLoads:
        p = self.params
        c = self.coefficients(front_ride_height, rear_ride_height, roll, sideslip)
        q = 0.5 * p.rho * p.area * speed * speed
        return AeroLoads(
            f_ax=q * c.cd_x,  # (A7)
            f_ay=q * c.cd_y,  # (A8)
            f_az=q * c.cd_z,  # (A9)
            m_ax=q * c.cm_x * p.moment_arm,  # (A10)
            m_ay=q * c.cm_y * p.moment_arm,  # (A11)
            m_az=q * c.cm_z * p.moment_arm,  # (A12)
            coefficients=c,
        )

    def constraints(
        self, front_ride_height: Any, rear_ride_height: Any, roll: Any, sideslip: Any
    ) -> list[PathConstraint]:
        """``f_rh - min_front_ride_height >= 0``: the splitter stays above the road / inside the map."""
        clearance = front_ride_height - self.params.min_front_ride_height
        return [PathConstraint("splitter_clearance", clearance, 0.0, float("inf"), 0.01)]

    def fit_range(self) -> list[tuple[float, float]]:
        """``(c_i - s_i, c_i + s_i)`` per input: the data range of a map made by the fitter."""
        p = self.params
        return [
            (float(p.input_offset[i] - p.input_scale[i]), float(p.input_offset[i] + p.input_scale[i])) for i in range(4)
        ]


def ca_function(aero: Aero) -> ca.Function:
    """``aero_loads(u, f_rh, r_rh, phi, beta) -> [F_ax, F_ay, F_az, M_ax, M_ay, M_az]`` as a CasADi Function."""
    u, f, r, phi, beta = (ca.SX.sym(n) for n in ("u", "f_rh", "r_rh", "phi", "beta"))
    ld = aero.loads(u, f, r, phi, beta)
    out = ca.vertcat(ld.f_ax, ld.f_ay, ld.f_az, ld.m_ax, ld.m_ay, ld.m_az)
    return ca.Function("aero_loads", [u, f, r, phi, beta], [out], ["u", "f_rh", "r_rh", "phi", "beta"], ["loads"])
