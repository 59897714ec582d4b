"""Example 2: force curves and friction ellipses of the four tyres (Table A3, Perantoni-Limebeer model).

Run: ``python examples/02_tyre_rig.py [--small]``. For each corner the tyre rig
(:mod:`racesim.rigs.tyre_rig`) sweeps slip ratio ``kappa`` and slip angle ``alpha`` at the
tyre's two table loads ``F_z1, F_z2`` and their mean (signed, negative in contact), and this
example prints what the sweep finds beside what Table A3 says it should:

* the pure-slip peaks ``max |F_x| / |F_z|`` and ``max |F_y| / |F_z|`` (should equal ``mu_x``,
  ``mu_y``, linear in load between the table points) and the slips where they occur (should be
  ``kappa_max``, ``alpha_max``): the model puts its peak exactly on the tabulated slip;
* the combined-slip cloud's largest ``(F_x/mu_x F_z)^2 + (F_y/mu_y F_z)^2``, at most 1: the forces
  stay inside the friction ellipse.

Writes, into ``02_tyre_rig/``, ``<corner>_curves.png`` and ``<corner>_ellipse.png`` for fr, fl,
rr, rl, and ``corners_at_6kN.png``: the four corners side by side at one load (the left-hand
tyres, lightly loaded on an oval, are the grippier compound). Small mode: coarser sweeps.
"""

from __future__ import annotations

import math

import _common
import numpy as np

from racesim.car import load_car
from racesim.chassis import CORNERS
from racesim.rigs import tyre_rig

COMMON_LOAD = -6000.0  # N


def main() -> int:
    small = _common.small()
    out = _common.out_dir("02_tyre_rig")
    car = load_car(_common.CAR)
    n, n_comb = (101, 21) if small else (801, 61)
    print(f"car: {car.name}; sweeps of {n} slips, combined grid {n_comb} x {n_comb}")
    print(f"{'corner':6s} {'F_z kN':>7s} | {'peak Fx/Fz':>10s} {'mu_x':>7s} {'at kappa':>8s} {'kappa_max':>9s} | "
          f"{'peak Fy/Fz':>10s} {'mu_y':>7s} {'at alpha':>8s} {'alpha_max':>9s} | {'ellipse':>7s}")  # fmt: skip
    for corner in CORNERS:
        tyre = car.tyre(corner)
        s = tyre_rig.sweep(tyre, n=n, n_combined=n_comb)
        for i, fz in enumerate(s.loads):
            co = {k: float(v) for k, v in tyre.coefficients(fz).items()}
            jx, jy = int(np.argmax(s.fx_pure[i])), int(np.argmax(s.fy_pure[i]))
            ell = (s.fx_combined[i] / (co["mu_x"] * fz)) ** 2 + (s.fy_combined[i] / (co["mu_y"] * fz)) ** 2
            print(f"{corner:6s} {fz / 1e3:7.2f} | {s.fx_pure[i, jx] / abs(fz):10.4f} {co['mu_x']:7.4f} "
                  f"{s.kappa[jx]:8.4f} {co['kappa_max']:9.4f} | {s.fy_pure[i, jy] / abs(fz):10.4f} {co['mu_y']:7.4f} "
                  f"{math.degrees(s.alpha[jy]):7.3f}d {math.degrees(co['alpha_max']):8.3f}d | {ell.max():7.4f}")  # fmt: skip
        for path in tyre_rig.plot(tyre, out, name=corner):
            print(f"wrote {path}")

    plt = _common.pyplot()
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(15, 4.5))
    for corner in CORNERS:
        s = tyre_rig.sweep(car.tyre(corner), loads=[COMMON_LOAD], n=n, n_combined=n_comb)
        ax1.plot(s.kappa, s.fx_pure[0] / 1e3, label=corner)
        ax2.plot(np.degrees(s.alpha), s.fy_pure[0] / 1e3, label=corner)
        co = car.tyre(corner).coefficients(COMMON_LOAD)
        t = np.linspace(0, 2 * np.pi, 200)
        ax3.plot(float(co["mu_x"]) * abs(COMMON_LOAD) * np.cos(t) / 1e3,
                 float(co["mu_y"]) * abs(COMMON_LOAD) * np.sin(t) / 1e3, label=corner)  # fmt: skip
    ax1.set(xlabel="slip ratio kappa (-)", ylabel="F_x (kN)", title="longitudinal, pure slip")
    ax2.set(xlabel="slip angle alpha (deg)", ylabel="F_y (kN)", title="lateral, pure slip")
    ax3.set(xlabel="F_x (kN)", ylabel="F_y (kN)", title="friction ellipses", aspect="equal")
    for ax in (ax1, ax2, ax3):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"the four corners at F_z = {COMMON_LOAD / 1e3:.0f} kN")
    fig.tight_layout()
    _common.save(fig, out / "corners_at_6kN.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
