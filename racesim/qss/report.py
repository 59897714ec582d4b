"""QSS outputs: the speed-profile CSV and its picture."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np

from racesim.io.atomic import atomic_write_text


def write_profile(out: Path, res: Any) -> None:
    cols = {"s": res.s, "t": res.t, "n": res.n, "speed": res.speed, "apex_speed": res.apex_speed, "ax": res.ax}
    for k, v in res.states.items():
        if k not in cols:
            cols[k] = v
    buf = io.StringIO()
    np.savetxt(buf, np.column_stack(list(cols.values())), delimiter=",", header=",".join(cols), comments="", fmt="%.9g")
    atomic_write_text(out / "speed_profile.csv", buf.getvalue())
    from racesim.io.plotting import pyplot, save_figure

    plt = pyplot()

    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax[0].plot(res.s, res.apex_speed, "k:", label="steady (apex) limit")
    ax[0].plot(res.s, res.speed, "k-", label=f"QSS profile, lap {res.lap_time_s:.2f} s")
    ax[0].set_ylabel("speed (m/s)")
    ax[0].legend(loc="lower left")
    ax[1].plot(res.s, res.ax, "b-")
    ax[1].set_ylabel("a_x (m/s²)")
    ax[1].set_xlabel("distance s (m)")
    for a in ax:
        a.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, out / "speed_profile.png")
