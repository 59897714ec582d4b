"""Example 1: the static set-up of the paper's car (Appendix 5) and its ride heights under load.

Run: ``python examples/01_static_setup.py [--small]``. Prints the CoG offsets ``c, d`` (A37)-(A38),
the corner travel ``X`` (A40) and the preloads ``p`` (A41) beside the numbers the paper prints,
then the chassis posture (Appendix 4, (A13)-(A16): ride heights, roll, pitch, heave) for a few
load cases built from the garage loads ``-M_ij g``:

* garage: the static loads (the posture is zero by construction: the Table A2 heights are the
  garage state);
* downforce: +4 kN and +8 kN of vertical load on the centre line, 28 % on the front axle (the
  shipped aero map's balance). With unequal left and right springs an even left/right split would twist the rigid
  chassis, so each axle's share is split so that the fourth equation (A13) holds and the added
  loads make no roll moment (:func:`downforce_loads`, a 2x2 linear solve);
* left turn: 3 kN of lateral load transfer to the right-hand wheels, split between the axles in
  proportion to their roll stiffness so the fourth equation (A13) holds;
* banking + downforce: both at once.

Writes ``01_static_setup/posture.png`` (ride heights and roll per case) and the suspension rig's
``suspension_ride_heights.png`` (ride heights versus added load, roll and pitch versus transfer).
Units: m, N, rad (printed in mm and deg).
"""

from __future__ import annotations

import math

import _common
import numpy as np

from racesim.car import load_car
from racesim.chassis import CORNERS
from racesim.rigs import suspension_rig

#: Appendix 5 as printed (c, d in m; X, p in m, corners fr, fl, rr, rl).
PAPER_C, PAPER_D = 0.0, -0.0105
PAPER_X = (0.0097592045181563, 0.0367479785516636, 0.0219149014210898, 0.0490871096396277)
PAPER_P = (+0.00574605405375, -0.01226528258583, -0.00803785711365, +0.03167264562873)


def downforce_loads(susp, chassis, added: float, front_share: float = 0.28) -> list[float]:
    """Garage loads plus ``added`` N on the centre line, split per corner so that the chassis stays
    co-planar (A13) and the addition has no roll moment: ``a_fr,fl = D_f/2 +- t_f``,
    ``a_rr,rl = D_r/2 +- t_r`` with ``w_f t_f + w_r t_r = 0`` and
    ``w_r (a_fr/k_fr - a_fl/k_fl) = w_f (a_rr/k_rr - a_rl/k_rl)`` (travel grows by ``a/k``)."""
    k_fr, k_fl, k_rr, k_rl = (float(k) for k in susp.rates())
    w_f, w_r = chassis.w_f, chassis.w_r
    d_f, d_r = 0.5 * added * front_share, 0.5 * added * (1 - front_share)
    A = np.array(
        [[w_f, w_r], [w_r * (1 / k_fr + 1 / k_fl), -w_f * (1 / k_rr + 1 / k_rl)]],
    )
    rhs = np.array([0.0, -w_r * d_f * (1 / k_fr - 1 / k_fl) + w_f * d_r * (1 / k_rr - 1 / k_rl)])
    t_f, t_r = np.linalg.solve(A, rhs)
    base = susp.static_loads(chassis)
    return [base[0] - d_f - t_f, base[1] - d_f + t_f, base[2] - d_r - t_r, base[3] - d_r + t_r]


def load_cases(susp, chassis) -> dict[str, list[float]]:
    """Signed corner loads (N, negative in contact; fr, fl, rr, rl) of the example's load cases."""
    down8 = downforce_loads(susp, chassis, 8000.0)
    transfer = suspension_rig.transfer_loads(susp, chassis, 3000.0)
    base = susp.static_loads(chassis)
    both = [d + t - b for d, t, b in zip(down8, transfer, base)]
    return {
        "garage": base,
        "+4 kN downforce": downforce_loads(susp, chassis, 4000.0),
        "+8 kN downforce": down8,
        "left turn, 3 kN transfer": transfer,
        "8 kN + 3 kN transfer": both,
    }


