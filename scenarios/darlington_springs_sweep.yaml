# Rear spring rates at Darlington: what is each N/m worth? `racesim sweep scenarios/darlington_springs_sweep.yaml`
schema_version: 1
name: Darlington rear wheel rates
scenario: darlington.yaml
method: grid
parameters:
  car.suspension.k_rl: 40e3:80e3:5       # nominal 50.75e3 N/m
  car.suspension.k_rr: [180e3, 200e3, 220e3]  # nominal 199.97e3 N/m
solver:
  intervals: 100
  qss_step: 20.0
workers: 2
best: 5
