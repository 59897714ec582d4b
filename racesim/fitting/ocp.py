"""The track-fitting optimal-control problem (paper Sections 2–3, refs [19, 21]; MODEL_NOTES §6).

Independent variable ``s`` on ``N`` equal steps ``h`` (``h`` is a decision variable, so the fitted
length is ``L = N h``); periodic node index (``k + N`` is node ``k`` with ``theta + 2 pi turns``).

States at node k
    ``x_C = (x, y, z)`` centre line (inertial, z down, m); ``theta, mu, phi`` Euler angles of the
    Darboux frame (eq. 3, rad); half-widths ``w_l, w_r`` (m); camber heights ``b_j`` (m) with
    ``a_j = b_j / W^j`` (eq. 40, ``W`` = :data:`CAMBER_SCALE`), ``j = 2, 3, 4``.
Controls
    The second derivatives of the Euler angles, half-widths and ``b_j``, as central second
    differences ``u_k = (z_{k+1} - 2 z_k + z_{k-1}) / h0^2`` (``h0`` the initial step, so the
    penalty weights do not depend on ``h``); their integral squares are the penalties.
Dynamics (eq. 5 with the MODEL_NOTES §1 tangent ``t = (c_theta c_mu, s_theta c_mu, -s_mu)``)
    ``x_C' = t``, collocated by Simpson's rule on each step with the mid-step angles from the
    4-point cubic interpolant ``(-E_{k-1} + 9 E_k + 9 E_{k+1} - E_{k+2}) / 16`` (4th order, the
    same accuracy as the periodic quintic spline the track file uses, so the exported track closes).
Closure
    ``x_C(L) = x_C(0)`` (the Simpson step from node N-1 ends on node 0), heading ``theta(L) =
    theta(0) + 2 pi turns``, ``mu, phi`` and all other states periodic. ``turns`` is the survey's
    own winding (:func:`racesim.fitting.projection.initial_guess`): +-1 for a simple circuit, 0 for
    a figure of eight (a plan-view survey of a lap over a bridge).
Cost (least squares in metres)
    Each survey point ``P`` has a fixed interval and fraction ``(k, tau)`` from
    :func:`racesim.fitting.projection.project` (stations and boundaries near their own ``s``);
    states at ``s = (k + tau) h`` come from the 4-point Lagrange cubic through nodes
    ``k-1..k+2``; ``d = R^T (P - x_C)`` are its frame components
    ``(d_t, d_n, d_m)`` and ``m(n) = sum_j b_j (n / W)^j``:

    * centre station: ``w_centre |d|^2``; a boundaries' midpoint (edges3d, cloud) only
      ``w_centre (d_t^2 + d_n^2)``: it fixes the line's lateral gauge (else ``w_l, w_r`` and the
      line could slide together) and the along-track parametrisation, while with camber the
      midpoint of two raised edges lies above the centre line along ``m``;
    * left/right boundary: ``w_edge [(d_n -+ w)^2 + (d_m - m(-+w))^2]`` (no along-track term: a
      boundary point's pairing across the road is arbitrary);
    * cloud point: ``w_cloud rho(d_m - m(d_n))`` (height above the model surface along ``m``),
      ``rho(r) = 2 delta^2 (sqrt(1 + (r/delta)^2) - 1)`` the pseudo-Huber loss (quadratic below
      ``delta``, linear above: 1 m outliers pull with a bounded force);
    * ``sum_k h0 [reg_euler (u_theta^2 + u_mu^2) + reg_bank u_phi^2 + reg_width |u_w|^2 + reg_camber |u_b|^2 + ridge |b|^2]``.

Every interval is one small SX Function (its survey points padded to a common count) mapped over
the steps (PERF_NOTES: mapped functions build in seconds); the NLP is MX. The Hessian of the
Lagrangian is assembled from per-interval blocks by one constant sparse matrix (CasADi's own MX
Hessian of the mapped graph took seconds per evaluation). ``hessian="exact"`` (default) or
``"gauss-newton"`` (data terms ``J^T rho''(r) J`` only; same optimum, the gradient is exact; it
diverged on the synthetic Darlington, so it is not the default).

Continuation (MODEL_NOTES §10) with a cloud: a first solve with ``huber_start x delta`` (almost
least squares: the initial camber misfit is well beyond ``delta`` and the linear branch of the
loss gives IPOPT little curvature), then the final ``delta`` warm-started from it.

Symbols: ``h`` step (m), ``N`` nodes, ``L`` length (m), ``W`` camber scale (m), ``delta`` Huber scale (m).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import attrs
import casadi as ca
import numpy as np

from racesim.core.errors import SolveError
from racesim.core.fields import choice, integer
from racesim.core.params import check_declared, quantity
from racesim.fitting.projection import Guess, Hints, lateral, project, station_hints
from racesim.fitting.survey import Survey

#: Lateral scale of the camber heights b_j = a_j W^j, m (about half a NASCAR oval's width).
CAMBER_SCALE = 7.5
NZ = 11  # x, y, z, theta, mu, phi, w_l, w_r, b2, b3, b4
_E = slice(3, 6)
_W = slice(6, 8)
_B = slice(8, 11)


@attrs.frozen(kw_only=True)
class FitOptions:
    """Weights and settings of the fit (defaults: MODEL_NOTES §6 practice, tuned on the synthetic Darlington).

    Declared like every options class (:mod:`racesim.core.params`, :mod:`racesim.core.fields`): the
    command line of ``racesim fit-track`` reads its defaults and help from here, and a value out of
    range is a :class:`ConfigError` naming the option.
    """

    step: float | None = quantity(
        "m", "grid step in s; auto: chosen from the survey by racesim.fitting.run.default_step",
        lower=0.0, lower_open=True, auto=True,
    )  # fmt: skip
    surface: str = choice("surface variant to fit", ("flat", "curved"), default="curved")
    w_centre: float = quantity("1/m^2", "weight of the centre stations", default=1.0, lower=0.0, lower_open=True)
    w_edge: float = quantity("1/m^2", "weight of the boundary points", default=1.0, lower=0.0, lower_open=True)
    w_cloud: float = quantity("1/m^2", "weight of the cloud points", default=1.0, lower=0.0, lower_open=True)
    # 3e5 and 1e5 on the synthetic Darlington: 1e6 / 1e4 gave Omega_z 1.8 % and dOmega_x (= phi'', the
    # road's twist rate, which with n tilts the path's vertical curvature) 43 % RMS error; these give 1.2 % and 14 %
    reg_euler: float = quantity(
        "m^3/rad^2", "penalty on the integrals of theta''^2 and mu''^2 (cost in m^2)", default=3e5, lower=0.0
    )
    reg_bank: float = quantity("m^3/rad^2", "penalty on the integral of phi''^2", default=1e5, lower=0.0)
    reg_width: float = quantity("m^3", "penalty on the half-widths' second derivatives", default=1e5, lower=0.0)
    reg_camber: float = quantity("m^3", "penalty on the camber heights' second derivatives", default=1e5, lower=0.0)
    ridge_camber: float = quantity("1/m", "ridge on the camber heights b_j", default=1e-4, lower=0.0)
    huber_delta: float = quantity(
        "m", "pseudo-Huber scale of the cloud heights", default=0.05, lower=0.0, lower_open=True
    )
    outside_margin: float = quantity(
        "m", "cloud points beyond the boundaries by more are rejected", default=0.5, lower=0.0
    )
    max_iter: int = integer("-", "IPOPT iteration limit", default=300, lower=1)
    tol: float = quantity("-", "IPOPT tolerance", default=1e-7, lower=0.0, lower_open=True)
    print_level: int = integer("-", "IPOPT print level (0: silent, 5: one line per iteration)", default=0,
                               lower=0, upper=12)  # fmt: skip
    reproject: int = integer("-", "extra re-association passes after the first solve", default=0, lower=0)
    huber_start: float = quantity(
        "-", "continuation: first solve with huber_start x huber_delta (1: none)", default=10.0, lower=1.0
    )
    hessian: str = choice("Hessian of the fit", ("exact", "gauss-newton"), default="exact")

    def __attrs_post_init__(self) -> None:
        check_declared(self)


@attrs.frozen
class FitResult:
    """Fitted node values (N,), the step, the associations and IPOPT's statistics."""

    h: float
    p: np.ndarray = attrs.field(eq=False)  # (N, 3)
    theta: np.ndarray = attrs.field(eq=False)
    mu: np.ndarray = attrs.field(eq=False)
    phi: np.ndarray = attrs.field(eq=False)
    wl: np.ndarray = attrs.field(eq=False)
    wr: np.ndarray = attrs.field(eq=False)
    a: np.ndarray = attrs.field(eq=False)  # (3, N): a2, a3, a4
    turns: int
    status: str
    success: bool
    iterations: int
    wall_time: float
    build_time: float
    cloud_used: np.ndarray | None = attrs.field(eq=False, default=None)  # mask of cloud points fitted
    rejected_outside: int = 0
    #: True when ``should_stop`` ended the fit (Ctrl-C): the values are the last IPOPT iterate
    interrupted: bool = False

    @property
    def n(self) -> int:
        return len(self.theta)

    @property
    def length(self) -> float:
        return self.n * self.h


