"""Pacejka's Magic Formula 6.1 tyre read from a standard ``.tir`` property file; registry key ``mf61``.

The steady-state force equations of MF-Tyre 6.1 (Pacejka, *Tyre and Vehicle Dynamics*, 3rd ed. 2012,
Section 4.3.2, equations (4.E1)-(4.E68); Besselink, Schmeitz and Pacejka, *An improved Magic Formula/Swift
tyre model that can handle inflation pressure changes*, VSD 48 suppl., 2010): pure-slip longitudinal and
lateral forces with load, camber and inflation-pressure dependence, and their combined-slip weighting
functions ``G_xa``, ``G_yk`` with the kappa-induced side force ``S_Vyk``. Turn slip is not modelled (every
``zeta`` factor is 1), nor the moments (``M_x``, ``M_y``, ``M_z``: the car models take forces only) or the
speed dependence of friction (``LMUV``: the slip speed is taken as zero).

Per-unit quantities, ISO-W axes of the file (x forward, y left, z up; ``F_z`` > 0 in contact)::

    Fz0' = FNOMIN LFZO            dfz = (Fz - Fz0') / Fz0'          dpi = (p - NOMPRES) / NOMPRES
    gamma* = sin(gamma)           alpha* = tan(alpha)

    Fx0 = Dx sin(Cx atan(Bx kx - Ex (Bx kx - atan(Bx kx)))) + SVx,   kx = kappa + SHx
    Fy0 = Dy sin(Cy atan(By ay - Ey (By ay - atan(By ay)))) + SVy,   ay = alpha* + SHy
    Fx  = G_xa Fx0,   Fy = G_yk Fy0 + S_Vyk

**Sign conventions.** The file's coefficients are in TNO's ISO-W convention, the one MF-Tyre and the
published ``.tir`` files use (x forward, y left, z up; the slip angle ``tan(alpha) = V_cy / |V_cx|`` follows
the lateral velocity, so the cornering stiffness ``PKY1`` is negative and a positive slip angle gives a
negative force). racesim's wheel frame has y to the right and z down, ``fz`` negative in contact and a
positive slip angle ``-atan(v_y / |v_x|)`` (v_y to the right) giving a rightward force
(:mod:`racesim.tyres.base`). The same physical state therefore has ``F_z = -fz``, the same ``kappa``, the same
``alpha`` and the same camber (a rotation about the forward axis, top of the wheel to the right positive, in
both frames), and the lateral force changes sign: ``fy = -F_y,ISO``.

The sign functions in ``E_x``, ``E_y`` are smoothed (:func:`racesim.core.smooth.smooth_sign`, width 1e-4)
so that the equations stay twice differentiable for the optimal-control backend.
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

import attrs
import casadi as ca

from racesim.core import params as _params
from racesim.core.errors import ConfigError
from racesim.core.fields import text
from racesim.core.params import quantity
from racesim.core.smooth import smooth_max, smooth_sign
from racesim.io.loading import resolve_reference
from racesim.tyres.base import Tyre, TyreForces
from racesim.tyres.tir import TirFile

#: the keys read from each section (a missing one is an error naming the file, section and key)
LONGITUDINAL = ("PCX1", "PDX1", "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3",
                "PHX1", "PHX2", "PVX1", "PVX2", "PPX1", "PPX2", "PPX3", "PPX4",
                "RBX1", "RBX2", "RBX3", "RCX1", "REX1", "REX2", "RHX1")  # fmt: skip
LATERAL = ("PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PEY5", "PKY1", "PKY2", "PKY3",
           "PKY4", "PKY5", "PKY6", "PKY7", "PHY1", "PHY2", "PVY1", "PVY2", "PVY3", "PVY4",
           "PPY1", "PPY2", "PPY3", "PPY4", "PPY5",
           "RBY1", "RBY2", "RBY3", "RBY4", "RCY1", "REY1", "REY2", "RHY1", "RHY2",
           "RVY1", "RVY2", "RVY3", "RVY4", "RVY5", "RVY6")  # fmt: skip
#: scaling factors (``[SCALING_COEFFICIENTS]``): 1 when absent, as in MF-Tyre
SCALING = ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LCY", "LMUY", "LEY", "LKY", "LKYC", "LHY",
           "LVY", "LXAL", "LYKA", "LVYKA")  # fmt: skip
#: ``[MODEL] FITTYP`` values of MF 6.1 (MF-Tyre writes 61; some tools 6.1)
FITTYP_61 = (61.0, 6.1)
#: the small numbers of MF-Tyre that keep B_x, B_y finite at zero load
EPS_X = EPS_Y = 1e-6
#: width of the smoothed sign functions
SIGN_SMOOTH = 1e-4


@functools.lru_cache(maxsize=64)
def _coefficients(path: str, mtime: float) -> tuple[tuple[str, float], ...]:
    tir = TirFile(path)
    fittyp = tir.number("MODEL", "FITTYP")
    if fittyp not in FITTYP_61:
        raise ConfigError("only Magic Formula 6.1 files are read", file=path, key="[MODEL] FITTYP",
                          expected="61", found=fittyp)  # fmt: skip
    values = {
        "UNLOADED_RADIUS": tir.number("DIMENSION", "UNLOADED_RADIUS"),
        "FNOMIN": tir.number("VERTICAL", "FNOMIN"),
        "NOMPRES": tir.number("OPERATING_CONDITIONS", "NOMPRES"),
        "INFLPRES": tir.number("OPERATING_CONDITIONS", "INFLPRES"),
    }
    values.update({k: tir.number("LONGITUDINAL_COEFFICIENTS", k) for k in LONGITUDINAL})
    values.update({k: tir.number("LATERAL_COEFFICIENTS", k) for k in LATERAL})
    values.update({k: tir.number("SCALING_COEFFICIENTS", k, default=1.0) for k in SCALING})
    for key in ("UNLOADED_RADIUS", "FNOMIN", "NOMPRES"):
        if values[key] <= 0:
            section = {"UNLOADED_RADIUS": "DIMENSION", "FNOMIN": "VERTICAL", "NOMPRES": "OPERATING_CONDITIONS"}[key]
            raise ConfigError("out of range", file=path, key=f"[{section}] {key}", expected="a number > 0",
                              found=values[key])  # fmt: skip
    return tuple(sorted(values.items()))


def read_coefficients(path: str | Path) -> dict[str, float]:
    """The MF 6.1 values of the ``.tir`` file at ``path`` (cached while the file is unchanged)."""
    p = Path(path)
    try:
        mtime = p.stat().st_mtime
    except OSError as exc:
        raise ConfigError(f"cannot read the tyre property file: {exc.strerror or exc}", file=str(p)) from None
    return dict(_coefficients(str(p), mtime))


@attrs.frozen
class MagicFormula61Params:
    """An MF 6.1 tyre: its property file and the operating conditions the file does not fix."""

    file: str = text("the `.tir` property file (MF 6.1, SI units), relative to the car file", valid="a path")
    radius: float | None = quantity(
        "m", "rolling radius R_ij of the car models; `auto`: the file's UNLOADED_RADIUS", lower=0.05, upper=2.0,
        auto=True,
    )  # fmt: skip
    pressure: float | None = quantity(
        "Pa", "inflation pressure; `auto`: the file's INFLPRES", lower=0.0, lower_open=True, auto=True
    )


class MagicFormula61(Tyre):
    """Magic Formula 6.1 from a ``.tir`` file (module docstring); registry key ``mf61``."""

    key = "mf61"
    Params = MagicFormula61Params
    #: camber enters the forces (:meth:`Tyre.forces_cambered`)
    uses_camber = True

    def __init__(self, params: MagicFormula61Params | None = None) -> None:
        if params is None:
            raise TypeError("MagicFormula61 needs its parameters (at least the .tir file)")
        coefficients = read_coefficients(params.file)
        if params.radius is None or params.pressure is None:
            params = attrs.evolve(
                params,
                radius=coefficients["UNLOADED_RADIUS"] if params.radius is None else params.radius,
                pressure=coefficients["INFLPRES"] if params.pressure is None else params.pressure,
            )
        super().__init__(params)
        #: the file's coefficients by name (MF-Tyre's names)
        self.coefficients = coefficients

    @classmethod
    def from_mapping(
        cls, data: Any, *, file: str | None = None, key: str = "", ignore: tuple[str, ...] = ("model",)
    ) -> MagicFormula61:
        """From the car file's mapping; ``file`` is resolved against the car file's folder, and an error in the
        ``.tir`` file names that file, its section and key."""
        params = _params.from_mapping(cls.Params, data, file=file, key=key, ignore=ignore)
        tir = resolve_reference(params.file, file, f"{key}.file" if key else "file")
        return cls(attrs.evolve(params, file=str(tir)))

    # ------------------------------------------------------------------ equations (ISO-W)
    def pure_longitudinal(self, kappa: Any, fz: Any, gamma: Any, dfz: Any, dpi: Any) -> dict[str, Any]:
        """``Fx0`` (N) and its factors for slip ratio ``kappa``, load ``fz`` > 0 (N), camber ``gamma`` (rad)."""
        c = self.coefficients
        gs = ca.sin(gamma)
        shx = (c["PHX1"] + c["PHX2"] * dfz) * c["LHX"]
        kx = kappa + shx
        cx = c["PCX1"] * c["LCX"]
        mux = (c["PDX1"] + c["PDX2"] * dfz) * (1 + c["PPX3"] * dpi + c["PPX4"] * dpi**2) * (1 - c["PDX3"] * gs**2)
        mux = mux * c["LMUX"]
        dx = mux * fz
        kxk = fz * (c["PKX1"] + c["PKX2"] * dfz) * ca.exp(c["PKX3"] * dfz) * (1 + c["PPX1"] * dpi + c["PPX2"] * dpi**2)
        kxk = kxk * c["LKX"]
        ex = (c["PEX1"] + c["PEX2"] * dfz + c["PEX3"] * dfz**2) * (1 - c["PEX4"] * smooth_sign(kx, SIGN_SMOOTH))
        ex = ca.fmin(ex * c["LEX"], 1.0)
        bx = kxk / (cx * dx + EPS_X)
        svx = fz * (c["PVX1"] + c["PVX2"] * dfz) * c["LVX"] * c["LMUX"]
        bk = bx * kx
        fx0 = dx * ca.sin(cx * ca.atan(bk - ex * (bk - ca.atan(bk)))) + svx
        return {"fx0": fx0, "mux": mux, "kxk": kxk}

    def pure_lateral(self, alpha_star: Any, fz: Any, gamma: Any, dfz: Any, dpi: Any) -> dict[str, Any]:
        """``Fy0`` (N) and its factors for ``alpha* = tan(alpha)``, load ``fz`` > 0 (N), camber ``gamma`` (rad)."""
        c = self.coefficients
        gs = ca.sin(gamma)
        fz0 = c["FNOMIN"] * c["LFZO"]
        kya = (
            c["PKY1"] * fz0 * (1 + c["PPY1"] * dpi) * (1 - c["PKY3"] * ca.fabs(gs))
            * ca.sin(c["PKY4"] * ca.atan(fz / ((c["PKY2"] + c["PKY5"] * gs**2) * (1 + c["PPY2"] * dpi) * fz0)))
            * c["LKY"]
        )  # fmt: skip
        kyg0 = fz * (c["PKY6"] + c["PKY7"] * dfz) * (1 + c["PPY5"] * dpi) * c["LKYC"]
        svyg = fz * (c["PVY3"] + c["PVY4"] * dfz) * gs * c["LKYC"] * c["LMUY"]
        svy = fz * (c["PVY1"] + c["PVY2"] * dfz) * c["LVY"] * c["LMUY"] + svyg
        shy = (c["PHY1"] + c["PHY2"] * dfz) * c["LHY"] + (kyg0 * gs - svyg) / (kya + EPS_Y)
        ay = alpha_star + shy
        cy = c["PCY1"] * c["LCY"]
        muy = (c["PDY1"] + c["PDY2"] * dfz) * (1 + c["PPY3"] * dpi + c["PPY4"] * dpi**2) * (1 - c["PDY3"] * gs**2)
        muy = muy * c["LMUY"]
        dy = muy * fz
        ey = (c["PEY1"] + c["PEY2"] * dfz) * (1 + c["PEY5"] * gs**2 - (c["PEY3"] + c["PEY4"] * gs)
                                              * smooth_sign(ay, SIGN_SMOOTH))  # fmt: skip
        ey = ca.fmin(ey * c["LEY"], 1.0)
        by = kya / (cy * dy + EPS_Y)
        ba = by * ay
        fy0 = dy * ca.sin(cy * ca.atan(ba - ey * (ba - ca.atan(ba)))) + svy
        return {"fy0": fy0, "muy": muy, "kya": kya}

    def forces_iso(self, kappa: Any, alpha: Any, fz: Any, gamma: Any = 0.0) -> tuple[Any, Any]:
        """Combined-slip ``(Fx, Fy)`` (N) in the file's ISO-W axes: slip ratio ``kappa``, slip angle ``alpha``
        (rad, ``atan(V_cy / |V_cx|)``, y left), load ``fz`` (N, positive in contact), camber ``gamma`` (rad)."""
        c = self.coefficients
        fz = smooth_max(fz, 0.0, 1.0)
        fz0 = c["FNOMIN"] * c["LFZO"]
        dfz = (fz - fz0) / fz0
        dpi = (self.params.pressure - c["NOMPRES"]) / c["NOMPRES"]
        gs = ca.sin(gamma)
        a_star = ca.tan(alpha)
        lon = self.pure_longitudinal(kappa, fz, gamma, dfz, dpi)
        lat = self.pure_lateral(a_star, fz, gamma, dfz, dpi)
        # combined slip: longitudinal force weighted by the slip angle (4.E50-4.E57)
        bxa = (c["RBX1"] + c["RBX3"] * gs**2) * ca.cos(ca.atan(c["RBX2"] * kappa)) * c["LXAL"]
        cxa, exa, shxa = c["RCX1"], ca.fmin(c["REX1"] + c["REX2"] * dfz, 1.0), c["RHX1"]

        def weight(b: Any, cc: Any, e: Any, x: Any) -> Any:
            return ca.cos(cc * ca.atan(b * x - e * (b * x - ca.atan(b * x))))

        gxa = weight(bxa, cxa, exa, a_star + shxa) / weight(bxa, cxa, exa, shxa)
        # lateral force weighted by the slip ratio, plus the kappa-induced side force (4.E58-4.E68)
        byk = (c["RBY1"] + c["RBY4"] * gs**2) * ca.cos(ca.atan(c["RBY2"] * (a_star - c["RBY3"]))) * c["LYKA"]
        cyk, eyk, shyk = c["RCY1"], ca.fmin(c["REY1"] + c["REY2"] * dfz, 1.0), c["RHY1"] + c["RHY2"] * dfz
        gyk = weight(byk, cyk, eyk, kappa + shyk) / weight(byk, cyk, eyk, shyk)
        dvyk = lat["muy"] * fz * (c["RVY1"] + c["RVY2"] * dfz + c["RVY3"] * gs) * ca.cos(ca.atan(c["RVY4"] * a_star))
        svyk = dvyk * ca.sin(c["RVY5"] * ca.atan(c["RVY6"] * kappa)) * c["LVYKA"]
        return gxa * lon["fx0"], gyk * lat["fy0"] + svyk

    # ------------------------------------------------------------------ racesim's interface
    def forces(self, kappa: Any, alpha: Any, fz: Any) -> TyreForces:
        return self.forces_cambered(kappa, alpha, fz, 0.0)

    def forces_cambered(self, kappa: Any, alpha: Any, fz: Any, camber: Any) -> TyreForces:
        fx, fy = self.forces_iso(kappa, alpha, -fz, camber)
        return TyreForces(fx=fx, fy=-fy)
