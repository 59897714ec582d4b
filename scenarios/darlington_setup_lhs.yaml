# Latin hypercube over brake balance, front grip and aero scaling: `racesim sweep scenarios/darlington_setup_lhs.yaml`
schema_version: 1
name: Darlington set-up, Latin hypercube
scenario: darlington.yaml
method: lhs
count: 24
seed: 1
parameters:
  car.powertrain.brake_balance: 0.40:0.50
  car.tyres.fr.mu_x1: {start: 0.80, stop: 0.90}   # nominal 0.8555
  car.aero.area: 2.0:2.5                          # aero reference area (m^2), nominal 2.24
solver:
  intervals: 100
  qss_step: 20.0