def _rotation(theta: Any, mu: Any, phi: Any) -> Any:
    """Eq. (3), ``R = Rz(theta) Ry(mu) Rx(phi)``, columns t, n, m (CasADi)."""
    ct, st, cm, sm, cp, sp = ca.cos(theta), ca.sin(theta), ca.cos(mu), ca.sin(mu), ca.cos(phi), ca.sin(phi)
    return ca.vertcat(
        ca.horzcat(ct * cm, ct * sm * sp - st * cp, ct * sm * cp + st * sp),
        ca.horzcat(st * cm, st * sm * sp + ct * cp, st * sm * cp - ct * sp),
        ca.horzcat(-sm, cm * sp, cm * cp),
    )


def _tangent(E: Any) -> Any:
    return ca.vertcat(ca.cos(E[0]) * ca.cos(E[1]), ca.sin(E[0]) * ca.cos(E[1]), -ca.sin(E[1]))  # eq. (5)


def lagrange_weights(tau: np.ndarray) -> np.ndarray:
    """Cubic Lagrange weights on nodes -1, 0, 1, 2 at ``tau`` in [0, 1]: (4, M)."""
    t = np.asarray(tau, float)
    return np.vstack(
        [
            -t * (t - 1) * (t - 2) / 6,
            (t + 1) * (t - 1) * (t - 2) / 2,
            -(t + 1) * t * (t - 2) / 2,
            (t + 1) * t * (t - 1) / 6,
        ]
    )


