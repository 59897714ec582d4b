"""Suspension rig: ride heights, roll and pitch versus load (Appendix 4 posture).

Two sweeps from the static garage loads (``-M_ij g``): an added vertical load ``D`` (as
downforce would add) shared ``front_share`` on the front axle and equally left/right, and a
lateral load transfer ``T`` (N per axle, to the right side as in a left turn) shared in
proportion to ``w k_r k_l / (k_r + k_l)`` (half-track times the axle's series rate) so the
fourth equation (A13) holds.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import attrs
import numpy as np

from racesim.rigs import pyplot, save_figure


def _posture_values(suspension: Any, chassis: Any, fz: list[float]) -> np.ndarray:
    p = suspension.posture(fz, chassis)
    return np.array([float(v) for v in (p.front_ride_height, p.rear_ride_height, p.roll, p.pitch, p.heave)])


def downforce_loads(suspension: Any, chassis: Any, added: float, front_share: float = 0.28) -> list[float]:
    """Signed corner loads: static loads plus ``added`` N, ``front_share`` of it on the front axle."""
    base = suspension.static_loads(chassis)
    f, r = 0.5 * added * front_share, 0.5 * added * (1 - front_share)
    return [base[0] - f, base[1] - f, base[2] - r, base[3] - r]


def transfer_loads(suspension: Any, chassis: Any, transfer: float) -> list[float]:
    """Static loads with a total lateral transfer ``transfer`` N to the right, split by axle roll stiffness."""
    k = suspension.rates()
    base = suspension.static_loads(chassis)
    front = chassis.w_f * k[0] * k[1] / (k[0] + k[1])  # (A13): T_f / (w_f K_f) = T_r / (w_r K_r)
    rear = chassis.w_r * k[2] * k[3] / (k[2] + k[3])
    tf = transfer * front / (front + rear)
    tr = transfer - tf
    return [base[0] - tf, base[1] + tf, base[2] - tr, base[3] + tr]


@attrs.frozen
class SuspensionSweep:
    """Posture rows ``(front ride height, rear ride height, roll, pitch, heave)`` per load value."""

    added: np.ndarray = attrs.field(eq=False)
    downforce: np.ndarray = attrs.field(eq=False)  # (n, 5)
    transfer: np.ndarray = attrs.field(eq=False)
    lateral: np.ndarray = attrs.field(eq=False)  # (n, 5)


def sweep(
    suspension: Any, chassis: Any, max_added: float = 10e3, max_transfer: float = 6e3, n: int = 41
) -> SuspensionSweep:
    added = np.linspace(0.0, max_added, n)
    transfer = np.linspace(-max_transfer, max_transfer, n)
    down = np.array([_posture_values(suspension, chassis, downforce_loads(suspension, chassis, d)) for d in added])
    lat = np.array([_posture_values(suspension, chassis, transfer_loads(suspension, chassis, t)) for t in transfer])
    return SuspensionSweep(added, down, transfer, lat)


def plot(suspension: Any, chassis: Any, out_dir: str | Path, name: str = "suspension") -> list[Path]:
    """Write ``NAME_ride_heights.png``: ride heights versus added load, roll and pitch versus transfer."""
    s = sweep(suspension, chassis)
    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    ax1.plot(s.added / 1e3, s.downforce[:, 0] * 1e3, label="front ride height (P5)")
    ax1.plot(s.added / 1e3, s.downforce[:, 1] * 1e3, label="rear ride height (P3, P4)")
    ax1.set(xlabel="added vertical load, 28 % front (kN)", ylabel="mm", title=f"{name}: ride heights")
    ax2.plot(s.transfer / 1e3, np.degrees(s.lateral[:, 2]), label="roll (right down +)")
    ax2.plot(s.transfer / 1e3, np.degrees(s.lateral[:, 3]), label="pitch (nose up +)")
    ax2.set(xlabel="lateral load transfer to the right (kN)", ylabel="deg", title=f"{name}: roll and pitch")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return [save_figure(fig, Path(out_dir) / f"{name}_ride_heights.png")]
