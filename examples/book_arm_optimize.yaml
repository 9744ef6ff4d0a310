# Book (1976) design study as an optimization: the lightest two-link tube structure for the
# 10 kg payload arm of examples/book_arm_controlled.yaml, with the PD gains of the base joint,
# that meets the closed-loop requirements below. Run:
#
#   flexdyn optimize examples/book_arm_optimize.yaml --out out/book_opt
#
# The paper swept the tube radius r by hand (all four tubes, wall 4 mm, gains by the rigid-PD
# rule 10 Hz / zeta 1) and chose r = 0.05 m; `compare:` repeats that sweep (cases/book.py) and,
# because the paper also varied the velocity gain, the same sweep with the two gains re-tuned
# for each r. The report (report.md) says how much the optimum saves against both.
#
# Links: the inner link is the two 0.35 m tubes (elements 1 and 3, base to the 4 kg actuator),
# the outer link the 0.20 m and 0.15 m tubes (elements 5 and 7, to the payload). The model file
# shares one tube section between all four tubes (a YAML anchor); `anchors: separate` gives each
# tube its own copy, and the links tie the tubes of each link together.
#
# Requirements (the issue's): every closed-loop root below 40 Hz (the dominant ones; the region's
# upper edge is 2 pi 40 = 251.3 rad/s) has damping ratio >= 0.5 and natural frequency >=
# 2 pi 10 = 62.83 rad/s; the first free frequency of the undamped arm with the joint free is
# above 40 Hz (so no structural root enters the region); the static tip deflection under the
# payload's weight (98.1 N at the tip, joint stiffness included) is at most 1 mm; and the walls
# stay at least 5 % of the radius (D/t <= 40, a usual limit against local buckling of aluminium
# tubes; ASSUMED, not from the paper), at least 1 mm.
name: book_arm_optimize
model: book_arm_controlled.yaml
anchors: separate
variables:
  - {path: "elements[1].section.outer_radius", lower: 0.015, upper: 0.1}
  - {path: "elements[1].section.wall", lower: 0.001, upper: 0.012}
  - {path: "elements[5].section.outer_radius", lower: 0.015, upper: 0.1}
  - {path: "elements[5].section.wall", lower: 0.001, upper: 0.012}
  - {path: "elements[0].controller.rigid_pd.frequency_hz", lower: 5.0, upper: 40.0}
  - {path: "elements[0].controller.rigid_pd.damping_ratio", lower: 0.3, upper: 3.0}
links:
  - {path: "elements[3].section.outer_radius", of: "elements[1].section.outer_radius"}
  - {path: "elements[3].section.wall", of: "elements[1].section.wall"}
  - {path: "elements[7].section.outer_radius", of: "elements[5].section.outer_radius"}
  - {path: "elements[7].section.wall", of: "elements[5].section.wall"}
objective: {minimize: member_mass}
constraints:
  - {eigenvalues: {region: "-600:10:-1:251.3"}, min_damping_ratio: 0.5,
     min_natural_frequency: 62.83, name: "closed-loop roots below 40 Hz"}
  - {frequency: 1, variant: free, min: 251.3, name: "first free frequency (rad/s)"}
  - {static_deflection: {load: "right:V", force: 98.1, output: "right:w"}, max: 1.0e-3,
     name: "static tip deflection under the payload (m)"}
  - {quantity: {ratio: ["elements[1].section.wall", "elements[1].section.outer_radius"]},
     min: 0.05, name: "inner wall / radius"}
  - {quantity: {ratio: ["elements[5].section.wall", "elements[5].section.outer_radius"]},
     min: 0.05, name: "outer wall / radius"}
report:
  step: {input: "right:V", output: "right:w", t_max: 0.4}
  region: "-600:10:-1:1500"
compare:
  sweep: "elements[1].section.outer_radius=0.03:0.08:11"
  label: "paper's radius sweep (wall 4 mm, all four tubes)"
  chosen: 0.05
  tune: ["elements[0].controller.rigid_pd.frequency_hz",
         "elements[0].controller.rigid_pd.damping_ratio"]
