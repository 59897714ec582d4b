"""A road surface around a closed circuit built from centre-line Euler angles and camber coefficients.

:class:`RoadSurface` implements the whole :class:`~racesim.surfaces.base.Surface` interface from
grid data (its ``Params``): the centre line ``theta, mu, phi`` (eq. 3), the half-widths and the
coefficients ``a_2..a_4`` of ``m(s, n)`` (eq. 40), all on one periodic quintic spline. The flat
ribbon and the variable-camber surface are thin subclasses (:mod:`racesim.surfaces.ribbon`,
:mod:`racesim.surfaces.camber`). Conventions: see :mod:`racesim.surfaces.base`.
"""

from __future__ import annotations

import math
from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.core.errors import ConfigError
from racesim.core.params import quantity, vector
from racesim.surfaces.base import Surface
from racesim.surfaces.centreline import CentreLine
from racesim.surfaces.geometry import Geometry, Gravity, Kinematics, exact_geometry, gravity, kinematics
from racesim.surfaces.local_data import LOCAL_DATA, LOCAL_DATA_NAMES, NQ
from racesim.surfaces.paper import paper_geometry

APPROXIMATIONS = ("exact", "paper")
_GRID_KEYS = ("theta", "mu", "phi", "half_width_left", "half_width_right")
_CAMBER_KEYS = ("a2", "a3", "a4")


@attrs.frozen(kw_only=True)
class RibbonParams:
    """Grid data of a closed circuit (all lists the length of ``s``; SI units, radians)."""

    length: float = quantity("m", "centre-line length of the lap L", lower=0.0, lower_open=True)
    s: tuple[float, ...] = vector("m", "grid: s_0 = 0 < s_1 < ... < s_{N-1} < L (the lap closes at L)")
    theta: tuple[float, ...] = vector("rad", "centre-line yaw angle theta(s), eq. (3), unwrapped")
    mu: tuple[float, ...] = vector("rad", "centre-line inclination mu(s), eq. (3), positive climbing")
    phi: tuple[float, ...] = vector("rad", "centre-line camber angle phi(s), eq. (3)")
    half_width_left: tuple[float, ...] = vector("m", "centre line to left boundary (n = -w_l)")
    half_width_right: tuple[float, ...] = vector("m", "centre line to right boundary (n = +w_r)")
    turns: float = quantity(
        "",
        "whole turns theta winds by over the lap: -1 anticlockwise, +1 clockwise, 0 a figure of eight "
        "(the lap crosses itself on a bridge)",
        default=-1.0,
    )
    origin: tuple[float, ...] = vector("m", "x_C(0), inertial x, y, z (z down)", length=3, default=(0.0, 0.0, 0.0))
    approximation: str = attrs.field(default="exact", validator=attrs.validators.in_(APPROXIMATIONS))


@attrs.frozen(kw_only=True)
class CamberParams(RibbonParams):
    """:class:`RibbonParams` plus the camber coefficients of eq. (40) on the same grid."""

    a2: tuple[float, ...] = vector("1/m", "m(s, n) coefficient of n^2, eq. (40)")
    a3: tuple[float, ...] = vector("1/m^2", "m(s, n) coefficient of n^3, eq. (40)")
    a4: tuple[float, ...] = vector("1/m^3", "m(s, n) coefficient of n^4, eq. (40)")


def check_grid(p: Any, file: str | None = None, key: str = "") -> None:
    """Raise ConfigError (naming file and key) for an inconsistent grid."""
    pre = f"{key}." if key else ""
    s = np.asarray(p.s, float)
    if len(s) < 8:
        raise ConfigError("grid too short", file=file, key=pre + "s", expected="at least 8 points", found=len(s))
    if s[0] != 0.0:
        raise ConfigError("grid must start at 0", file=file, key=pre + "s", expected="s[0] = 0", found=s[0])
    if np.any(np.diff(s) <= 0):
        i = int(np.argmax(np.diff(s) <= 0)) + 1
        raise ConfigError("grid not strictly increasing", file=file, key=f"{pre}s[{i}]", found=float(s[i]))
    if s[-1] >= p.length:
        raise ConfigError(
            "grid must end before the lap length (the lap closes at L)",
            file=file,
            key=pre + "s",
            expected=f"s[-1] < length = {p.length}",
            found=float(s[-1]),
        )
    keys = _GRID_KEYS + (_CAMBER_KEYS if isinstance(p, CamberParams) else ())
    for k in keys:
        values = np.asarray(getattr(p, k), float)
        if len(values) != len(s):
            raise ConfigError(
                "grid length mismatch", file=file, key=pre + k, expected=f"{len(s)} values (as s)", found=len(values)
            )
    for k in ("half_width_left", "half_width_right"):
        w = np.asarray(getattr(p, k), float)
        if np.any(w <= 0):
            i = int(np.argmax(w <= 0))
            raise ConfigError("half-width must be positive", file=file, key=f"{pre}{k}[{i}]", found=float(w[i]))
    check_turns(np.asarray(p.theta, float), p.turns, file, pre + "turns")


