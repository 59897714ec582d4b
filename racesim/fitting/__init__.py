"""Track fitting from survey data: the paper's secondary optimal-control problem (Sections 2–3).

Modules: :mod:`~racesim.fitting.survey` (CSV loaders and checks), :mod:`~racesim.fitting.generator`
(synthetic survey of a known track), :mod:`~racesim.fitting.projection` (initial centre line and
association of survey points with s), :mod:`~racesim.fitting.ocp` (the fitting NLP, CasADi + IPOPT),
:mod:`~racesim.fitting.export` (track YAML), :mod:`~racesim.fitting.report` (residuals, JSON, PNG,
accuracy against a known truth).
"""
