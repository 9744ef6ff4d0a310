# The Book (1976) arm end to end (issue 11): `flexdyn arm-study examples/book_arm_slew.yaml --out out/book_study`
# 1. closed-loop eigenvalues of the arm with its PD-controlled base joint (Book's design rule:
#    an equivalent rigid arm with 10 Hz eigenvalues at damping ratio 1);
# 2. a minimum-time 90 degree slew driven by the base joint's motor torque (the loop opened:
#    the slew is the feed-forward torque), |torque| <= 1500 N m, the tip's elastic deflection
#    within +/- 0.4 mm, designed on the certified modal model (rigid-body mode + 3 modes) and
#    verified on the exact arm (every mode, Kelvin-Voigt damping included);
# 3. steering-along-zeros feed-forward of the tip along the same 1.806 m (90 degrees at
#    1.15 m) in 0.6 s, with the collocated joint-angle PD, simulated on the exact arm.
# ASSUMED as in book_arm_controlled.yaml (aluminium tubes r = 0.05 m, wall 4 mm, masses).
name: book_arm_study
description: Book (1976) arm, r = 0.05 m, PD base joint; slew and feed-forward on the exact arm
model: book_arm_controlled.yaml
eigenvalues: {region: "-400:10:-1.3:3000"}
slew:
  input: joint                     # the base joint's motor torque, its PD removed
  modes: 3
  outputs: {hub: joint, tip: "right:w"}
  initial: {rest: true}
  final: {rest: true, outputs: {hub: 1.5707963267948966}}
  controls: {lower: [-1500.0], upper: [1500.0]}
  path_constraints:
    - {on: elastic, name: tip, lower: -4.0e-4, upper: 4.0e-4}
feedforward:
  arm: {input: joint, output: "right:w"}
  reference: {kind: polynomial, smoothness: 3, distance: 1.806, duration: 0.6}
  design: {n_modes: 3, form: static, sampling_time: 0.001, accuracy: 1.0e-6}
  feedback: [{kind: hub_pd}]
  methods: [steering, stable_inversion, dcp, zpetc, feedback]
  simulation: {settle: 0.3}
  convergence_modes: [1, 2, 3, 4]
