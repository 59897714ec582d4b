"""Example 3: the synthetic Darlington, its mesh, a camber map, and another oval built with OvalSpec.

Run: ``python examples/03_build_track.py [--small]``.

1. Loads the shipped ``tracks/darlington.yaml`` (made by ``python -m racesim.surfaces.darlington``
   from the public facts: 2095 m, 25/23 deg banking, 183/160 m radii, 10 deg of extra camber in
   Turns 2 and 4; MODEL_NOTES section 8) and prints its summary (closure, turns, bankings,
   boundary elevation ranges beside the paper's).
2. Meshes the curved surface (:func:`racesim.surfaces.mesh.track_mesh`: vertices, triangles,
   up-pointing normals, per-vertex camber) and draws it in 3D, coloured by camber.
3. Draws the camber map: the lateral slope of the road (deg, positive rising to the right,
   i.e. toward the outside of this anticlockwise oval) over ``s`` and ``n``, for the curved and
   the flat variant; on the curved one the slope grows toward the outer wall in Turns 2 and 4.
4. Builds another oval with :class:`racesim.surfaces.darlington.OvalSpec`: the same layout with
   28 deg banking at both ends and 14 deg of camber variation, solved by
   :func:`~racesim.surfaces.darlington.generate` (closure, rises and camber constant), written as
   a track file and loaded back through :func:`racesim.track.load_track` (whose checks it must
   pass). Small mode: ``ds = 25 m`` instead of 2.5 m (a rough but closed track, in seconds).

Writes ``03_build_track/``: ``darlington_mesh.png``, ``camber_map.png``, ``my_oval.yaml``,
``my_oval_camber.png``.
"""

from __future__ import annotations

import _common
import numpy as np

from racesim.io import yamlio
from racesim.surfaces.darlington import OvalSpec, camber_variation, generate
from racesim.surfaces.mesh import track_mesh
from racesim.track import load_track, track_summary


def plain(value):
    """Arrays to lists of floats (15 significant digits), recursively, for the YAML writer."""
    if isinstance(value, np.ndarray):
        return [float(f"{x:.15g}") for x in value]
    if isinstance(value, dict):
        return {k: plain(x) for k, x in value.items()}
    return value


def print_summary(track) -> None:
    for k, v in track_summary(track).items():
        if k not in ("kind", "file"):
            print(f"  {k}: {v}")


