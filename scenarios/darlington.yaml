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
  # guess stations every 40 m: the guess takes 2.4 s instead of 9.3 s at 10 m, and the cold solve
  # needs fewer iterations from it (500 intervals, curved: 287 against 311; flat: 305 against 350)
  qss_step: 40.0
  # a cold start through 60 then 120 uniform intervals: on an oval the coarse laps are close to the fine
  # one, and the ladder saved iterations (the track-derived default, `auto`, has none: see
  # racesim/lap/track_defaults.py for why a road course does better without)
  coarse_intervals: [60, 120]
