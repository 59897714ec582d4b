"""Load-dependent combined-slip tyre of Perantoni & Limebeer (2014), the paper's ref. [31].

Symbols (MODEL_NOTES §2; Table A3 of the paper):

==========  ==========================================  =====
symbol      meaning                                     units
==========  ==========================================  =====
F_z1, F_z2  reference loads (signed, negative)          N
mu_x, mu_y  peak friction coefficients                  -
kappa_max   slip ratio at the longitudinal peak         -
alpha_max   slip angle at the lateral peak              rad
Q_x, Q_y    shape factors                               -
==========  ==========================================  =====

Each of ``mu_x, mu_y, kappa_max, alpha_max`` is linear in load through its two table points.
With ``kn = kappa/kappa_max``, ``an = alpha/alpha_max``, ``rho = sqrt(kn^2 + an^2 + eps)``,
``S = tan(pi / (2 Q))``::

    F_x = mu_x |F_z| (kn/rho) sin(Q_x atan(S_x rho))
    F_y = mu_y |F_z| (an/rho) sin(Q_y atan(S_y rho))

so the pure-slip peak sits at ``rho = 1`` (``kappa = kappa_max`` or ``alpha = alpha_max``) and
equals ``mu |F_z|``. MODEL_NOTES §2 prints ``S = pi / (2 atan(Q))``; with that shape factor the
curve peaks at ``rho = tan(pi/(2Q)) / S`` (1.08 for ``Q = 1.5``), not at the table's peak slip,
contradicting the property the notes state. ``S = tan(pi/(2Q))`` is the value that makes
``Q atan(S) = pi/2``, i.e. puts the peak exactly at the tabulated slip, so we use it (needs
``Q > 1``). ``eps`` removes the kink at zero slip. The
linear laws extrapolate beyond ``F_z2`` (right-hand tyres in the turns do), so the friction
coefficients and peak slips are kept above smooth floors (``mu_floor``, ``slip_floor``).
Sign convention: with ``alpha = -atan(v_y / v_x)`` a positive slip angle gives a positive
(rightward) lateral force.
"""

from __future__ import annotations

import math
from typing import Any

import attrs
import casadi as ca

from racesim.core.params import quantity
from racesim.core.smooth import smooth_abs, smooth_max
from racesim.tyres.base import Tyre, TyreForces


@attrs.frozen
class PerantoniParams:
    """Parameters of one tyre (one column of Table A3, plus its wheel radius from Table A2)."""

    radius: float = quantity("m", "rolling radius R_ij (Table A2)", default=0.36, lower=0.05, upper=2.0)
    fz1: float = quantity("N", "first reference load F_z1 (negative)", default=-5000.0, upper=0.0, upper_open=True)
    fz2: float = quantity("N", "second reference load F_z2 (negative)", default=-10000.0, upper=0.0, upper_open=True)
    mu_x1: float = quantity("-", "longitudinal peak friction at F_z1", default=1.0, lower=0.0, lower_open=True)
    mu_x2: float = quantity("-", "longitudinal peak friction at F_z2", default=1.0, lower=0.0, lower_open=True)
    kappa1: float = quantity("-", "peak slip ratio at F_z1", default=0.05, lower=0.0, lower_open=True, upper=1.0)
    kappa2: float = quantity("-", "peak slip ratio at F_z2", default=0.05, lower=0.0, lower_open=True, upper=1.0)
    mu_y1: float = quantity("-", "lateral peak friction at F_z1", default=1.0, lower=0.0, lower_open=True)
    mu_y2: float = quantity("-", "lateral peak friction at F_z2", default=1.0, lower=0.0, lower_open=True)
    alpha1: float = quantity(
        "rad", "peak slip angle at F_z1", default=0.06, lower=0.0, lower_open=True, upper=1.0, angle=True
    )
    alpha2: float = quantity(
        "rad", "peak slip angle at F_z2", default=0.06, lower=0.0, lower_open=True, upper=1.0, angle=True
    )
    q_x: float = quantity("-", "longitudinal shape factor Q_x", default=1.5, lower=1.0, lower_open=True, upper=10.0)
    q_y: float = quantity("-", "lateral shape factor Q_y", default=1.5, lower=1.0, lower_open=True, upper=10.0)
    mu_floor: float = quantity("-", "smooth lower floor on extrapolated friction", default=0.1, lower=0.0)
    slip_floor: float = quantity("-", "smooth lower floor on extrapolated peak slips", default=0.005, lower=0.0)
    eps: float = quantity("-", "regularisation of rho at zero slip", default=1e-8, lower=0.0, lower_open=True)

    def __attrs_post_init__(self) -> None:
        if self.fz1 == self.fz2:
            raise ValueError("fz1 and fz2 must differ")


def _linear_in_load(fz: Any, fz1: Any, fz2: Any, y1: Any, y2: Any) -> Any:
    return y1 + (fz - fz1) * (y2 - y1) / (fz2 - fz1)


class PerantoniTyre(Tyre):
    """The paper's tyre (ref. [31]); registry key ``perantoni``."""

    key = "perantoni"
    Params = PerantoniParams

    def coefficients(self, fz: Any) -> dict[str, Any]:
        """Load-dependent ``mu_x, mu_y, kappa_max, alpha_max`` (with their smooth floors)."""
        p = self.params
        floor_mu, floor_slip = p.mu_floor, p.slip_floor
        soft = 1e-3
        return {
            "mu_x": smooth_max(_linear_in_load(fz, p.fz1, p.fz2, p.mu_x1, p.mu_x2), floor_mu, soft),
            "mu_y": smooth_max(_linear_in_load(fz, p.fz1, p.fz2, p.mu_y1, p.mu_y2), floor_mu, soft),
            "kappa_max": smooth_max(_linear_in_load(fz, p.fz1, p.fz2, p.kappa1, p.kappa2), floor_slip, 1e-4),
            "alpha_max": smooth_max(_linear_in_load(fz, p.fz1, p.fz2, p.alpha1, p.alpha2), floor_slip, 1e-4),
        }

    def forces(self, kappa: Any, alpha: Any, fz: Any) -> TyreForces:
        p = self.params
        c = self.coefficients(fz)
        load = smooth_abs(fz, 1e-3)
        kn = kappa / c["kappa_max"]
        an = alpha / c["alpha_max"]
        rho = ca.sqrt(kn * kn + an * an + p.eps)
        s_x = ca.tan(math.pi / (2 * p.q_x))
        s_y = ca.tan(math.pi / (2 * p.q_y))
        fx = c["mu_x"] * load * (kn / rho) * ca.sin(p.q_x * ca.atan(s_x * rho))
        fy = c["mu_y"] * load * (an / rho) * ca.sin(p.q_y * ca.atan(s_y * rho))
        return TyreForces(fx=fx, fy=fy)