#: Largest heading change over the grid's closing interval (theta[-1] to theta(L)), rad: a grid
#: step turns the heading by far less, so a larger change is a ``turns`` that is not the grid's.
MAX_CLOSING_TURN = math.pi / 2


def grid_turns(theta: np.ndarray) -> int:
    """The whole turns an unwrapped heading grid ``theta`` (rad) winds by, closing with its smallest last step."""
    last = math.remainder(float(theta[0] - theta[-1]), 2 * math.pi)
    return round(float(theta[-1] - theta[0] + last) / (2 * math.pi))


def check_turns(theta: np.ndarray, turns: float, file: str | None, key: str) -> None:
    """ConfigError unless ``turns`` is a whole number and the winding of the grid ``theta`` (rad)."""
    if not math.isfinite(turns) or abs(turns - round(turns)) > 1e-9:
        raise ConfigError(
            "the heading must wind by a whole number of turns over a closed lap",
            file=file,
            key=key,
            expected="a whole number: -1 anticlockwise, +1 clockwise, 0 a figure of eight",
            found=turns,
        )
    closing = float(theta[0] + 2 * math.pi * turns - theta[-1])
    if abs(closing) > MAX_CLOSING_TURN:
        raise ConfigError(
            "the heading grid does not wind by 'turns'",
            file=file,
            key=key,
            expected=f"{grid_turns(theta)} (theta[0] + 2 pi turns within {MAX_CLOSING_TURN:.2f} rad of theta[-1])",
            found=turns,
        )


def winding_sense(turns: float) -> str:
    """Words for a winding of ``turns``: anticlockwise (-1), clockwise (+1), figure of eight (0), ..."""
    n = round(turns)
    if n == 0:
        return "figure of eight: the lap crosses itself"
    sense = "anticlockwise" if n < 0 else "clockwise"
    return sense if abs(n) == 1 else f"{sense}, {abs(n)} times round"


