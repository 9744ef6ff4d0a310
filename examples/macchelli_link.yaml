# The rotating flexible link of Macchelli & Melchiorri (Section 4-5), run with
#   flexdyn feedforward examples/macchelli_link.yaml --out out/ff
# Moduli as printed in the paper (E = 200e06, G = 75e06); for steel use 200e9 / 75e9
# (and a sampling time about 30 times shorter: every frequency scales with sqrt(E)).
name: macchelli-link
description: pinned-free Timoshenko link, hub torque, tip position; steering along zeros + PD
link:
  length: 1.0          # m
  E: 200e6             # Pa (as printed)
  G: 75e6              # Pa (as printed)
  density: 7800        # kg/m^3
  width: 0.01          # m, square section
  height: 0.01         # m
  shear_coefficient: 0.85
reference:             # our choice (the paper gives none): C^3 rest-to-rest tip motion
  kind: polynomial
  smoothness: 3
  distance: 0.5        # m of tip travel (about 29 degrees)
  duration: 1.5        # s
design:
  n_modes: 4           # N_m
  form: paper          # eq. (25) as printed; 'static' avoids its unit-circle zeros
  sampling_time: 0.005 # s
  discretization: matched
  epsilon: auto        # perturbed output (27): the matched model has zeros on the unit circle
  accuracy: 1.0e-6     # |z_u|^-k_pre
plant:                 # virtual prototype
  n_elements: 100
  damping_ratio: 0.0   # undamped like the paper's linear runs
feedback:              # digital loops, each run with every method; stability is reported
  - kind: hub_pd       # collocated hub-angle PD, gains from a rigid-body design
  - kind: tip_pd       # the paper's PD on the tip error
    kp: 0.55
    kd: 0.001
methods: [steering, steering_zoh, stable_inversion, dcp, zpetc, feedback]
simulation:
  settle: 2.0          # s after the motion
