"""Probe of Fatrop (CasADi's structure-exploiting interior point) on the lap NLP (issue [N] §1), not a backend.

Builds the Darlington lap's LGR collocation in Fatrop's stage-wise form from the same interval derivatives
the ``casadi_lgr`` backend uses (``racesim.ocp.transcription``), solves it with Fatrop and solves the usual
NLP with IPOPT + MUMPS from the same quasi-steady guess, and prints both (status, iterations, J, seconds).

The stage-wise form (one stage per interval, in interval order)::

    stage 0:        x_0 = X_{0,0}                 u_0 = [X_{0,1..N-1}, Xe_0, U_0, Z_0]
    stage k >= 1:   x_k = [c_k, X_{k,0}]          u_k = [X_{k,1..N-1}, Xe_k, U_k, Z_k]
    final stage K:  x_K = X_{K,0} (the lap's end) no controls
    gap rows:       c_1 = X_{0,0}[per], c_{k+1} = c_k, X_{k+1,0} = Xe_k    (x_{k+1} - F(x_k, u_k) = 0)
    stage rows:     the interval's collocation residuals and path rows; on the last interval also
                    Xe_{K-1}[per] - c_{K-1} = 0 (the periodicity, local to that stage)

``Xe_k`` (the interval's end node) is a control of its stage, so every collocation row stays inside its
stage; ``c`` carries the periodic states of the lap's first node along the stages, so the closed lap
couples no two stages that are not neighbours. It costs ``nx`` more variables and rows per interval (the
end-node copies) and ``n_per`` more states per stage (the carried start, 11 of the 12 states).

    .venv/bin/python bench/fatrop_probe.py                    # 60 intervals, curved
    .venv/bin/python bench/fatrop_probe.py --fixed-start      # the lap's first node fixed at IPOPT's optimum

``--fixed-start`` drops the carried states and the periodicity row, fixing the first node at IPOPT's
solution instead: it tells the closed-lap coupling apart from the rest of the problem. ``--ipopt-stagewise``
also solves the stage-wise NLP with IPOPT (is the form right?); ``--fatrop KEY=VALUE`` passes Fatrop options.
What it printed, and why Fatrop is not a backend: docs/model.md §6.1.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from racesim.core.codegen import compiler_found  # noqa: E402
from racesim.lap.guess import guess_from_qss  # noqa: E402
from racesim.lap.options import SolverOptions  # noqa: E402
from racesim.model import CarOnTrack  # noqa: E402
from racesim.ocp.guess import guess_on_mesh  # noqa: E402
from racesim.ocp.mesh import Mesh  # noqa: E402
from racesim.ocp.transcription import LGRTranscription  # noqa: E402
from racesim.scenario import load_scenario  # noqa: E402

assemble = LGRTranscription._assemble


def stagewise(std: LGRTranscription, periodic: bool) -> dict:
    """Fatrop's NLP of ``std``'s uniform degree-N mesh (module docstring): symbols, bounds, structure."""
    K, N, nx = std.mesh.intervals, int(std.mesh.degrees[0]), std.nx
    per = np.array(std.periodic if periodic else [], dtype=np.int64)
    npr = len(per)
    d = std.interval_derivatives(N)
    nv, nc = d["nv"], d["nc"]
    iv_std, iq = std._group_indices(N, np.arange(K))
    carried = [0] + [npr] * (K - 1)
    starts = np.concatenate([[0], np.cumsum([c + nv for c in carried])])
    nw = int(starts[K] + nx)
    std_index = np.empty(nw, dtype=np.int64)  # the usual NLP's variable behind each stage-wise one
    for k in range(K):
        std_index[starts[k] : starts[k] + carried[k]] = per[: carried[k]]
        std_index[starts[k] + carried[k] : starts[k + 1]] = iv_std[:, k]
    std_index[starts[K] :] = nx * (std.n_nodes - 1) + np.arange(nx)
    vstart = starts[:K] + np.array(carried)
    iv = vstart[None, :] + np.arange(nv)[:, None]
    w = ca.MX.sym("w", nw)
    P = ca.MX.sym("P", std.nlp["p"].numel())
    p = P[: std.np_]
    V = ca.reshape(w[iv.ravel(order="F").tolist()], nv, K)
    H = ca.reshape(P[(std.np_ + np.arange(K)).tolist()], 1, K)
    Q = ca.reshape(P[iq.ravel(order="F").tolist()], std.nq * N, K)
    C, J = d["fg"].map("stage_fg", "serial", K, [3], [1])(V, H, Q, p)
    row_start, plus, minus, lin_rows, r = np.zeros(K, dtype=np.int64), [], [], [], 0
    for k in range(K):  # gap rows, then the stage's rows
        xe = vstart[k] + nx * N + np.arange(nx)
        if k + 1 < K:
            current = vstart[k] + per if k == 0 else starts[k] + np.arange(npr)
            plus += [starts[k + 1] + np.arange(npr + nx)]
            minus += [np.concatenate([current, xe])]
        else:
            plus.append(starts[K] + np.arange(nx))
            minus.append(xe)
        lin_rows.append(r + np.arange(len(plus[-1])))
        r += len(plus[-1])
        row_start[k] = r
        r += nc
        if k == K - 1 and npr:  # the periodicity: Xe_{K-1}[per] - c_{K-1}
            plus.append(xe[per])
            minus.append(starts[k] + np.arange(npr))
            lin_rows.append(r + np.arange(npr))
            r += npr
    ng = r
    plus, minus, lin_rows = np.concatenate(plus), np.concatenate(minus), np.concatenate(lin_rows)
    c_rows = (row_start[None, :] + np.arange(nc)[:, None]).ravel(order="F")
    order = np.empty(ng, dtype=np.int64)
    order[np.concatenate([c_rows, lin_rows])] = np.arange(ng)
    g = ca.vertcat(ca.vec(C), w[plus.tolist()] - w[minus.tolist()])[order.tolist()]
    lr, lc = d["jac_triplet"]
    jv = ca.vec(d["jac"].map("stage_jac", "serial", K, [3], [])(V, H, Q, p))
    jr, jc = (row_start[None, :] + lr[:, None]).ravel(order="F"), iv[lc, :].ravel(order="F")
    ones = ca.DM.ones(len(lin_rows))
    jac = assemble(np.concatenate([jr, lin_rows, lin_rows]), np.concatenate([jc, plus, minus]),
                   ca.vertcat(jv, ones, -ones), (ng, nw))  # fmt: skip
    gr = iv.ravel(order="F")
    gv = ca.vec(d["grad"].map("stage_grad", "serial", K, [3], [])(V, H, Q, p))
    grad = ca.densify(assemble(gr, np.zeros_like(gr), gv, (nw, 1)))
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)
    LAM = ca.reshape(lam_g[c_rows.tolist()], nc, K)
    hv = ca.vec(d["hess"].map("stage_hess", "serial", K, [3, 4], [])(V, H, Q, p, lam_f, LAM))
    hr, hc = (iv[t, :].ravel(order="F") for t in d["hess_triplet"])
    hess = LGRTranscription.symmetric(hr, hc, hv, nw)
    zero = np.zeros(len(jr), dtype=np.int64)
    grad_lag = (lam_f * grad + assemble(jc, zero, jv * lam_g[jr.tolist()], (nw, 1))
                + assemble(np.concatenate([plus, minus]), np.zeros(2 * len(lin_rows), dtype=np.int64),
                           ca.vertcat(lam_g[lin_rows.tolist()], -lam_g[lin_rows.tolist()]), (nw, 1)))  # fmt: skip
    grad_lag = ca.densify(grad_lag)
    names = (["x", "p"], ["x", "p", "lam_f", "lam_g"])
    cache = {
        "nlp_grad_f": ca.Function("nlp_grad_f", [w, P], [grad], names[0], ["grad_f_x"]),
        "nlp_jac_g": ca.Function("nlp_jac_g", [w, P], [g, jac], names[0], ["g", "jac_g_x"]),
        "nlp_hess_l": ca.Function(
            "nlp_hess_l", [w, P, lam_f, lam_g], [grad_lag, hess], names[1], ["grad_gamma_x", "hess_gamma_x_x"]
        ),
        "nlp_grad": ca.Function(
            "nlp_grad",
            [w, P, lam_f, lam_g],
            [J, g, grad_lag, ca.DM.zeros(P.numel())],
            names[1],
            ["f", "g", "grad_gamma_x", "grad_gamma_p"],
        ),
    }
    lbg, ubg = np.zeros(ng), np.zeros(ng)
    for k in range(K):
        lbg[row_start[k] : row_start[k] + nc] = std.lbg[:nc]
        ubg[row_start[k] : row_start[k] + nc] = std.ubg[:nc]
    structure = {"N": K, "nx": [nx] + [npr + nx] * (K - 1) + [nx], "nu": [nv - nx] * K + [0],
                 "ng": [nc] * (K - 1) + [nc + npr] + [0]}  # fmt: skip
    return {"nlp": {"x": w, "p": P, "f": J, "g": g}, "cache": cache, "std_index": std_index, "lbg": lbg,
            "ubg": ubg, "structure": structure, "equality": [bool(a == b) for a, b in zip(lbg, ubg)]}  # fmt: skip


def _number(text: str) -> float | int | str | bool:
    """A Fatrop option's value from the command line: a bool, an int, a float, else the text."""
    if text in ("true", "false"):
        return text == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--intervals", type=int, default=60)
    ap.add_argument("--surface", default="curved", choices=("curved", "flat"))
    ap.add_argument("--max-iter", type=int, default=1500)
    ap.add_argument("--fixed-start", action="store_true", help="fix the first node at IPOPT's optimum")
    ap.add_argument("--print-level", type=int, default=0, help="Fatrop's iteration table (5) or none (0)")
    ap.add_argument("--ipopt-stagewise", action="store_true", help="also solve the stage-wise NLP with IPOPT")
    ap.add_argument("--fatrop", action="append", default=[], metavar="KEY=VALUE", help="a Fatrop option (repeat)")
    args = ap.parse_args()
    if args.intervals < 2:
        ap.error("--intervals: at least 2 (the lap closes on the last stage, which must not be the first)")
    sc = load_scenario(ROOT / "scenarios" / "darlington.yaml")
    model = CarOnTrack(sc.car(), sc.track().surface(args.surface))
    opts = sc.section("solver") or SolverOptions()
    pb = model.lap_problem()
    guess, _ = guess_from_qss(model, opts.qss_step or 2.0, opts.guess_line)
    std = LGRTranscription(pb, Mesh.uniform(pb.length, args.intervals, opts.degree), compiled=compiler_found())
    X, U, Z = guess_on_mesh(pb, std.mesh, guess)
    w0, pval = std.pack(X, U, Z), std.parameter_values()
    bounds = {"lbx": std.lbx, "ubx": std.ubx, "lbg": std.lbg, "ubg": std.ubg, "p": pval}
    ipopt_options = {**std.derivative_options(), "ipopt.print_level": 0, "print_time": False,
                     "ipopt.mumps_pivot_order": 6, "ipopt.tol": 1e-8, "ipopt.max_iter": args.max_iter}  # fmt: skip
    t0 = time.perf_counter()
    ipopt = ca.nlpsol("ipopt_lap", "ipopt", std.nlp, ipopt_options)
    out = ipopt(x0=w0, **bounds)
    stats = ipopt.stats()
    print(f"IPOPT + MUMPS, usual NLP ({std.nw} variables): {stats['return_status']}, {stats['iter_count']} "
          f"iterations, J {float(out['f']) * std.cost_nominal:.6f}, {time.perf_counter() - t0:.1f} s")  # fmt: skip
    sw = stagewise(std, periodic=not args.fixed_start)
    index = sw["std_index"]
    lbx, ubx = std.lbx[index], std.ubx[index]
    if args.fixed_start:
        lbx[: std.nx] = ubx[: std.nx] = np.asarray(out["x"]).ravel()[: std.nx]
    extra = {k: _number(v) for k, v in (item.split("=", 1) for item in args.fatrop)}
    fatrop_options = {"calc_lam_p": False, "structure_detection": "manual", **sw["structure"], "expand": False,
                      "cache": sw["cache"], "equality": sw["equality"], "print_time": False,
                      "fatrop": {"max_iter": args.max_iter, "tolerance": 1e-8, "print_level": args.print_level, **extra}}  # fmt: skip
    t0 = time.perf_counter()
    fatrop = ca.nlpsol("fatrop_lap", "fatrop", sw["nlp"], fatrop_options)
    out = fatrop(x0=w0[index], lbx=lbx, ubx=ubx, lbg=sw["lbg"], ubg=sw["ubg"], p=pval)
    wall = time.perf_counter() - t0
    stats = fatrop.stats()
    print(f"Fatrop, stage-wise NLP ({len(index)} variables{', first node fixed' if args.fixed_start else ''}): "
          f"{stats['return_status']} (success {stats['success']}), {stats['iter_count']} iterations, "
          f"J {float(out['f']) * std.cost_nominal:.6f}, {wall:.1f} s")  # fmt: skip
    if args.ipopt_stagewise:  # the same stage-wise NLP and derivatives, solved by IPOPT: is the form right?
        cache = sw["cache"]
        w, P = sw["nlp"]["x"], sw["nlp"]["p"]
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", sw["nlp"]["g"].numel())
        derivatives = {
            "grad_f": ca.Function("sw_grad_f", [w, P], [sw["nlp"]["f"], cache["nlp_grad_f"](w, P)], ["x", "p"],
                                  ["f", "grad_f_x"]),
            "jac_g": cache["nlp_jac_g"],
            "hess_lag": ca.Function("sw_hess", [w, P, lam_f, lam_g], [ca.triu(cache["nlp_hess_l"](w, P, lam_f, lam_g)[1])],
                                    ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"]),
        }  # fmt: skip
        t0 = time.perf_counter()
        solver = ca.nlpsol("ipopt_stagewise", "ipopt", sw["nlp"], {**ipopt_options, **derivatives})
        out = solver(x0=w0[index], lbx=lbx, ubx=ubx, lbg=sw["lbg"], ubg=sw["ubg"], p=pval)
        stats = solver.stats()
        print(f"IPOPT + MUMPS, stage-wise NLP: {stats['return_status']}, {stats['iter_count']} iterations, "
              f"J {float(out['f']) * std.cost_nominal:.6f}, {time.perf_counter() - t0:.1f} s")  # fmt: skip


if __name__ == "__main__":
    main()
