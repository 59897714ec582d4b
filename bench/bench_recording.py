"""Benchmark: log one lap at 100 Hz to an .rrd file (issue [H]; target under 2 s).

A banked oval mesh of 1800 vertices, the racing line, the animated car pose and 30 scalar series
on the time and distance timelines. Prints the logging time, the time including ``import rerun``
and the file size. Run: ``.venv/bin/python bench/bench_recording.py [--out FILE] [--hz 100]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

T_START = time.perf_counter()
from racesim import recording  # noqa: E402  (timed: imports rerun)
from racesim.io.recording import CORNERS, Recording  # noqa: E402

T_IMPORT = time.perf_counter() - T_START

RADIUS, WIDTH, BANK_DEG = 250.0, 18.0, 12.0
STATIONS, ACROSS = 300, 6  # 1800 vertices


def oval(theta: np.ndarray, n: np.ndarray) -> np.ndarray:
    """A stretched banked ring, z down, m (x stretched so curvature varies)."""
    beta = np.radians(BANK_DEG * (0.6 + 0.4 * np.cos(2 * theta)))
    r = RADIUS + n * np.cos(beta)
    return np.stack([1.4 * r * np.cos(theta), r * np.sin(theta), -n * np.sin(beta)], axis=-1)


def surface() -> dict[str, np.ndarray]:
    th = np.linspace(0, 2 * np.pi, STATIONS, endpoint=False)
    n = np.linspace(-WIDTH / 2, WIDTH / 2, ACROSS)
    TH, N = np.meshgrid(th, n, indexing="ij")
    v = oval(TH, N).reshape(-1, 3)
    i = np.arange(STATIONS)[:, None]
    j = np.arange(ACROSS - 1)[None, :]
    a, b = i * ACROSS + j, ((i + 1) % STATIONS) * ACROSS + j
    faces = np.concatenate([np.stack([a, b, b + 1], -1), np.stack([a, b + 1, a + 1], -1)]).reshape(-1, 3)
    closed = np.append(th, 2 * np.pi)
    return {
        "vertices": v,
        "faces": faces,
        "normals": np.tile([0.0, 0.0, -1.0], (v.shape[0], 1)),
        "camber_deg": (BANK_DEG * (0.6 + 0.4 * np.cos(2 * TH))).reshape(-1),
        "elevation": -v[:, 2],
        "left": oval(closed, np.full_like(closed, -WIDTH / 2)),
        "right": oval(closed, np.full_like(closed, WIDTH / 2)),
        "centre": oval(closed, np.zeros_like(closed)),
    }


def lap(hz: float) -> dict[str, np.ndarray]:
    th_dense = np.linspace(0, 2 * np.pi, 20001)
    pts = oval(th_dense, np.zeros_like(th_dense))
    s_dense = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    speed = lambda s: 55.0 + 6.0 * np.cos(4 * np.pi * s / s_dense[-1])  # noqa: E731
    t_dense = np.concatenate([[0], np.cumsum(2 * np.diff(s_dense) / (speed(s_dense[1:]) + speed(s_dense[:-1])))])
    t = np.arange(0.0, t_dense[-1], 1.0 / hz)
    s = np.interp(t, t_dense, s_dense)
    th = np.interp(s, s_dense, th_dense)
    n = 3.0 * np.sin(3 * th)
    pos = oval(th, n)
    normal = np.tile([0.0, 0.0, -1.0], (t.size, 1))
    series = {"speed": speed(s), "power": 500 + 100 * np.sin(th), "lateral": n}
    for k, c in enumerate(CORNERS):
        series[f"loads/{c}"] = -4000 - 500 * np.sin(th + k)
        series[f"forces_x/{c}"] = 800 * np.cos(th + k)
        series[f"forces_y/{c}"] = 3000 * np.sin(2 * th + k)
        series[f"slip_ratio/{c}"] = 0.02 * np.sin(th + k)
        series[f"slip_angle/{c}"] = 2.0 * np.cos(th + k)
    series |= {
        "ride_height/front": 0.05 + 0.01 * np.sin(th),
        "ride_height/rear": 0.07 + 0.01 * np.cos(th),
        "roll": 1.5 * np.sin(2 * th),
        "side_slip": 0.8 * np.cos(2 * th),
        "aero/drag": 1800 + 100 * np.sin(th),
        "aero/downforce_front": 2500 + 200 * np.cos(th),
        "aero/downforce_rear": 2700 + 200 * np.sin(th),
    }
    return {"t": t, "s": s, "position": pos, "normal": normal, "series": series}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="output .rrd (default: a temporary file)")
    ap.add_argument("--hz", type=float, default=100.0)
    args = ap.parse_args()
    surf, run = surface(), lap(args.hz)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out) if args.out else Path(tmp) / "bench.rrd"
        t0 = time.perf_counter()
        with Recording(out) as rec:
            rec.log_track(surf)
            rec.log_run("bench", t=run["t"], s=run["s"], position=run["position"], normal=run["normal"],
                        series=run["series"])  # fmt: skip
        elapsed = time.perf_counter() - t0
        size = out.stat().st_size
        info = recording.summarize(out)
    print(
        f"recording: {run['t'].size} samples ({args.hz:g} Hz, lap {run['t'][-1]:.2f} s), "
        f"{surf['vertices'].shape[0]} mesh vertices, {len(run['series'])} series"
    )
    print(f"  logging + write {elapsed:.3f} s (target < 2 s), import rerun {T_IMPORT:.3f} s")
    print(f"  file {size / 1e6:.2f} MB, {len(info)} entities")


if __name__ == "__main__":
    main()
