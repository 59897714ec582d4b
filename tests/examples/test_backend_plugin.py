"""A second optimal-control backend, registered at run time and chosen from a scenario file.

``solver: {backend: NAME}`` in a scenario YAML is resolved by :func:`racesim.lap.solve.make_backend`
through the registry (group ``racesim.ocp_backends``). The backend here is the built-in LGR
transcription solved by CasADi's ``sqpmethod`` (QP solver ``qrqp``) instead of IPOPT; it adapts
the lap solver's IPOPT options (``ipopt.max_iter`` becomes ``max_iter``, the rest are IPOPT-only).
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

from racesim.core import registry
from racesim.io import yamlio
from racesim.lap.solve import solve_scenario
from racesim.ocp.casadi_lgr import CasadiLGR
from racesim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
OWN_LINE = re.compile(r"^\s*\d+\s+-?\d\.\d{10}e[+-]\d+\s+\d\.\d{2}e[+-]\d+$")  # run_nlpsol's non-IPOPT line


class SqpBackend(CasadiLGR):
    """LGR collocation solved by sqpmethod + qrqp."""

    key = "example_sqp"
    nlp_solver = "sqpmethod"
    plugins_used: list[str] = []

    def __init__(self, problem: Any, *, options: dict | None = None, **kw: Any) -> None:
        opts = dict(options or {})
        max_iter = opts.pop("ipopt.max_iter", 50)
        opts = {k: v for k, v in opts.items() if not k.startswith("ipopt.")}
        opts["max_iter"] = max_iter
        super().__init__(problem, options=opts, **kw)

    def default_options(self) -> dict:
        quiet = {"print_iter": False, "print_header": False, "error_on_fail": False}
        return {"qpsol": "qrqp", "qpsol_options": quiet, "print_time": False, "print_header": False,
                "print_iteration": False, "error_on_fail": False}  # fmt: skip

    def _solve_on(self, *args: Any, **kw: Any) -> Any:
        SqpBackend.plugins_used.append(self.nlp_solver)
        return super()._solve_on(*args, **kw)


def test_scenario_file_selects_a_registered_backend(tmp_path: Path) -> None:
    registry.register("ocp_backends", "example_sqp", SqpBackend)
    data = {
        "schema_version": 1,
        "name": "backend plug-in test",
        "car": str(ROOT / "cars" / "nascar_cup.yaml"),
        "track": str(ROOT / "tracks" / "darlington.yaml"),
        "surface": "curved",
        "solver": {"backend": "example_sqp", "intervals": 8, "max_iter": 3, "qss_step": 50.0, "output_step": 10.0},
    }
    path = yamlio.dump(tmp_path / "scenario.yaml", data)
    sc = load_scenario(path)
    opts = sc.section("solver")
    assert opts.backend == "example_sqp" and opts.max_iter == 3
    lines: list[str] = []
    SqpBackend.plugins_used.clear()
    res = solve_scenario(sc, "curved", tmp_path, opts=opts, progress=lines.append)
    sol = res.solution
    assert sol.backend == "example_sqp"
    assert SqpBackend.plugins_used == ["sqpmethod"]
    own = [line for line in lines if OWN_LINE.match(line)]
    assert not any(line.lstrip().startswith("iter    objective") for line in lines)  # no IPOPT table
    assert 1 <= sol.iterations <= 3 and len(own) == sol.iterations + 1
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["iterations"] == sol.iterations and summary["intervals"] == 8
    assert (tmp_path / "solution.csv").is_file()