def _camber(b: Any, n: Any) -> Any:
    x = n / CAMBER_SCALE
    return x * x * (b[0] + x * (b[1] + x * b[2]))


def _residual(name: str, z: Any, obs: Any) -> Any:
    """Residual of one survey point of family ``name`` from the interpolated states ``z`` (NZ)."""
    R = _rotation(z[3], z[4], z[5])
    d = R.T @ (obs - z[0:3])
    b, wl, wr = z[_B], z[6], z[7]
    if name == "centre":
        return d
    if name == "midpoint":
        return d[0:2]
    if name == "left":
        return ca.vertcat(d[1] + wl, d[2] - _camber(b, -wl))
    if name == "right":
        return ca.vertcat(d[1] - wr, d[2] - _camber(b, wr))
    return d[2] - _camber(b, d[1])


def _loss(name: str, r: Any, delta: float) -> Any:
    if name == "cloud":
        return 2 * delta * delta * (ca.sqrt(1 + (r / delta) ** 2) - 1)  # pseudo-Huber
    return ca.sumsqr(r)


class _Assoc:
    """Interval, Lagrange weights and observations of one family of survey points, padded per interval."""

    def __init__(self, points: np.ndarray, g: Guess, hints: Hints | None = None) -> None:
        k, tau, s = project(points, g, hints)
        self.k, self.tau, self.s = k, tau, s
        self.m = len(points)
        N = g.n
        order = np.argsort(k, kind="stable")
        counts = np.bincount(k, minlength=N)
        self.pmax = max(1, int(counts.max()))
        slot = np.arange(self.m) - np.repeat(np.cumsum(counts) - counts, counts)
        kk = k[order]
        self.W = np.zeros((4 * self.pmax, N))
        self.O = np.zeros((3 * self.pmax, N))
        self.M = np.zeros((self.pmax, N))
        lw = lagrange_weights(tau[order])
        for j in range(4):
            self.W[4 * slot + j, kk] = lw[j]
        for j in range(3):
            self.O[3 * slot + j, kk] = points[order, j]
        self.M[slot, kk] = 1.0


