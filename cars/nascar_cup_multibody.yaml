# The multibody car's own data (issue [L]): what the paper does not give, with its reasoning.
# A car file uses it with `multibody: nascar_cup_multibody.yaml` (without the key, these same values
# are the defaults: racesim/multibody_data.py, tests/model/test_multibody_car.py checks they agree).
# SI units. The sprung mass, its mass centre and inertia are the Table A2 car less these parts.
schema_version: 1
# Wheel and tyre about 31 kg (a 15x12 in steel wheel about 11 kg, a Cup tyre about 20 kg); hub,
# upright and brake about 24 kg in front, 29 kg at the rear (the larger hub carrier).
unsprung_mass_front: 55.0
unsprung_mass_rear: 60.0
wheel_mass: 31.0
# about m R^2 / 2 for 31 kg at R = 0.36 m, plus the brake rotor's 0.1 kg m^2
wheel_spin_inertia: 2.1
carrier_inertia: 0.6
# Cup tyres at 25-50 psi: about 2000 lb/in; damping about 5 % of critical on the unsprung mass
tyre_vertical_stiffness: 3.5e5
tyre_vertical_damping: 600.0
# about 30 % of critical on each corner's sprung share
damper_front: 6000.0
damper_rear: 5000.0
# linear dampers by default; a characteristic at the wheel replaces the rate, for example a digressive one
# with stiffer rebound (speeds and forces increasing, through [0, 0]):
# damper_curve_front: [[-0.5, -4000], [-0.05, -900], [0, 0], [0.05, 450], [0.5, 1800]]
# bump and rebound stops (a urethane stop about 3000 lb/in): about 2 in of front and 3 in of rear bump
# travel from the set-up; the Darlington laps at 90-97 % of the optimal speeds use 26-31 mm front and
# 56-64 mm rear, so they touch only nearer the limit
bump_stop_stiffness: 5.0e5
bump_stop_gap_front: 0.05
bump_stop_gap_rear: 0.075
rebound_gap: 0.06
# the Appendix 5 set-up carries the car on its four corner springs: no bars
anti_roll_bar_front: 0.0
anti_roll_bar_rear: 0.0
# short-long-arm front (negative: the top of the wheel moves inboard in bump), trailing-arm-like rear
camber_gain_front: -0.35
camber_gain_rear: -0.1
bump_steer_front: 0.0
bump_steer_rear: 0.0
track_change_front: 0.05
track_change_rear: 0.02
# transient slips: about 0.2-0.4 m longitudinal, one to two contact-patch lengths laterally
relaxation_length_x: 0.3
relaxation_length_y: 0.5
# 0.25 kg m^2 at the crank times a 3.5:1 overall ratio squared, split between the rear wheels
drivetrain_inertia: 3.0
# about 1.2 g of deceleration at a 0.36 m rolling radius
brake_torque_max: 7000.0
max_drive_torque: 6000.0
# steering-wheel angle per road-wheel angle
rack_ratio: 13.0
# the locked differential's compliance: two half-shafts of about 40 kN m/rad in series, lightly damped
axle_torsional_stiffness: 2.0e4
axle_torsional_damping: 30.0
