"""The result of an optimal-control solve and its interpolation onto any s grid.

Symbols
-------
=========  =================================================================
``x``      states at the state nodes (collocation points and the lap end), unscaled
``u, z``   controls and algebraic variables at the collocation points, unscaled
``J``      cost ``∮ L ds`` (units of L times m; unscaled)
=========  =================================================================
"""

from __future__ import annotations

from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.ocp import lgr
from racesim.ocp.mesh import Mesh
from racesim.ocp.problem import LapProblem


def interpolate(mesh: Mesh, values: np.ndarray, s: np.ndarray, *, on_nodes: bool) -> np.ndarray:
    """Lagrange interpolation within each interval.

    ``values`` has one column per state node (``on_nodes=True``: polynomial of degree ``N`` through the
    ``N + 1`` nodes of the interval) or per collocation point (``on_nodes=False``: degree ``N - 1``
    through the ``N`` collocation points, extrapolated over the last part of the interval).
    """
    values = np.atleast_2d(np.asarray(values, dtype=float))
    s = np.asarray(s, dtype=float).reshape(-1)
    out = np.zeros((values.shape[0], s.size))
    k, tau = mesh.locate(s)
    deg = mesh.degrees[k]
    off = mesh.offsets
    for N in np.unique(deg):
        sel = np.flatnonzero(deg == N)
        ref = lgr.nodes(int(N)) if on_nodes else lgr.points(int(N))
        M = lgr.lagrange_matrix(ref, tau[sel])
        idx = off[k[sel]][:, None] + np.arange(len(ref))[None, :]
        out[:, sel] = np.einsum("vsi,si->vs", values[:, idx], M)
    return out


@attrs.define(eq=False)
class OCPSolution:
    """States, controls, algebraics and diagnostics of one solve (possibly incomplete)."""

    problem: LapProblem
    mesh: Mesh
    x: np.ndarray
    u: np.ndarray
    z: np.ndarray
    J: float
    status: str
    converged: bool
    iterations: int
    build_time: float
    solve_time: float
    max_violation: float
    parameters: np.ndarray
    #: True when the solve was interrupted (SIGINT/KeyboardInterrupt or a stopping callback)
    incomplete: bool = False
    #: max violation (scaled, as ``max_violation``) of the point the solve started from
    start_violation: float = float("nan")
    #: max relative collocation error over the intervals (None until estimated)
    mesh_error: float | None = None
    interval_errors: np.ndarray | None = None
    #: scaled NLP primal and duals (for warm starts on the same mesh)
    w: np.ndarray | None = None
    lam_x: np.ndarray | None = None
    lam_g: np.ndarray | None = None
    backend: str = ""
    stats: dict[str, Any] = attrs.field(factory=dict)
    #: one entry per mesh-refinement pass: intervals, points, J, iterations, mesh error
    history: list[dict[str, Any]] = attrs.field(factory=list)

    @property
    def s_nodes(self) -> np.ndarray:
        """s (m) of the state nodes."""
        return self.mesh.state_nodes()

    @property
    def s_collocation(self) -> np.ndarray:
        """s (m) of the collocation points (controls, algebraics)."""
        return self.mesh.collocation_points()

    def state(self, name: str) -> np.ndarray:
        return self.x[self.problem.states.index[name]]

    def control(self, name: str) -> np.ndarray:
        return self.u[self.problem.controls.index[name]]

    def algebraic(self, name: str) -> np.ndarray:
        return self.z[self.problem.algebraics.index[name]]

    def final(self, name: str) -> float:
        """Value of a state at the lap end (e.g. the lap time of a non-periodic time state)."""
        return float(self.state(name)[-1])

    def sample(self, s: np.ndarray, *, outputs: bool = True) -> dict[str, np.ndarray]:
        """Name -> values at ``s`` (m): ``"s"``, every state, control, algebraic and the problem's outputs."""
        s = np.asarray(s, dtype=float).reshape(-1)
        pb = self.problem
        X = interpolate(self.mesh, self.x, s, on_nodes=True)
        U = interpolate(self.mesh, self.u, s, on_nodes=False) if pb.nu else np.zeros((0, s.size))
        Z = interpolate(self.mesh, self.z, s, on_nodes=False) if pb.nz else np.zeros((0, s.size))
        out: dict[str, np.ndarray] = {"s": s}
        for group, arr in ((pb.states, X), (pb.controls, U), (pb.algebraics, Z)):
            out.update({n: arr[i] for i, n in enumerate(group.names)})
        if outputs and pb.outputs is not None and s.size:
            q = np.asarray(pb.local_data(s), dtype=float).reshape(-1, s.size)
            res = pb.outputs.map(s.size)(X, Z, U, q, self.parameters)
            res = res if isinstance(res, (list, tuple)) else [res]
            if len(res) == 1:
                arr = np.asarray(ca.DM(res[0])).reshape(-1, s.size)
                names = pb.output_names or tuple(f"out{i}" for i in range(arr.shape[0]))
                out.update({n: arr[i] for i, n in enumerate(names)})
            else:
                names = pb.output_names or tuple(pb.outputs.name_out(i) for i in range(len(res)))
                out.update({n: np.asarray(ca.DM(r)).reshape(-1) for n, r in zip(names, res)})
        return out

    def summary(self) -> str:
        err = "n/a" if self.mesh_error is None else f"{self.mesh_error:.2e}"
        return (
            f"{self.status}: J = {self.J:.9g}, {self.iterations} iterations, {self.mesh.intervals} intervals "
            f"({self.mesh.n_collocation} points), build {self.build_time:.2f} s, solve {self.solve_time:.2f} s, "
            f"max violation {self.max_violation:.1e}, mesh error {err}"
        )