def _interval_functions(assoc: dict[str, _Assoc], weights: dict[str, float], opt: FitOptions, h0: float) -> tuple:
    """Per-interval SX Functions: (stencil, h, data) -> (cost, Simpson residual) and the Lagrangian Hessian."""
    zs = [ca.SX.sym(f"z{j}", NZ) for j in range(4)]
    h = ca.SX.sym("h")
    v = ca.vertcat(*zs, h)
    nv = 4 * NZ + 1
    Em = (-zs[0][_E] + 9 * zs[1][_E] + 9 * zs[2][_E] - zs[3][_E]) / 16
    simpson = zs[2][0:3] - zs[1][0:3] - h / 6 * (_tangent(zs[1][_E]) + 4 * _tangent(Em) + _tangent(zs[2][_E]))
    d2 = zs[0] - 2 * zs[1] + zs[2]  # eq.: controls u_k = d2 / h0^2
    h3 = h0**3
    reg = opt.reg_euler / h3 * ca.sumsqr(d2[3:5]) + opt.reg_bank / h3 * d2[5] ** 2
    reg += opt.reg_width / h3 * ca.sumsqr(d2[_W])
    reg += opt.reg_camber / h3 * ca.sumsqr(d2[_B]) + opt.ridge_camber * h0 * ca.sumsqr(zs[1][_B])
    sigma = ca.SX.sym("sigma")
    lam = ca.SX.sym("lam", 3)
    cost = reg
    hess = sigma * ca.hessian(reg, v)[0] + ca.hessian(ca.dot(lam, simpson), v)[0]
    data = []
    zp = ca.SX.sym("zp", NZ)
    op = ca.SX.sym("op", 3)
    for name, a in assoc.items():
        r = _residual(name, zp, op)
        loss = _loss(name, r, opt.huber_delta)
        if opt.hessian == "exact":
            hz_point = ca.hessian(loss, zp)[0]
        else:  # Gauss-Newton: J^T rho''(r) J, positive semi-definite
            J = ca.jacobian(r, zp)
            rho2 = 2.0 / (1 + (r / opt.huber_delta) ** 2) ** 1.5 if name == "cloud" else 2.0 * ca.DM.ones(r.numel())
            hz_point = J.T @ (J * ca.repmat(rho2, 1, NZ))
        point = ca.Function(f"point_{name}", [zp, op], [loss, hz_point])
        W = ca.SX.sym(f"W_{name}", 4 * a.pmax)
        O = ca.SX.sym(f"O_{name}", 3 * a.pmax)
        M = ca.SX.sym(f"M_{name}", a.pmax)
        data += [W, O, M]
        hz = ca.SX(4 * NZ, 4 * NZ)
        for j in range(a.pmax):
            w = W[4 * j : 4 * j + 4]
            z = w[0] * zs[0] + w[1] * zs[1] + w[2] * zs[2] + w[3] * zs[3]
            lj, Hj = point(z, O[3 * j : 3 * j + 3])
            cost += weights[name] * M[j] * lj
            hz += (weights[name] * M[j]) * ca.kron(w @ w.T, Hj)
        hess += sigma * ca.diagcat(hz, ca.SX(1, 1))
    F = ca.Function("fit_interval", [*zs, h, *data], [cost])
    S = ca.Function("fit_simpson", [*zs, h], [simpson])
    H = ca.Function("fit_interval_hess", [*zs, h, *data, sigma, lam], [ca.densify(hess)])
    assert hess.shape == (nv, nv)
    return F, S, H