class RoadSurface(Surface):
    """Surface from grid data; ``m(s, n) = sum a_j n^j`` with ``a_j = 0`` unless the params carry them."""

    Params = RibbonParams
    #: Closure tolerance of the centre line, m (position) — a file failing it is not a circuit.
    CLOSURE_TOL = 0.01

    def __init__(self, params: Any = None, *, file: str | None = None, key: str = "") -> None:
        super().__init__(params)
        p = self.params
        check_grid(p, file, key)
        s = np.asarray(p.s, float)
        zeros = np.zeros_like(s)
        camber = [np.asarray(getattr(p, k), float) if hasattr(p, k) else zeros for k in _CAMBER_KEYS]
        channels = np.column_stack([p.half_width_left, p.half_width_right, *camber])
        self.centre = CentreLine(s, p.theta, p.mu, p.phi, p.length, p.turns, np.asarray(p.origin), channels)
        gap = float(np.linalg.norm(self.centre.closure_error()))
        if gap > self.CLOSURE_TOL:
            raise ConfigError(
                "the centre line does not close",
                file=file,
                key=f"{key}.theta" if key else "theta",
                expected=f"x_C(L) = x_C(0) within {self.CLOSURE_TOL} m",
                found=f"a gap of {gap:.3f} m",
                has_found=True,
            )
        self._fn: dict[str, ca.Function] = {}

    @classmethod
    def from_mapping(cls, data: Any, *, file: str | None = None, key: str = "", ignore: tuple[str, ...] = ("model",)):
        from racesim.core import params as _params

        return cls(_params.from_mapping(cls.Params, data, file=file, key=key, ignore=ignore), file=file, key=key)

    # --- Surface abstract methods -----------------------------------------------
    @property
    def length(self) -> float:
        return float(self.params.length)

    @property
    def approximation(self) -> str:
        return self.params.approximation

    def half_width_left(self, s: Any) -> Any:
        return self._channel(s, 3)

    def half_width_right(self, s: Any) -> Any:
        return self._channel(s, 4)

    def _channel(self, s: Any, i: int) -> Any:
        if isinstance(s, (ca.SX, ca.MX)):
            return self.centre.spline.symbolic(s)[i]
        return self.centre.spline(s)[..., i]

    def point(self, s: Any, n: Any) -> Any:
        """``x_P(s, n)`` (eq. 7) in inertial axes (z down): (N, 3) numpy for numeric ``s, n``."""
        return self.position(s, n)

    # --- local data ---------------------------------------------------------------
    @property
    def local_data_names(self) -> tuple[str, ...]:
        return LOCAL_DATA_NAMES

    @property
    def local_data_layout(self):
        return LOCAL_DATA

    def _q_rows(self, E: Any, E1: Any, E2: Any) -> Any:
        omega, domega, mu, phi = self.centre.derived(E, E1, E2)
        rows = [*omega, *domega, mu, phi, E[5, :], E[6, :], E[7, :], E1[5, :], E1[6, :], E1[7, :]]
        rows += [E2[5, :], E2[6, :], E2[7, :], E[3, :], E[4, :]]
        return ca.vertcat(*rows)

    def local_data(self, s: Any) -> Any:
        """``q(s)`` (NQ x 1; layout :data:`~racesim.surfaces.local_data.LOCAL_DATA`): DM for numeric s, MX for MX s."""
        if isinstance(s, (ca.SX, ca.MX)):
            spl = self.centre.spline
            return self._q_rows(spl.symbolic(s, 0), spl.symbolic(s, 1), spl.symbolic(s, 2))
        s_arr = np.atleast_1d(np.asarray(s, float).ravel())
        if isinstance(s, ca.DM):
            s_arr = np.asarray(s).ravel()
        return ca.DM(self.local_data_grid(s_arr))

    def local_data_grid(self, s: Any) -> np.ndarray:
        """``q`` at every entry of a numeric ``s`` array: numpy (NQ, len(s))."""
        s = np.atleast_1d(np.asarray(s, float).ravel())
        spl = self.centre.spline
        E, E1, E2 = (ca.DM(spl(s, k).T) for k in range(3))
        out = np.asarray(self._q_rows(E, E1, E2), float)
        return out.reshape(NQ, len(s))

    # --- geometry -------------------------------------------------------------------
    def geometry(self, q: Any, n: Any) -> Geometry:
        """All surface quantities at lateral offset ``n`` from ``q(s)`` (exact or the paper's forms)."""
        if self.params.approximation == "paper":
            return paper_geometry(q, n)
        return exact_geometry(q, n)

    def kinematics(self, q: Any, n: Any, chi: Any, u: Any, v: Any) -> Kinematics:
        """Eqs. (14), (15), (16), (23), (28): ``s_dot, n_dot, chi_dot - omega_z, xi_dot - omega_z, omega_x, omega_y, xi``."""
        return kinematics(self.geometry(q, n), chi, u, v)

    def gravity(self, q: Any, n: Any, chi: Any, g: Any = 9.81) -> Gravity:
        """Gravity per unit mass in body axes (x forward, y right, z down), m/s^2; level road: (0, 0, +g)."""
        return gravity(self.geometry(q, n), chi, g)

    # --- numeric 3D output ----------------------------------------------------------
    def frame(self, s: Any) -> np.ndarray:
        """Darboux frame at numeric ``s``: (N, 3, 3), columns t, n, m (inertial axes, z down)."""
        return self.centre.frame(s)

    def camber_height(self, s: Any, n: Any) -> np.ndarray:
        """``m(s, n)`` of eq. (40), m (positive = below the tangent plane, m points down)."""
        s, n = np.broadcast_arrays(np.atleast_1d(np.asarray(s, float)), np.atleast_1d(np.asarray(n, float)))
        E = self.centre.spline(s.ravel())
        nn = n.ravel()
        return (nn**2 * (E[:, 5] + nn * (E[:, 6] + nn * E[:, 7]))).reshape(s.shape)

    def position(self, s: Any, n: Any) -> np.ndarray:
        """``x_P(s, n) = x_C + n n + m m`` (eq. 7), inertial axes with z down: (N, 3)."""
        s, n = np.broadcast_arrays(np.atleast_1d(np.asarray(s, float)), np.atleast_1d(np.asarray(n, float)))
        s, n = s.ravel(), n.ravel()
        R = self.frame(s)
        m = self.camber_height(s, n)
        return self.centre.position(s) + n[:, None] * R[:, :, 1] + m[:, None] * R[:, :, 2]

    def closure_error(self) -> np.ndarray:
        return self.centre.closure_error()

    # --- CasADi functions -----------------------------------------------------------
    def geometry_function(self) -> ca.Function:
        """SX Function ``(q, n) -> [d_s, d_n, d_ss, d_sn, d_nn, e_m, I(3), II(3), heading coeffs(4), xi_offset]``."""
        if "geometry" not in self._fn:
            q = ca.SX.sym("q", NQ)
            n = ca.SX.sym("n")
            g = self.geometry(q, n)
            outs = [g.d_s, g.d_n, g.d_ss, g.d_sn, g.d_nn, g.e_m]
            outs += [ca.vertcat(g.I11, g.I12, g.I22), ca.vertcat(g.II11, g.II12, g.II22)]
            outs += [ca.vertcat(g.chi_s, g.chi_n, g.xi_s, g.xi_n), g.xi_offset]
            names = ["d_s", "d_n", "d_ss", "d_sn", "d_nn", "e_m", "I", "II", "heading", "xi_offset"]
            self._fn["geometry"] = ca.Function("surface_geometry", [q, n], outs, ["q", "n"], names)
        return self._fn["geometry"]

    def local_data_function(self) -> ca.Function:
        """MX Function ``s -> q(s)`` (periodic splines, any real s)."""
        if "local" not in self._fn:
            s = ca.MX.sym("s")
            self._fn["local"] = ca.Function("surface_local_data", [s], [self.local_data(s)], ["s"], ["q"])
        return self._fn["local"]

    # --- transforms -------------------------------------------------------------------
    def _with(self, params: Any) -> RoadSurface:
        return type(self)(params)

    def reversed(self) -> RoadSurface:
        """The same road driven the other way round (s' = L - s, n' = -n); see transforms."""
        from racesim.surfaces.transforms import reverse_params

        return self._with(reverse_params(self.params, origin=self.centre.position(self.length, wrap_lap=False)[0]))

    def mirrored(self) -> RoadSurface:
        """Appendix 1 / Table A1 literally: the survey's y axis flipped (a mirror image)."""
        from racesim.surfaces.transforms import mirror_params

        return self._with(mirror_params(self.params))

    def with_approximation(self, approximation: str) -> RoadSurface:
        return self._with(attrs.evolve(self.params, approximation=approximation))

    # --- summaries -----------------------------------------------------------------
    def lateral_slope_deg(self, s: Any, n: Any) -> np.ndarray:
        """Camber angle of the surface across the track at ``(s, n)``, degrees.

        The angle of ``d_n x_P`` above the horizontal, positive when the road rises toward
        the right (+n): an anticlockwise oval banked up on the outside has positive values.
        """
        s, n = np.broadcast_arrays(np.atleast_1d(np.asarray(s, float)), np.atleast_1d(np.asarray(n, float)))
        shape = s.shape
        s, n = s.ravel(), n.ravel()
        q = self.local_data_grid(s)
        i = {k: j for j, k in enumerate(LOCAL_DATA_NAMES)}
        mu, phi = q[i["mu"]], q[i["phi"]]
        m_n = n * (2 * q[i["a2"]] + n * (3 * q[i["a3"]] + 4 * n * q[i["a4"]]))
        up = -(np.cos(mu) * np.sin(phi) + m_n * np.cos(mu) * np.cos(phi))  # -e_z^g . d_n
        return np.degrees(np.arcsin(up / np.sqrt(1 + m_n**2))).reshape(shape)

    def plan_radius(self, s: Any) -> np.ndarray:
        """Radius of the plan-view (horizontal projection) curvature of the centre line, m."""
        s = np.atleast_1d(np.asarray(s, float))
        E1 = self.centre.spline(s, 1)
        E = self.centre.spline(s)
        kappa = (E1[:, 0] + self.centre.rate) / np.cos(E[:, 1])
        with np.errstate(divide="ignore"):
            return 1.0 / np.abs(kappa)


def heading_turns(surface: RoadSurface) -> float:
    """Net rotation of the centre-line heading theta over one lap, in turns."""
    e = surface.centre.euler(np.array([0.0, surface.length]))
    return float((e[1, 0] - e[0, 0]) / (2 * math.pi))
