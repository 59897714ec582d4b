# NASCAR Cup car of the paper, Darlington set-up.
# Chassis: Table A2. Tyres: Table A3 (per corner) with the Table A2 wheel radii.
# Spring rates: implied by the Appendix 5 numbers (MODEL_NOTES §5).
schema_version: 1
name: NASCAR Cup (paper, Tables A2-A3)
chassis:
  g: 9.81
  mass: 1552.20
  corner_mass_fr: 445.14
  corner_mass_fl: 329.28
  corner_mass_rr: 282.88
  corner_mass_rl: 417.79
  i_xx: 442.85
  i_yy: 2423.28
  i_zz: 2616.23
  length: 2.7895
  a: 1.325
  b: 1.465
  h: 0.396
  w_f: 0.778
  w_r: 0.783
  p1: [0.834898, 0.697738, 0.10033]
  p2: [0.83439, -0.6971792, 0.08382]
  p3: [-0.8127492, 0.6975856, 0.16637]
  p4: [-0.8134096, -0.6989064, 0.1477772]
  p5: [2.491486, 0.0004572, 0.0271272]
  p6: [2.3992332, -0.5836666, 0.0195072]
  p7: [2.3995634, 0.5846318, 0.0358648]
tyres:
  fr: {model: perantoni, radius: 0.364, fz1: -5524.54, fz2: -13728.37, mu_x1: 0.855517, mu_x2: 0.898665,
       kappa1: 0.046921, kappa2: 0.038575, mu_y1: 0.863775, mu_y2: 0.700057, alpha1: 0.067888,
       alpha2: 0.057476, q_x: 1.498353, q_y: 1.569762}
  fl: {model: perantoni, radius: 0.358, fz1: -4472.44, fz2: -6367.52, mu_x1: 1.14857, mu_x2: 1.18797,
       kappa1: 0.04789, kappa2: 0.04423, mu_y1: 1.29157, mu_y2: 1.29157, alpha1: 0.05656,
       alpha2: 0.04679, q_x: 1.13194, q_y: 1.34450}
  rr: {model: perantoni, radius: 0.361, fz1: -5254.62, fz2: -13521.04, mu_x1: 0.936367, mu_x2: 0.937544,
       kappa1: 0.051107, kappa2: 0.040467, mu_y1: 0.885916, mu_y2: 0.696319, alpha1: 0.075406,
       alpha2: 0.063077, q_x: 1.496790, q_y: 1.605538}
  rl: {model: perantoni, radius: 0.359, fz1: -5019.47, fz2: -6297.70, mu_x1: 1.160195, mu_x2: 1.186992,
       kappa1: 0.046764, kappa2: 0.044357, mu_y1: 1.198614, mu_y2: 1.065799, alpha1: 0.055311,
       alpha2: 0.050978, q_x: 1.131497, q_y: 1.362036}
suspension:
  model: linear_springs
  k_fr: 281.63e3
  k_fl: 131.94e3
  k_rr: 199.97e3
  k_rl: 50.75e3
powertrain:
  model: power_limited
  p_max: 410.135e3
  brake_balance: 0.45
  k_diff: 2.5e4