def _hessian_assembly(N: int) -> tuple[ca.Sparsity, ca.DM]:
    """Upper-triangular global sparsity and the 0/1 matrix summing interval blocks into its nonzeros."""
    nv = 4 * NZ + 1
    k = np.arange(N)
    loc = np.arange(nv)
    glob = np.empty((N, nv), dtype=np.int64)
    for j in range(4):
        node = (k + j - 1) % N
        glob[:, j * NZ : (j + 1) * NZ] = node[:, None] * NZ + loc[None, :NZ]
    glob[:, -1] = NZ * N
    a = np.repeat(loc, nv)  # block row
    b = np.tile(loc, nv)  # block column
    rows = glob[:, a]
    cols = glob[:, b]
    src = k[:, None] * nv * nv + b[None, :] * nv + a[None, :]  # index in vec(H map output)
    keep = rows <= cols
    r, c, s = rows[keep], cols[keep], src[keep]
    nx = NZ * N + 1
    pair = r * nx + c
    uniq, pos = np.unique(pair, return_inverse=True)
    sp = ca.Sparsity.triplet(nx, nx, list(map(int, uniq // nx)), list(map(int, uniq % nx)))
    # nonzero index of each unique pair in the sparsity's (column-major) order
    order = np.lexsort((uniq // nx, uniq % nx))
    nz_of_uniq = np.empty(len(uniq), dtype=np.int64)
    nz_of_uniq[order] = np.arange(len(uniq))
    import scipy.sparse as sps

    A = sps.csc_matrix((np.ones(len(s)), (nz_of_uniq[pos], s)), shape=(len(uniq), N * nv * nv))
    A.sum_duplicates()
    A_dm = ca.DM(ca.Sparsity(A.shape[0], A.shape[1], A.indptr.tolist(), A.indices.tolist()), A.data)
    return sp, A_dm


def build_nlp(sv: Survey, g: Guess, b0: np.ndarray, cloud_mask: np.ndarray | None, opt: FitOptions) -> dict[str, Any]:
    """The NLP (``nlp``, custom ``hess_lag``, bounds, ``x0``, ``Z0``, associations) of one solve."""
    N = g.n
    centre = "midpoint" if sv.centre_is_midpoint else "centre"
    hints = station_hints(sv, g.n * g.h)
    assoc = {name: _Assoc(pts, g, hints) for name, pts in ((centre, sv.centre), ("left", sv.left), ("right", sv.right))}
    if sv.cloud is not None and cloud_mask is not None and cloud_mask.any():
        assoc["cloud"] = _Assoc(sv.cloud[cloud_mask], g)
    weights = {
        "centre": opt.w_centre,
        "midpoint": opt.w_centre,
        "left": opt.w_edge,
        "right": opt.w_edge,
        "cloud": opt.w_cloud,
    }
    F, S, H = _interval_functions(assoc, weights, opt, g.h)
    data_vals = [ca.DM(m) for a in assoc.values() for m in (a.W, a.O, a.M)]
    Z0 = np.vstack([g.p.T, g.theta, g.mu, g.phi, g.wl, g.wr, b0])
    off = ca.DM.zeros(NZ, 1)
    off[3] = 2 * math.pi * g.turns

    def stencils(X: Any) -> list[Any]:
        Z = ca.reshape(X[: NZ * N], NZ, N) + ca.DM(Z0)
        Zext = ca.horzcat(Z[:, N - 1] - off, Z, Z[:, 0] + off, Z[:, 1] + off)  # columns: nodes -1 .. N+1
        return [Zext[:, j : j + N] for j in range(4)]

    X = ca.MX.sym("x", NZ * N + 1)
    cost_all = F.map(N)(*stencils(X), X[-1], *data_vals)
    G = S.map(N)(*stencils(X), X[-1])
    nlp = {"x": X, "f": ca.sum2(cost_all), "g": ca.vec(G)}
    sp, A = _hessian_assembly(N)
    sig = ca.MX.sym("lam_f")
    lam = ca.MX.sym("lam_g", 3 * N)
    Hb = H.map(N)(*stencils(X), X[-1], *data_vals, sig, ca.reshape(lam, 3, N))
    hess = ca.MX(sp, ca.mtimes(A, ca.vec(Hb)))
    hess_fn = ca.Function("hess_lag", [X, ca.MX.sym("p", 0), sig, lam], [hess], ["x", "p", "lam_f", "lam_g"], ["hess"])
    lbx = -np.inf * np.ones((NZ, N))
    ubx = np.inf * np.ones((NZ, N))
    lbx[_W, :] = 0.05 - Z0[_W, :]
    lbx[4:6, :] = -1.2 - Z0[4:6, :]
    ubx[4:6, :] = 1.2 - Z0[4:6, :]
    if opt.surface == "flat":
        lbx[_B, :] = 0.0
        ubx[_B, :] = 0.0
    lbx = np.r_[lbx.ravel(order="F"), 0.8 * g.h]
    ubx = np.r_[ubx.ravel(order="F"), 1.25 * g.h]
    x0 = np.r_[np.zeros(NZ * N), g.h]
    return {"nlp": nlp, "hess_lag": hess_fn, "lbx": lbx, "ubx": ubx, "x0": x0, "Z0": Z0, "assoc": assoc}


def _solve_once(
    sv: Survey,
    g: Guess,
    b0: np.ndarray,
    cloud_mask: np.ndarray | None,
    opt: FitOptions,
    should_stop: Callable[[], bool] | None = None,
) -> tuple:
    """One IPOPT solve; with ``should_stop`` an iteration callback stops IPOPT once it returns True
    and the last iterate is returned (stats ``return_status`` 'interrupted')."""
    t0 = time.perf_counter()
    prob = build_nlp(sv, g, b0, cloud_mask, opt)
    nlp, hess_fn, lbx, ubx, x0, Z0, assoc = (prob[k] for k in ("nlp", "hess_lag", "lbx", "ubx", "x0", "Z0", "assoc"))
    N = g.n
    ipopt = {
        "print_level": opt.print_level,
        "sb": "yes",
        "max_iter": opt.max_iter,
        "tol": opt.tol,
        "mumps_pivot_order": 6,
        "print_timing_statistics": "no",
    }
    options: dict[str, Any] = {"ipopt": ipopt, "print_time": False, "hess_lag": hess_fn}
    recorder = None
    if should_stop is not None:
        from racesim.ocp.run import IterationRecorder

        def poll(_it: int) -> None:
            recorder.stop = recorder.stop or bool(should_stop())

        recorder = IterationRecorder(int(nlp["x"].numel()), int(nlp["g"].numel()), 0, line=poll)
        options["iteration_callback"] = recorder
        recorder.stop = bool(should_stop())
    solver = ca.nlpsol("track_fit", "ipopt", nlp, options)
    build = time.perf_counter() - t0
    t1 = time.perf_counter()
    sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=0, ubg=0)
    wall = time.perf_counter() - t1
    stats = dict(solver.stats())
    x = np.asarray(sol["x"]).ravel()
    if recorder is not None and recorder.stop:
        stats["return_status"], stats["success"] = "interrupted", False
        if "x" in recorder.last:
            x = np.asarray(recorder.last["x"]).ravel()
    Zs = x[: NZ * N].reshape(N, NZ).T + Z0
    return Zs, float(x[-1]), stats, build, wall, assoc


def fit(
    sv: Survey, g: Guess, opt: FitOptions | None = None, *, should_stop: Callable[[], bool] | None = None
) -> FitResult:
    """Solve the fitting OCP from the initial guess ``g`` (see the module docstring).

    ``should_stop`` (polled every IPOPT iteration) ends the fit early: the result is the last
    iterate with ``interrupted`` set and status 'interrupted'.
    """
    opt = opt or FitOptions()
    mask = None
    rejected = 0
    if sv.cloud is not None:
        n = lateral(sv.cloud, g)
        _, _, s = project(sv.cloud, g)
        wl = np.interp(s, np.arange(g.n) * g.h, g.wl, period=g.n * g.h)
        wr = np.interp(s, np.arange(g.n) * g.h, g.wr, period=g.n * g.h)
        mask = (n > -wl - opt.outside_margin) & (n < wr + opt.outside_margin)
        rejected = int((~mask).sum())
    b0 = np.zeros((3, g.n))
    build_total = wall_total = 0.0
    iters = 0
    stages = [opt] * (1 + max(0, opt.reproject))
    if sv.cloud is not None and opt.huber_start > 1.0:
        stages.insert(0, attrs.evolve(opt, huber_delta=opt.huber_delta * opt.huber_start, tol=max(opt.tol, 1e-5)))
    for stage in stages:
        Zs, h, stats, build, wall, _assoc = _solve_once(sv, g, b0, mask, stage, should_stop)
        build_total += build
        wall_total += wall
        iters += int(stats.get("iter_count", 0))
        g = Guess(h, Zs[0:3].T, Zs[3], Zs[4], Zs[5], Zs[6], Zs[7], g.turns)
        b0 = Zs[_B]
        if stats.get("return_status") == "interrupted":
            break
    status = str(stats.get("return_status", "unknown"))
    if status in ("Invalid_Number_Detected", "Error_In_Step_Computation") or not np.all(np.isfinite(Zs)):
        raise SolveError(f"the fitting NLP failed: IPOPT {status}")
    scale = CAMBER_SCALE ** np.arange(2, 5)[:, None]
    return FitResult(
        h=h,
        p=Zs[0:3].T,
        theta=Zs[3],
        mu=Zs[4],
        phi=Zs[5],
        wl=Zs[6],
        wr=Zs[7],
        a=Zs[_B] / scale,
        turns=g.turns,
        status=status,
        success=bool(stats.get("success", False)),
        iterations=iters,
        wall_time=wall_total,
        build_time=build_total,
        cloud_used=mask,
        rejected_outside=rejected,
        interrupted=status == "interrupted",
    )