def main() -> int:
    out = _common.out_dir("01_static_setup")
    car = load_car(_common.CAR)
    ch, susp = car.chassis, car.suspension
    st = car.static_setup()
    print(f"car: {car.name}")
    print(f"  mass {ch.mass:.2f} kg = set-up corner masses {ch.setup_mass:.2f} kg + driver {ch.driver_mass:.2f} kg")
    print("  wheel rates k (N/m): " + ", ".join(f"{c} {k:.5g}" for c, k in zip(CORNERS, susp.rates())))
    print("\nstatic set-up (Appendix 5)           racesim        paper     difference")
    print(f"  c (A38), m                      {st.c:+.7f}   {PAPER_C:+.7f}   {st.c - PAPER_C:+.2e}")
    print(f"  d (A37), m                      {st.d:+.7f}   {PAPER_D:+.7f}   {st.d - PAPER_D:+.2e}")
    for name, ours, paper in (("X (A40)", st.X, PAPER_X), ("p (A41)", st.p, PAPER_P)):
        for c, a, b in zip(CORNERS, ours, paper):
            print(f"  {name} {c}, m                 {a:+.7f}   {b:+.7f}   {a - b:+.2e}")
    print("  (the paper prints c = 0.0 to one digit; its spring rates are not printed, the defaults are the")
    print("   rates its X and p imply: see racesim/suspensions/linear_springs.py and MODEL_NOTES section 5)")

    cases = load_cases(susp, ch)
    rows = []
    print("\nposture under load (Appendix 4; relative to the garage state; the last column is the")
    print("fourth equation (A13) w_r (X_fr - X_fl) - w_f (X_rr - X_rl), zero for a rigid chassis)")
    print(f"  {'case':28s} {'sum Fz kN':>9s} {'front RH mm':>11s} {'rear RH mm':>10s} {'roll deg':>9s} "
          f"{'pitch deg':>9s} {'heave mm':>8s} {'(A13) mm^2':>10s}")  # fmt: skip
    for name, fz in cases.items():
        p = susp.posture(fz, ch)
        vals = [float(v) for v in (p.front_ride_height, p.rear_ride_height, p.roll, p.pitch, p.heave)]
        fourth = float(susp.fourth_equation(fz, ch))
        rows.append(vals)
        print(f"  {name:28s} {-sum(fz) / 1e3:9.2f} {vals[0] * 1e3:11.2f} {vals[1] * 1e3:10.2f} "
              f"{math.degrees(vals[2]):9.3f} {math.degrees(vals[3]):9.3f} {vals[4] * 1e3:8.2f} {fourth * 1e6:10.3f}")  # fmt: skip
    rows_a = np.array(rows)

    plt = _common.pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    x = np.arange(len(cases))
    ax1.bar(x - 0.2, rows_a[:, 0] * 1e3, 0.4, label="front ride height (P5, splitter)")
    ax1.bar(x + 0.2, rows_a[:, 1] * 1e3, 0.4, label="rear ride height (P3, P4)")
    ax1.set(ylabel="mm", title="ride heights per load case")
    ax2.bar(x - 0.2, np.degrees(rows_a[:, 2]), 0.4, label="roll (right side down +)")
    ax2.bar(x + 0.2, np.degrees(rows_a[:, 3]), 0.4, label="pitch (nose up +)")
    ax2.set(ylabel="deg", title="roll and pitch per load case")
    for ax in (ax1, ax2):
        ax.set_xticks(x, list(cases), rotation=20, ha="right", fontsize=8)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{car.name}: posture from the corner loads (linear springs, Appendix 4)")
    fig.tight_layout()
    _common.save(fig, out / "posture.png")
    for path in suspension_rig.plot(susp, ch, out, name="suspension"):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
