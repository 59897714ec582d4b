"""LGR transcription of a :class:`~racesim.ocp.problem.LapProblem` into one scaled NLP.

The NLP is assembled from ONE interval's CasADi Function per LGR degree (expanded to SX for fast
evaluation), mapped over the intervals of that degree with ``Function.map`` (serial), so building
takes seconds however fine the mesh. The interval length ``h``, the local track data ``q`` at the
interval's collocation points and the car parameters ``p`` are NLP parameters: one built NLP
serves any car data and any track data on the same mesh.

Collocation of the implicit DAE (MODEL_NOTES §7), on interval ``k`` with nodes ``X_0..X_N``::

    x'(tau_j) = (2/h) sum_i D_ji X_i                         (j = 1..N, collocation points)
    F(X_j, x'(tau_j), Z_j, U_j, q_j, p) / r_nom = 0           (nx + nz rows per point)
    g_lo <= g(X_j, Z_j, U_j, q_j, p) / g_nom <= g_hi
    J_k = (h/2) sum_j w_j L(X_j, Z_j, U_j, q_j, p)            (LGR quadrature)

Decision vector (scaled, every entry divided by its nominal)::

    w = [vec(X) (nx x n_nodes), vec(U) (nu x n_col), vec(Z) (nz x n_col)]

Constraint vector: per degree group, interval by interval ``[vec(res_k); vec(g_k)]`` (residual rows
point by point, then path rows point by point), then the periodicity rows
``X[i, end] - X[i, 0] = 0`` for every state but the ``non_periodic`` ones, whose first node is
fixed (bounds) at the given initial value.

Derivatives: each interval's constraint Jacobian, cost gradient and Lagrangian Hessian (upper
triangle) are explicit SX functions of the interval's stacked variables, mapped over the group and
scattered into the global sparse matrices by constant index maps (shared end nodes summed). They
are handed to ``nlpsol`` (``grad_f``, ``jac_g``, ``hess_lag``), so CasADi runs no AD on the large
mapped MX graph: on the bench problem this cut the build from 4.4 s to 0.4 s and the derivative
evaluation time 7x at 1000 intervals (``bench/bench_transcription.py``). ``derivatives="casadi"``
in the backend falls back to CasADi's own AD of the graph. Their common subexpressions are merged
(``casadi.cse``) before they are compiled or run: on the full model at degree 3 the Hessian has 19 % fewer
operations and the constraints 57 % fewer; on Darlington at 60 intervals (225 iterations, the same iterates)
the function evaluations took 13.1-15.9 s against 19.8-21.5 s on CasADi's virtual machine and 1.8 s against
2.0-2.4 s compiled (2026-12-25), and the C compile of ``make demo`` 16 s against 35 s. A built set is kept
for the process (:data:`KEPT_DERIVATIVES`), so the next backend of the same car model does not form it again.

Symbols
-------
=========  ============================================================
``nx``     number of states; ``nu`` controls; ``nz`` algebraic variables
``nq``     rows of the local track data; ``np`` car parameters
``N``      LGR degree of an interval; ``K`` number of intervals
``h``      interval length (m)
=========  ============================================================
"""

from __future__ import annotations

import hashlib
import inspect
import time
from collections import OrderedDict
from typing import Any

import casadi as ca
import numpy as np

from racesim.core.codegen import compile_keyed
from racesim.ocp import lgr
from racesim.ocp.mesh import Mesh
from racesim.ocp.problem import LapProblem


def _derivatives_code() -> str:
    """The source of :meth:`LGRTranscription.interval_derivatives`, part of its cache key (a changed
    derivative gives a new library); without the source (a frozen install), the package version."""
    try:
        return inspect.getsource(LGRTranscription.interval_derivatives)
    except (OSError, TypeError):
        from importlib.metadata import PackageNotFoundError, version

        try:
            return f"racesim {version('racesim')}"
        except PackageNotFoundError:
            return "racesim unknown version"


