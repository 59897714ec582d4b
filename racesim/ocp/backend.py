"""The optimal-control backend plug-in point (issue [J]).

A backend turns a :class:`~racesim.ocp.problem.LapProblem` into a solution. Built-ins and
third-party backends register under the entry-point group ``racesim.ocp_backends``
(``casadi_lgr`` is the built-in LGR + IPOPT one). The interface is small::

    backend = Backend(problem, transcription=Radau(3, 500), refinement=None, options={...})
    backend.build()                                  # optional: solve() builds on first use
    sol = backend.solve(guess)                       # InitialGuess or None
    sol2 = backend.solve(warm_start=sol, parameters=p_new)
"""

from __future__ import annotations

import abc
from collections.abc import Callable, Mapping
from typing import Any, ClassVar

import numpy as np

from racesim.ocp.guess import InitialGuess
from racesim.ocp.mesh import Radau
from racesim.ocp.problem import LapProblem
from racesim.ocp.refine import MeshRefinement
from racesim.ocp.solution import OCPSolution


class OCPBackend(abc.ABC):
    """Base class of optimal-control backends.

    Parameters
    ----------
    problem: the lap problem.
    transcription: discretisation strategy (default ``Radau(degree=3, intervals=100)``).
    refinement: mesh refinement settings, or None for a single solve on the given mesh.
    options: solver options (backend-specific; override the backend's defaults).
    progress: callable receiving one line (str) per solver iteration, or None for silence.
    """

    key: ClassVar[str] = ""

    def __init__(
        self,
        problem: LapProblem,
        *,
        transcription: Radau | None = None,
        refinement: MeshRefinement | None = None,
        options: Mapping[str, Any] | None = None,
        progress: Callable[[str], None] | None = None,
    ) -> None:
        self.problem = problem
        self.transcription = transcription or Radau()
        self.refinement = refinement
        self.options = dict(options or {})
        self.progress = progress

    @abc.abstractmethod
    def build(self) -> float:
        """Build the NLP on the transcription's mesh; return the build wall time (s)."""

    @abc.abstractmethod
    def solve(
        self,
        guess: InitialGuess | None = None,
        *,
        warm_start: OCPSolution | None = None,
        parameters: np.ndarray | None = None,
    ) -> OCPSolution:
        """Solve from ``guess`` (or warm-start from an earlier solution); ``parameters`` overrides ``p``."""
