"""Example 7: write your own components, a tyre and a driver, register them and use them from YAML.

Run: ``python examples/07_custom_component.py [--small]``.

* :class:`TanhTyre` subclasses :class:`racesim.tyres.base.Tyre`: a frozen attrs ``Params`` class
  whose fields use :func:`racesim.core.params.quantity` (units, description, default, bounds; the
  YAML loader validates against them), and ``forces(kappa, alpha, fz)`` written with ``casadi``
  functions only, so the same code runs on floats (the rigs, the simulator) and on symbols (the
  optimal-control problem): a friction-circle tyre ``F = mu |F_z| tanh(C rho / (mu |F_z|))``
  along the combined slip ``rho = sqrt(kappa^2 + tan(alpha)^2)``.
* :class:`CautiousDriver` subclasses the built-in
  :class:`racesim.drivers.path_following.PathFollowing` driver (any
  :class:`racesim.drivers.base.Driver` subclass with a ``targets`` method works): it adds a
  ``caution`` parameter (fraction of the reference speed it aims for) by extending the Params
  class and overriding ``reset``.

Both are registered at run time with :func:`racesim.core.registry.register` (for a package, use an
entry point instead: ``plugins/racesim-brush-tyre/`` is a complete out-of-tree tyre plug-in with
its own ``pyproject.toml``, ``[project.entry-points."racesim.tyres"] brush = ...`` and tests;
``racesim plugins`` lists everything registered). Then a car file names ``model: example_tanh``
for its four tyres, a scenario names ``driver: {model: example_cautious, ...}``, and both are
loaded through the ordinary loaders: the car's static set-up, the tyre rig, and a simulation
with the custom driver on the custom tyres.

Writes ``07_custom_component/``: ``car_tanh.yaml``, ``scenario.yaml``, ``tanh_fr_curves.png``,
``tanh_fr_ellipse.png``, ``cautious_drive.png``. Small mode: 3 s of simulation (full: 1 lap).
"""

from __future__ import annotations

from typing import Any

import _common
import attrs
import casadi as ca
import numpy as np

from racesim.core import registry
from racesim.core.params import quantity
from racesim.drivers.lookup import PeriodicTable
from racesim.drivers.path_following import PathFollowing, PathFollowingParams
from racesim.io import yamlio
from racesim.tyres.base import Tyre, TyreForces


@attrs.frozen
class TanhParams:
    """Parameters of :class:`TanhTyre` (SI units)."""

    radius: float = quantity("m", "rolling radius", default=0.36, lower=0.05, upper=2.0)
    mu: float = quantity("-", "friction coefficient", default=1.0, lower=0.0, lower_open=True)
    stiffness: float = quantity("N", "slip stiffness C at small slip", default=2.0e5, lower=0.0, lower_open=True)
    eps: float = quantity("-", "regularisation of rho at zero slip", default=1e-10, lower=0.0, lower_open=True)


class TanhTyre(Tyre):
    """Friction-circle tyre ``F = mu |F_z| tanh(C rho / (mu |F_z|))``; registered as ``example_tanh``.

    ``kappa`` slip ratio (-), ``alpha`` slip angle (rad), ``fz`` signed load (N, negative in
    contact); forces in the wheel frame (N), along the slip direction: ``F_x = F kappa / rho``,
    ``F_y = F tan(alpha) / rho`` (positive ``alpha`` gives a positive, rightward ``F_y``).
    """

    key = "example_tanh"
    Params = TanhParams

    def forces(self, kappa: Any, alpha: Any, fz: Any) -> TyreForces:
        p = self.params
        load = ca.sqrt(fz * fz + 1e-6)  # |F_z|, smooth
        ty = ca.tan(alpha)
        rho = ca.sqrt(kappa * kappa + ty * ty + p.eps)
        f = p.mu * load * ca.tanh(p.stiffness * rho / (p.mu * load))
        return TyreForces(fx=f * kappa / rho, fy=f * ty / rho)


@attrs.frozen
class CautiousParams(PathFollowingParams):
    caution: float = quantity("-", "fraction of the reference speed aimed for", default=0.9, lower=0.1, upper=1.0)


class CautiousDriver(PathFollowing):
    """The path-following driver aiming for ``caution`` times its reference speed; ``example_cautious``."""

    key = "example_cautious"
    Params = CautiousParams

    def reset(self, model: Any, surface: Any) -> None:
        super().reset(model, surface)
        L = float(surface.length)
        s = np.linspace(0.0, L, 400, endpoint=False)
        v = self.params.caution * np.array([float(self._v(x)) for x in s])
        self._v = PeriodicTable(s, v, L, "v_ref_cautious")
        self._dv = self._v.derivative("dv_ref_cautious")