#: interval derivatives built in this process, by the interval Function's serialisation, degree and compiled
#: flag (the last :data:`KEPT_DERIVATIVES`): another backend of the same car model reuses them (the curved and
#: flat surfaces of ``--surface both``, the points of a sweep, a restart), instead of forming them again
#: (2 s at degree 3 on the full model without a compiler)
_BUILT_DERIVATIVES: OrderedDict[tuple[str, int, bool], dict[str, Any]] = OrderedDict()
KEPT_DERIVATIVES = 4


def _bound(lo: np.ndarray, hi: np.ndarray, nom: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return lo / nom, hi / nom


class LGRTranscription:
    """The scaled NLP of a lap problem on a given mesh (symbols, bounds, packing helpers)."""

    def __init__(
        self,
        problem: LapProblem,
        mesh: Mesh,
        *,
        expand: bool = True,
        compiled: bool = False,
        shared: dict[str, dict[int, Any]] | None = None,
    ) -> None:
        """``shared``: the interval Functions and derivatives by degree, from (and for) other transcriptions
        of the same problem with the same ``expand`` and ``compiled`` (they do not depend on the mesh)."""
        t0 = time.perf_counter()
        self.problem = problem
        self.mesh = mesh
        self.expand = expand
        self.compiled = compiled
        pb = problem
        self.nx, self.nu, self.nz = pb.nx, pb.nu, pb.nz
        self.np_ = int(np.size(pb.parameters))
        self.nq = int(pb.dae.size1_in(4))
        self.ng = int(pb.path.size1_out(0)) if pb.path.n_out() else 0
        self.x_nom = pb.states.nominal()
        self.u_nom = pb.controls.nominal()
        self.z_nom = pb.algebraics.nominal()
        self.r_nom = np.asarray(pb.residual_nominal, dtype=float).reshape(-1)
        self.g_nom = np.asarray(pb.path_nominal, dtype=float).reshape(-1)
        if self.r_nom.size != self.nx + self.nz:
            raise ValueError(f"residual_nominal has {self.r_nom.size} entries, expected nx + nz = {self.nx + self.nz}")
        self.cost_nominal = float(pb.cost_nominal)
        self.n_nodes = mesh.n_nodes
        self.n_col = mesh.n_collocation
        self.s_col = mesh.collocation_points()
        self.s_nodes = mesh.state_nodes()
        self.nX = self.nx * self.n_nodes
        self.nU = self.nu * self.n_col
        self.nZ = self.nz * self.n_col
        self.nw = self.nX + self.nU + self.nZ
        shared = {} if shared is None else shared
        self.interval_functions: dict[int, ca.Function] = shared.setdefault("functions", {})
        self._derivatives: dict[int, dict[str, Any]] = shared.setdefault("derivatives", {})
        self._build()
        self.build_time = time.perf_counter() - t0

    # ----------------------------------------------------------------- interval Function
    def interval_function(self, N: int) -> ca.Function:
        """Scaled residuals, path constraints and cost of one interval of degree ``N``."""
        if N in self.interval_functions:
            return self.interval_functions[N]
        pb = self.problem
        nx, nu, nz, nq, np_ = self.nx, self.nu, self.nz, self.nq, self.np_
        Xc = ca.MX.sym("Xc", nx, N)
        Xe = ca.MX.sym("Xe", nx, 1)
        U = ca.MX.sym("U", nu, N)
        Z = ca.MX.sym("Z", nz, N)
        h = ca.MX.sym("h")
        Q = ca.MX.sym("Q", nq, N)
        p = ca.MX.sym("p", np_)
        X = ca.diag(self.x_nom) @ ca.horzcat(Xc, Xe)
        Xu = X[:, :N]
        Uu = ca.diag(self.u_nom) @ U if nu else U
        Zu = ca.diag(self.z_nom) @ Z if nz else Z
        D = ca.DM(lgr.differentiation_matrix(N))
        dX = (2.0 / h) * (X @ D.T)  # eq. MODEL_NOTES §7: sum_i D_ji X_i = (h/2) x'_j
        res = pb.dae.map(N)(Xu, dX, Zu, Uu, Q, p)
        res = ca.diag(1.0 / self.r_nom) @ res
        if self.ng:
            g = ca.diag(1.0 / self.g_nom) @ pb.path.map(N)(Xu, Zu, Uu, Q, p)
        else:
            g = ca.MX(0, N)
        L = pb.cost.map(N)(Xu, Zu, Uu, Q, p)
        w = ca.DM(lgr.quadrature_weights(N))
        J = (h / 2.0) * (L @ w) / self.cost_nominal
        f = ca.Function(f"lgr_interval_N{N}", [Xc, Xe, U, Z, h, Q, p], [res, g, J],
                        ["Xc", "Xe", "U", "Z", "h", "Q", "p"], ["res", "g", "J"])  # fmt: skip
        if self.expand:
            try:
                f = f.expand()
            except Exception:
                pass
        self.interval_functions[N] = f
        return f

    # ----------------------------------------------------------------- interval derivatives
    def interval_derivatives(self, N: int) -> dict[str, Any]:
        """SX functions of one interval's stacked variables ``v = [vec(Xc); Xe; vec(U); vec(Z)]``.

        ``fg(v, h, q, p) -> (c, J)`` with ``c = [vec(res); vec(g)]``; ``jac -> (c, nz(dc/dv))``;
        ``grad -> (J, dJ/dv)``; ``hess(v, h, q, p, sigma, lam) -> nz(triu(d2(sigma J + lam.c)/dv2))``;
        plus the local sparsity triplets of the Jacobian and of the Hessian's upper triangle.
        """
        if N in self._derivatives:
            return self._derivatives[N]
        nx, nu, nz, nq, np_ = self.nx, self.nu, self.nz, self.nq, self.np_
        f = self.interval_function(N)
        try:
            serialised: str | None = f.serialize()
        except RuntimeError:  # a node CasADi cannot serialise (a user's callback): built for this problem only
            serialised = None
        built = None if serialised is None else (hashlib.sha256(serialised.encode()).hexdigest(), N, self.compiled)
        if built in _BUILT_DERIVATIVES:
            _BUILT_DERIVATIVES.move_to_end(built)
            self._derivatives[N] = _BUILT_DERIVATIVES[built]
            return self._derivatives[N]
        nv = nx * (N + 1) + (nu + nz) * N
        Sym = ca.SX if f.is_a("SXFunction") else ca.MX
        names = [f"lgr_fg_N{N}", f"lgr_jac_N{N}", f"lgr_grad_N{N}", f"lgr_hess_N{N}"]

        def build() -> tuple[list[ca.Function], dict[str, np.ndarray]]:
            v = Sym.sym("v", nv)
            h = Sym.sym("h")
            q = Sym.sym("q", nq * N)
            p = Sym.sym("p", np_)
            a, b, c_ = nx * N, nx * (N + 1), nx * (N + 1) + nu * N
            res, g, J = f(ca.reshape(v[:a], nx, N), v[a:b], ca.reshape(v[b:c_], nu, N), ca.reshape(v[c_:], nz, N), h,
                          ca.reshape(q, nq, N), p)  # fmt: skip
            c = ca.vertcat(ca.vec(res), ca.vec(g))
            Jc = ca.jacobian(c, v)
            sigma = Sym.sym("sigma")
            lam = Sym.sym("lam", c.numel())
            Hl = ca.triu(ca.hessian(sigma * J + ca.dot(lam, c), v)[0])

            def nzs(M: Any) -> Any:
                return ca.sparsity_cast(M, ca.Sparsity.dense(M.nnz())) if M.nnz() else Sym(0, 1)

            def merged(outs: list[Any]) -> list[Any]:
                # common subexpressions merged (AD and the mapped model repeat them): on the full model at
                # degree 3, fg 16927 -> 7358 operations, jac 51144 -> 31893, hess 135144 -> 108924
                return ca.cse(outs) if Sym is ca.SX else outs

            funcs = [
                ca.Function(names[0], [v, h, q, p], merged([c, J])),
                ca.Function(names[1], [v, h, q, p], merged([nzs(Jc)])),
                ca.Function(names[2], [v, h, q, p], merged([ca.gradient(J, v)])),
                ca.Function(names[3], [v, h, q, p, sigma, lam], merged([nzs(Hl)])),
            ]
            triplets = [*Jc.sparsity().get_triplet(), *Hl.sparsity().get_triplet()]
            arrays = dict(zip(("jac_rows", "jac_cols", "hess_rows", "hess_cols"), triplets))
            return funcs, {k: np.asarray(t, dtype=np.int64) for k, t in arrays.items()}

        if self.compiled and Sym is ca.SX:  # -O1: these are large; -O2/-O3 compile far longer for little gain
            # compiled, f and g have no AD: derivative_options then keeps CasADi from differentiating them.
            # The cached library is found from the interval function and this method's code alone (no
            # derivative is formed and no C code generated to find it, 1.4 s at degree 3 on the full model)
            key = f"{f.serialize() if serialised is None else serialised}\nN={N}\n{_derivatives_code()}"
            funcs, arrays = compile_keyed(key, names, build, kind="ocp", prefix="lgr", flags=("-O1",))
        else:
            funcs, arrays = build()
        out = {
            "nv": nv,
            "nc": int(f.numel_out(0) + f.numel_out(1)),
            **dict(zip(("fg", "jac", "grad", "hess"), funcs)),
            "jac_triplet": [arrays["jac_rows"], arrays["jac_cols"]],
            "hess_triplet": [arrays["hess_rows"], arrays["hess_cols"]],
        }
        self._derivatives[N] = out
        if built is not None:
            _BUILT_DERIVATIVES[built] = out
        while len(_BUILT_DERIVATIVES) > KEPT_DERIVATIVES:
            _BUILT_DERIVATIVES.popitem(last=False)
        return out

    def _group_indices(self, N: int, ks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Global indices (nv x Kg) into w of each interval's stacked variables, and (nq N x Kg) into P."""
        off = self.mesh.offsets
        nx, nu, nz, nq = self.nx, self.nu, self.nz, self.nq
        cols = off[ks][None, :] + np.arange(N)[:, None]  # (N, Kg) collocation columns

        def block(base: int, n: int) -> np.ndarray:  # vec of an (n, N) block: position j n + i
            return (base + n * cols[:, None, :] + np.arange(n)[None, :, None]).reshape(n * N, len(ks))

        ends = nx * off[ks + 1][None, :] + np.arange(nx)[:, None]
        iv = np.vstack([block(0, nx), ends, block(self.nX, nu), block(self.nX + self.nU, nz)])
        iq = block(self.np_ + self.mesh.intervals, nq)
        return iv, iq

    def _group_inputs(self, w: ca.MX, P: ca.MX, N: int, ks: np.ndarray) -> tuple[ca.MX, ca.MX, ca.MX]:
        iv, iq = self._group_indices(N, ks)
        nv, Kg = iv.shape
        V = ca.reshape(w[iv.ravel(order="F").tolist()], nv, Kg)
        Hg = ca.reshape(P[(self.np_ + ks).tolist()], 1, Kg)
        Qg = ca.reshape(P[iq.ravel(order="F").tolist()], self.nq * N, Kg) if self.nq else ca.MX(0, Kg)
        return V, Hg, Qg

    # ----------------------------------------------------------------- NLP
    def _build(self) -> None:
        """NLP ``{x, p, f, g}`` and, from the interval derivatives, ``grad_f``, ``jac_g``, ``hess_lag`` Functions.

        Constraint rows: for each degree group, interval by interval ``[vec(res_k); vec(g_k)]``, then the
        periodicity rows. The global Jacobian and the upper triangle of the Lagrangian Hessian are
        scattered from the mapped interval blocks with constant index maps (shared end nodes summed),
        so no AD runs on the (large) MX graph: building stays in seconds and evaluation is SX speed.
        """
        mesh = self.mesh
        nx = self.nx
        K = mesh.intervals
        w = ca.MX.sym("w", self.nw)
        P = ca.MX.sym("P", self.np_ + K + self.nq * self.n_col)
        lam_f = ca.MX.sym("lam_f")
        p = P[: self.np_]
        self.groups: dict[int, np.ndarray] = {}
        J: Any = 0
        g_parts, jac_vals, grad_vals = [], [], []
        jrows, jcols, grows = [], [], []
        group_rows: list[tuple[int, int, int]] = []
        row0 = 0
        for N in sorted(set(int(d) for d in mesh.degrees)):
            ks = np.flatnonzero(mesh.degrees == N)
            Kg = len(ks)
            self.groups[N] = ks
            d = self.interval_derivatives(N)
            iv, _ = self._group_indices(N, ks)
            V, Hg, Qg = self._group_inputs(w, P, N, ks)
            C, Jg = d["fg"].map(f"lgr_fg_map_N{N}", "serial", Kg, [3], [1])(V, Hg, Qg, p)
            g_parts.append(ca.vec(C))
            J = J + Jg
            nc = d["nc"]
            jac_vals.append(ca.vec(d["jac"].map(f"lgr_jac_map_N{N}", "serial", Kg, [3], [])(V, Hg, Qg, p)))
            lr, lc = d["jac_triplet"]
            jrows.append((row0 + nc * np.arange(Kg)[None, :] + lr[:, None]).ravel(order="F"))
            jcols.append(iv[lc, :].ravel(order="F"))
            grad_vals.append(ca.vec(d["grad"].map(f"lgr_grad_map_N{N}", "serial", Kg, [3], [])(V, Hg, Qg, p)))
            grows.append(iv.ravel(order="F"))
            group_rows.append((N, row0, nc * Kg))
            row0 += nc * Kg
        periodic = [i for i, n in enumerate(self.problem.states.names) if n not in self.problem.non_periodic]
        self.periodic = periodic
        n_per = len(periodic)
        per_end = np.array([nx * (self.n_nodes - 1) + i for i in periodic], dtype=np.int64)
        per_0 = np.array(periodic, dtype=np.int64)
        per = w[per_end.tolist()] - w[per_0.tolist()] if periodic else ca.MX(0, 1)
        self.n_interval_rows = row0
        self.ng_total = row0 + n_per
        g_all = ca.vertcat(*g_parts, per)
        self.nlp = {"x": w, "p": P, "f": J, "g": g_all}
        self._bounds()
        # ---- Jacobian of g: interval blocks (rows unique) + constant periodicity entries
        prow = row0 + np.arange(n_per)
        rows = np.concatenate([*jrows, prow, prow])
        cols = np.concatenate([*jcols, per_end, per_0])
        vals = ca.vertcat(*jac_vals, ca.DM.ones(n_per), -ca.DM.ones(n_per))
        jac = self._assemble(rows, cols, vals, (self.ng_total, self.nw))
        self.jac_g = ca.Function("nlp_jac_g", [w, P], [g_all, jac], ["x", "p"], ["g", "jac_g_x"])
        # ---- gradient of f (shared end nodes summed)
        gr = np.concatenate(grows)
        grad = self._assemble(gr, np.zeros_like(gr), ca.vertcat(*grad_vals), (self.nw, 1))
        self.grad_f = ca.Function("nlp_grad_f", [w, P], [J, ca.densify(grad)], ["x", "p"], ["f", "grad_f_x"])
        # ---- Hessian of the Lagrangian, upper triangle
        lam_g = ca.MX.sym("lam_g", self.ng_total)
        hv = []
        for N, r0, n in group_rows:
            ks = self.groups[N]
            d = self.interval_derivatives(N)
            V, Hg, Qg = self._group_inputs(w, P, N, ks)
            LAM = ca.reshape(lam_g[r0 : r0 + n], d["nc"], len(ks))
            hmap = d["hess"].map(f"lgr_hess_map_N{N}", "serial", len(ks), [3, 4], [])
            hv.append(ca.vec(hmap(V, Hg, Qg, p, lam_f, LAM)))
        hr, hc = self._hessian_triplets()
        hvals = ca.vertcat(*hv)
        self._hess_parts = (hvals, lam_f, lam_g)  # the index arrays are made again when asked (22 MiB at 2000)
        hess = self._assemble(hr, hc, hvals, (self.nw, self.nw))
        self.hess_lag = ca.Function("nlp_hess_l", [w, P, lam_f, lam_g], [hess],
                                    ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])  # fmt: skip

    def _hessian_triplets(self) -> tuple[np.ndarray, np.ndarray]:
        """Rows and columns in ``w`` of the stacked interval Hessians' entries, upper triangle, in the order of
        the mapped values (degree group by group, interval by interval)."""
        rows, cols = [], []
        for N, ks in self.groups.items():
            iv, _ = self._group_indices(N, ks)
            hr, hc = self.interval_derivatives(N)["hess_triplet"]
            rows.append(iv[hr, :].ravel(order="F"))
            cols.append(iv[hc, :].ravel(order="F"))
        hr, hc = np.concatenate(rows), np.concatenate(cols)
        # upper triangle globally (the stacked local order is increasing in w, but do not rely on it)
        return np.minimum(hr, hc), np.maximum(hr, hc)

    def derivative_options(self, plugin: str = "ipopt") -> dict[str, Any]:
        """``nlpsol`` options handing over the assembled derivatives (no AD on the NLP graph).

        IPOPT takes ``grad_f``, ``jac_g``, ``hess_lag``; sqpmethod ``jac_fg``, ``hess_lag``; other
        plug-ins get nothing (CasADi then differentiates the mapped graph itself).
        """
        # compiled f and g have no AD: CasADi must not build its own gradient function of the NLP
        no_ad = {"no_nlp_grad": True, "calc_lam_p": False} if self.compiled else {}
        if plugin == "ipopt":
            return {"grad_f": self.grad_f, "jac_g": self.jac_g, "hess_lag": self.hess_lag, **no_ad}
        if plugin == "sqpmethod":
            w, P = self.nlp["x"], self.nlp["p"]
            f, grad = self.grad_f(w, P)
            g, jac = self.jac_g(w, P)
            jac_fg = ca.Function("nlp_jac_fg", [w, P], [f, grad, g, jac], ["x", "p"],
                                 ["f", "grad_f_x", "g", "jac_g_x"])  # fmt: skip
            hvals, lam_f, lam_g = self._hess_parts
            hr, hc = self._hessian_triplets()
            full = self.symmetric(hr, hc, hvals, self.nw)
            hess = ca.Function("nlp_hess_l", [w, P, lam_f, lam_g], [full], ["x", "p", "lam_f", "lam_g"],
                               ["hess_gamma_x_x"])  # fmt: skip
            return {"jac_fg": jac_fg, "hess_lag": hess, **no_ad}
        return {}

    @classmethod
    def symmetric(cls, rows: np.ndarray, cols: np.ndarray, vals: Any, n: int) -> ca.MX:
        """The full symmetric (n x n) MX matrix of an upper triangle's triplets (``vals`` one per triplet)."""
        off = np.flatnonzero(rows != cols)
        return cls._assemble(np.concatenate([rows, cols[off]]), np.concatenate([cols, rows[off]]),
                             ca.vertcat(vals, vals[off.tolist()]), (n, n))  # fmt: skip

    @staticmethod
    def _assemble(rows: np.ndarray, cols: np.ndarray, vals: Any, shape: tuple[int, int]) -> ca.MX:
        """Sparse MX matrix from triplets (duplicates summed), ``vals`` holding one value per triplet."""
        n = len(rows)
        if n == 0:
            return ca.MX(*shape)
        sp, mapping = ca.Sparsity.triplet(shape[0], shape[1], rows.tolist(), cols.tolist(), True)
        mapping = np.asarray(mapping, dtype=np.int64).reshape(-1)
        if sp.nnz() == n:  # no duplicates: a permutation into CCS order
            order = np.empty(n, dtype=np.int64)
            order[mapping] = np.arange(n)
            nzv = vals if np.array_equal(order, np.arange(n)) else vals[order.tolist()]
        else:
            S = ca.DM(ca.Sparsity.triplet(sp.nnz(), n, mapping.tolist(), list(range(n))), 1.0)
            nzv = ca.mtimes(S, vals)
        return ca.sparsity_cast(nzv, sp)

    def _bounds(self) -> None:
        pb = self.problem
        xl, xu = _bound(pb.states.lower(), pb.states.upper(), self.x_nom)
        ul, uu = _bound(pb.controls.lower(), pb.controls.upper(), self.u_nom)
        zl, zu = _bound(pb.algebraics.lower(), pb.algebraics.upper(), self.z_nom)
        XL = np.tile(xl[:, None], (1, self.n_nodes))
        XU = np.tile(xu[:, None], (1, self.n_nodes))
        idx = pb.states.index
        for name, value in pb.non_periodic.items():
            i = idx[name]
            XL[i, 0] = XU[i, 0] = value / self.x_nom[i]
        self.lbx = np.concatenate([XL.ravel(order="F"), np.tile(ul, self.n_col), np.tile(zl, self.n_col)])
        self.ubx = np.concatenate([XU.ravel(order="F"), np.tile(uu, self.n_col), np.tile(zu, self.n_col)])
        glo = np.asarray(pb.path_lower, dtype=float).reshape(-1) / self.g_nom if self.ng else np.zeros(0)
        ghi = np.asarray(pb.path_upper, dtype=float).reshape(-1) / self.g_nom if self.ng else np.zeros(0)
        lo, hi = [], []
        for N, ks in self.groups.items():  # per interval: N (nx + nz) residual rows, then N ng path rows
            zero = np.zeros((self.nx + self.nz) * N)
            lo.append(np.tile(np.concatenate([zero, np.tile(glo, N)]), len(ks)))
            hi.append(np.tile(np.concatenate([zero, np.tile(ghi, N)]), len(ks)))
        per = np.zeros(len(self.periodic))
        self.lbg = np.concatenate([*lo, per])
        self.ubg = np.concatenate([*hi, per])

    # ----------------------------------------------------------------- numbers
    def parameter_values(self, parameters: np.ndarray | None = None) -> np.ndarray:
        """Numeric NLP parameter vector ``[p, h, vec(q at collocation points)]``."""
        p = np.asarray(self.problem.parameters if parameters is None else parameters, dtype=float).reshape(-1)
        if p.size != self.np_:
            raise ValueError(f"parameter vector has {p.size} entries, the problem has {self.np_}")
        q = np.asarray(self.problem.local_data(self.s_col), dtype=float).reshape(self.nq, self.n_col)
        return np.concatenate([p, self.mesh.h, q.ravel(order="F")])

    def pack(self, X: np.ndarray, U: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """Scaled decision vector from unscaled arrays X (nx, n_nodes), U (nu, n_col), Z (nz, n_col)."""
        X = np.asarray(X, dtype=float).reshape(self.nx, self.n_nodes) / self.x_nom[:, None]
        U = np.asarray(U, dtype=float).reshape(self.nu, self.n_col) / self.u_nom[:, None]
        Z = np.asarray(Z, dtype=float).reshape(self.nz, self.n_col) / self.z_nom[:, None]
        return np.concatenate([X.ravel(order="F"), U.ravel(order="F"), Z.ravel(order="F")])

    def unpack(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unscaled X (nx, n_nodes), U (nu, n_col), Z (nz, n_col) from the scaled decision vector."""
        w = np.asarray(w, dtype=float).reshape(-1)
        X = w[: self.nX].reshape(self.nx, self.n_nodes, order="F") * self.x_nom[:, None]
        U = w[self.nX : self.nX + self.nU].reshape(self.nu, self.n_col, order="F") * self.u_nom[:, None]
        Z = w[self.nX + self.nU :].reshape(self.nz, self.n_col, order="F") * self.z_nom[:, None]
        return X, U, Z

    def violation(self, w: np.ndarray, g: np.ndarray) -> float:
        """Max violation of bounds and constraints, in scaled (order-one) units."""
        w = np.asarray(w).reshape(-1)
        g = np.asarray(g).reshape(-1)
        vx = np.maximum(self.lbx - w, 0.0).max(initial=0.0), np.maximum(w - self.ubx, 0.0).max(initial=0.0)
        vg = np.maximum(self.lbg - g, 0.0).max(initial=0.0), np.maximum(g - self.ubg, 0.0).max(initial=0.0)
        return float(max(*vx, *vg))
