"""The rigid chassis of the paper (Table A2): mass, inertia, geometry, set-up corner masses.

Body axes x forward, y right, z down (MODEL_NOTES §1). Corners: fr at (a, +w_f),
fl at (a, -w_f), rr at (-b, +w_r), rl at (-b, -w_r). Corner order fr, fl, rr, rl.
"""

from __future__ import annotations

import attrs

from racesim.core.params import quantity, vector

CORNERS: tuple[str, str, str, str] = ("fr", "fl", "rr", "rl")


@attrs.frozen
class Chassis:
    """Table A2 quantities (wheel radii live with the tyres, aero data with the aero map)."""

    g: float = quantity("m/s^2", "gravitational acceleration g", default=9.81, lower=0.0, lower_open=True)
    mass: float = quantity("kg", "vehicle mass M including driver", default=1552.20, lower=0.0, lower_open=True)
    corner_mass_fr: float = quantity(
        "kg", "set-up corner mass M_fr (driver-less)", default=445.14, lower=0.0, lower_open=True
    )
    corner_mass_fl: float = quantity(
        "kg", "set-up corner mass M_fl (driver-less)", default=329.28, lower=0.0, lower_open=True
    )
    corner_mass_rr: float = quantity(
        "kg", "set-up corner mass M_rr (driver-less)", default=282.88, lower=0.0, lower_open=True
    )
    corner_mass_rl: float = quantity(
        "kg", "set-up corner mass M_rl (driver-less)", default=417.79, lower=0.0, lower_open=True
    )
    i_xx: float = quantity("kg m^2", "roll moment of inertia I_xx", default=442.85, lower=0.0, lower_open=True)
    i_yy: float = quantity("kg m^2", "pitch moment of inertia I_yy", default=2423.28, lower=0.0, lower_open=True)
    i_zz: float = quantity("kg m^2", "yaw moment of inertia I_zz", default=2616.23, lower=0.0, lower_open=True)
    length: float = quantity("m", "vehicle length w (Figure A2)", default=2.7895, lower=0.0, lower_open=True)
    a: float = quantity("m", "CoG to front axle a", default=1.325, lower=0.0, lower_open=True)
    b: float = quantity("m", "CoG to rear axle b", default=1.465, lower=0.0, lower_open=True)
    h: float = quantity("m", "height of the CoG above the road h", default=0.396, lower=0.0)
    w_f: float = quantity("m", "front half-track w_f", default=0.778, lower=0.0, lower_open=True)
    w_r: float = quantity("m", "rear half-track w_r", default=0.783, lower=0.0, lower_open=True)
    driver_x: float = quantity(
        "m",
        "driver's mass centre ahead of the reference point (the mass M minus the corner masses sits here)",
        default=0.0,
    )
    driver_y: float = quantity(
        "m", "driver's mass centre to the right of the reference point (negative: left seat)", default=0.0
    )
    p1: tuple[float, ...] = vector("m", "aero point P1 (Figure A2)", length=3, default=(0.834898, 0.697738, 0.10033))
    p2: tuple[float, ...] = vector("m", "aero point P2", length=3, default=(0.83439, -0.6971792, 0.08382))
    p3: tuple[float, ...] = vector(
        "m", "aero point P3 (rear ride height: mean of P3, P4)", length=3, default=(-0.8127492, 0.6975856, 0.16637)
    )
    p4: tuple[float, ...] = vector("m", "aero point P4", length=3, default=(-0.8134096, -0.6989064, 0.1477772))
    p5: tuple[float, ...] = vector(
        "m", "aero point P5 (splitter: front ride height)", length=3, default=(2.491486, 0.0004572, 0.0271272)
    )
    p6: tuple[float, ...] = vector("m", "aero point P6", length=3, default=(2.3992332, -0.5836666, 0.0195072))
    p7: tuple[float, ...] = vector("m", "aero point P7", length=3, default=(2.3995634, 0.5846318, 0.0358648))

    @property
    def corner_masses(self) -> tuple[float, float, float, float]:
        """Set-up corner masses in the order fr, fl, rr, rl, kg."""
        return (self.corner_mass_fr, self.corner_mass_fl, self.corner_mass_rr, self.corner_mass_rl)

    @property
    def setup_mass(self) -> float:
        """Driver-less mass (sum of the corner masses), kg."""
        return sum(self.corner_masses)

    @property
    def driver_mass(self) -> float:
        """``M`` minus the driver-less mass, kg (77.11 kg for Table A2)."""
        return self.mass - self.setup_mass

    def setup_offsets(self) -> tuple[float, float]:
        """Appendix 5 (A38), (A37): ``(c, d)``, the driver-less mass centre ahead of and to the right of the
        reference point, m, from the set-up corner loads ``F_ij = M_ij g``. Symbolic when the fields are."""
        g = self.g
        F = [m * g for m in self.corner_masses]
        m_setup = self.setup_mass
        c = (self.a * (F[0] + F[1]) - self.b * (F[2] + F[3])) / (m_setup * g)  # (A38)
        d = (self.w_f * (F[0] - F[1]) + self.w_r * (F[2] - F[3])) / (m_setup * g)  # (A37)
        return c, d

    def mass_centre(self) -> tuple[float, float]:
        """The full car's mass centre ``(x_cg, y_cg)`` from the reference point, m: the driver-less mass at
        :meth:`setup_offsets` and the driver's mass at ``(driver_x, driver_y)``."""
        c, d = self.setup_offsets()
        m_setup, m_driver = self.setup_mass, self.driver_mass
        return (c * m_setup + self.driver_x * m_driver) / self.mass, (
            d * m_setup + self.driver_y * m_driver
        ) / self.mass

    def corner_positions(self) -> dict[str, tuple[float, float]]:
        """(x, y) of each wheel's contact point in body axes, m."""
        return {
            "fr": (self.a, self.w_f),
            "fl": (self.a, -self.w_f),
            "rr": (-self.b, self.w_r),
            "rl": (-self.b, -self.w_r),
        }