def write_files(out) -> tuple:
    """The car file (the paper's car with the custom tyre at every corner) and a scenario using the driver."""
    car = yamlio.load(_common.CAR)
    radii = {c: car["tyres"][c]["radius"] for c in car["tyres"]}
    car["name"] = "NASCAR Cup with example tanh tyres"
    car["tyres"] = {c: {"model": "example_tanh", "radius": r, "mu": 1.05, "stiffness": 1.6e5} for c, r in radii.items()}
    car_path = yamlio.dump(out / "car_tanh.yaml", car, header="# examples/07_custom_component.py\n")
    scenario = {
        "schema_version": 1,
        "name": "custom tyre and driver on Darlington",
        "car": "car_tanh.yaml",
        "track": str(_common.TRACK),
        "surface": "curved",
        "driver": {"model": "example_cautious", "speed": 45.0, "caution": 0.9},
    }
    sc_path = yamlio.dump(out / "scenario.yaml", scenario, header="# examples/07_custom_component.py\n")
    return car_path, sc_path


def main() -> int:
    small = _common.small()
    out = _common.out_dir("07_custom_component")
    registry.register("tyres", "example_tanh", TanhTyre)
    registry.register("drivers", "example_cautious", CautiousDriver)
    print("registered: tyres.example_tanh -> TanhTyre, drivers.example_cautious -> CautiousDriver")
    print("an installable plug-in package instead: plugins/racesim-brush-tyre/ (entry point racesim.tyres: brush)")
    if "brush" in registry.available("tyres"):
        print(f"  ... installed here: tyres.brush -> {registry.resolve('tyres', 'brush').__module__}")

    car_path, sc_path = write_files(out)
    print(f"wrote {car_path}\nwrote {sc_path}")

    from racesim.car import load_car
    from racesim.rigs import tyre_rig

    car = load_car(car_path)
    tyre = car.tyre("fr")
    print(f"loaded {car.name}: tyre fr is {type(tyre).__name__} with {tyre.params}")
    f = tyre.forces(0.0, np.radians(2.0), -6000.0)
    c, mu, load = tyre.params.stiffness, tyre.params.mu, 6000.0
    expect = mu * load * np.tanh(c * np.tan(np.radians(2.0)) / (mu * load))
    print(f"  F_y at 2 deg, 6 kN: {float(f.fy):.1f} N (closed form {expect:.1f} N); F_x {float(f.fx):.2e} N")
    sym = tyre.forces(ca.SX.sym("k"), ca.SX.sym("a"), ca.SX.sym("fz"))
    print(f"  the same code on CasADi symbols: F_x is an {type(sym.fx).__name__} expression")
    st = car.static_setup()
    print(f"  static set-up unchanged by the tyres: d = {st.d:+.6f} m, X_fr = {st.X[0]:.7f} m")
    for p in tyre_rig.plot(tyre, out, name="tanh_fr"):
        print(f"wrote {p}")

    from racesim.scenario import load_scenario
    from racesim.sim.options import SimulationOptions
    from racesim.sim.simulator import Simulator

    sc = load_scenario(sc_path)
    driver = sc.driver()  # the scenario's driver: section, registry key or package.module:Class
    print(f"scenario driver: {type(driver).__name__}, caution {driver.params.caution}, speed {driver.params.speed} m/s")
    model = sc.model()
    opts = SimulationOptions(laps=1, max_time=3.0 if small else 80.0, jit=False, progress_interval=0.0,
                             start_speed=driver.params.caution * driver.params.speed)  # fmt: skip
    res = Simulator(model, driver, opts).run()
    u = res.column("u")
    target = driver.params.caution * driver.params.speed
    print(f"simulated {res.sim_time:.2f} s ({res.stop_reason}): speed {u.min():.2f} .. {u.max():.2f} m/s "
          f"(aim {target:.1f} m/s), |n| max {np.abs(res.column('n')).max():.3f} m"
          + (f", lap {res.lap_times[0]:.3f} s" if res.lap_times else ""))  # fmt: skip
    plt = _common.pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    t = res.column("time")
    ax1.plot(t, u, label="u")
    ax1.axhline(target, color="k", lw=0.8, ls=":", label="caution x speed")
    ax1.set(ylabel="m/s", title="CautiousDriver on TanhTyre tyres, curved Darlington")
    ax2.plot(t, res.column("n"), label="n (m)")
    ax2.plot(t, np.degrees(res.column("delta")), label="steer delta (deg)")
    ax2.set(xlabel="time (s)")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    _common.save(fig, out / "cautious_drive.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
