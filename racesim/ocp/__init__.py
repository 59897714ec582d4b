"""racesim ocp: transcription-independent lap problems and optimal-control backends (issue [F]).

Modules: ``problem`` (LapProblem, the model's side), ``lgr`` (LGR points/matrices), ``mesh`` (Mesh,
Radau strategy), ``transcription`` (the mapped, scaled NLP), ``run`` (nlpsol with progress, last
iterate and SIGINT handling), ``refine`` (hp mesh refinement), ``guess`` (InitialGuess),
``solution`` (OCPSolution), ``backend`` (OCPBackend plug-in base), ``casadi_lgr`` (built-in backend).
"""

from racesim.ocp.backend import OCPBackend
from racesim.ocp.casadi_lgr import CasadiLGR
from racesim.ocp.guess import InitialGuess
from racesim.ocp.mesh import Mesh, Radau
from racesim.ocp.problem import LapProblem
from racesim.ocp.refine import MeshRefinement
from racesim.ocp.solution import OCPSolution

__all__ = ["CasadiLGR", "InitialGuess", "LapProblem", "Mesh", "MeshRefinement", "OCPBackend", "OCPSolution", "Radau"]
