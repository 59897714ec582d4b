# The paper's car on the synthetic Darlington Raceway (anticlockwise, variable camber).
schema_version: 1
name: Darlington, paper car
car: ../cars/nascar_cup.yaml
track: ../tracks/darlington.yaml
direction: forward
surface: curved
solver:
  # 150 intervals of degree 3 (450 collocation points, ~4.7 m apart) keep `make demo` to minutes;
  # bench/ocp_darlington.py measures 250-2000 intervals.
  intervals: 150
  degree: 3
  qss_step: 10.0