def camber_grid(surface, n_s: int = 420, n_n: int = 31) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``s`` (n_s,), lateral fraction grid ``n`` (n_n, n_s) from the left to the right boundary, slope (deg)."""
    s = np.linspace(0.0, surface.length, n_s, endpoint=False)
    wl, wr = np.asarray(surface.half_width_left(s)), np.asarray(surface.half_width_right(s))
    frac = np.linspace(0.0, 1.0, n_n)[:, None]
    n = -wl[None, :] + (wl + wr)[None, :] * frac
    S = np.broadcast_to(s, n.shape)
    return s, n, surface.lateral_slope_deg(S, n)


def draw_camber(ax, surface, title: str, vmin: float, vmax: float):
    s, n, slope = camber_grid(surface)
    im = ax.pcolormesh(np.broadcast_to(s, n.shape), n, slope, shading="auto", cmap="viridis", vmin=vmin, vmax=vmax)
    ax.set(xlabel="s (m)", ylabel="n (m, + right = outside)", title=title)
    return im


def main() -> int:
    small = _common.small()
    out = _common.out_dir("03_build_track")
    plt = _common.pyplot()

    print(f"1. the shipped synthetic Darlington ({_common.TRACK.name})")
    track = load_track(_common.TRACK)
    print_summary(track)
    curved, flat = track.surface("curved"), track.surface("flat")

    mesh = track_mesh(curved, ds=10.0 if small else 4.0, n_lat=7 if small else 11)
    print(f"\n2. mesh: {len(mesh.vertices)} vertices, {len(mesh.faces)} triangles; normals point up: "
          f"min n_z = {mesh.normals[:, 2].min():.4f}; camber {mesh.camber_deg.min():.2f} .. "
          f"{mesh.camber_deg.max():.2f} deg; elevation {mesh.elevation.min():.2f} .. {mesh.elevation.max():.2f} m")  # fmt: skip
    fig = plt.figure(figsize=(10, 6))
    ax = fig.add_subplot(projection="3d")
    v = mesh.vertices
    tri = ax.plot_trisurf(v[:, 0], v[:, 1], v[:, 2], triangles=mesh.faces, cmap="viridis", linewidth=0.0)
    tri.set_array(mesh.camber_deg[mesh.faces].mean(axis=1))
    tri.set_clim(float(mesh.camber_deg.min()), float(mesh.camber_deg.max()))
    ax.plot(*mesh.centre.T, color="white", lw=0.8)
    ax.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)", title=f"{track.name}: curved surface mesh (z x 8)")
    ax.set_box_aspect((np.ptp(v[:, 0]), np.ptp(v[:, 1]), 8 * max(np.ptp(v[:, 2]), 1e-3)))
    fig.colorbar(tri, ax=ax, shrink=0.6, label="lateral slope (deg)")
    _common.save(fig, out / "darlington_mesh.png")

    print("\n3. camber map: lateral slope (deg) at mid-Turn 2 (s = 700 m) across the width")
    for name, surf in (("curved", curved), ("flat", flat)):
        wl, wr = float(surf.half_width_left(700.0)), float(surf.half_width_right(700.0))
        ns = np.linspace(-wl, wr, 5)
        slopes = surf.lateral_slope_deg(np.full_like(ns, 700.0), ns)
        print(f"  {name:6s}: " + ", ".join(f"n={a:+.1f} m: {b:.2f}" for a, b in zip(ns, slopes))
              + f"  (variation {camber_variation(surf, 700.0):.2f} deg)")  # fmt: skip
    fig, axes = plt.subplots(2, 1, figsize=(12, 6.5), sharex=True)
    _, _, sl = camber_grid(curved)
    lo, hi = float(np.floor(sl.min())), float(np.ceil(sl.max()))
    im = draw_camber(axes[0], curved, "curved variant (variable camber)", lo, hi)
    draw_camber(axes[1], flat, "flat variant (planar cross-section)", lo, hi)
    axes[0].set_xlabel("")
    for name, s0 in track.landmarks.items():
        axes[0].axvline(s0, color="white", lw=0.6, ls=":")
        axes[0].text(s0, axes[0].get_ylim()[1], name, fontsize=7, rotation=90, va="top", color="white")
    fig.colorbar(im, ax=axes, label="lateral slope (deg, + rising to the right)")
    fig.suptitle(f"{track.name}: camber over s and n")
    _common.save(fig, out / "camber_map.png")

    spec = OvalSpec(
        name="Steeper Darlington (example)",
        ds=25.0 if small else 2.5,
        bank12=28.0,
        bank34=28.0,
        camber_variation_deg=14.0,
        target_outer_range=5.0,
    )
    print(f"\n4. another oval: OvalSpec(bank12={spec.bank12}, bank34={spec.bank34}, "
          f"camber_variation_deg={spec.camber_variation_deg}, ds={spec.ds}) ...")  # fmt: skip
    data, report = generate(spec)
    for k, val in report.items():
        print(f"  solved {k}: {val:.6g}")
    data.pop("reference")  # the generator's "reference" block holds the paper's Darlington figures
    print(
        f"  targets: outer/inner boundary elevation ranges {spec.target_outer_range} / {spec.target_inner_range} m"
        " (both cannot be met with these banks and width: the fit splits the difference)"
    )
    path = out / "my_oval.yaml"
    yamlio.dump(
        path, plain(data), header="# Example oval from examples/03_build_track.py (racesim.surfaces.darlington)\n"
    )
    print(f"wrote {path}")
    mine = load_track(path)
    print_summary(mine)
    fig, ax = plt.subplots(figsize=(12, 3.5))
    _, _, sl = camber_grid(mine.surface("curved"))
    im = draw_camber(ax, mine.surface("curved"), f"{mine.name}: lateral slope", float(sl.min()), float(sl.max()))
    fig.colorbar(im, ax=ax, label="deg")
    fig.tight_layout()
    _common.save(fig, out / "my_oval_camber.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
