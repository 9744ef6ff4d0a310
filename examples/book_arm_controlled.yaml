# Book (1976) design study, nine-element model (Figs. 6, 8, 9): four distributed beams, one
# controlled joint, four rigid masses. `flexdyn run examples/book_arm_controlled.yaml --out out/`
# gives the closed-loop eigenvalues, the tip impulse response at r = 0.05 m (Fig. 9), the root
# locus of the dominant eigenvalues as the tube radius goes from 0.03 to 0.08 m (Fig. 8), and
# the locus against the velocity gain. The same model is flexdyn.cases.book.model_dict(0.05).
#
# ASSUMED (the paper states only the lengths "slightly more than 1 m", the masses and r):
#   aluminium E = 70 GPa, G = 26 GPa, density 2700 kg/m^3; Timoshenko tubes with a constant
#   wall of 4 mm; Kelvin-Voigt structural damping eta = 1e-5 s; layout base joint | 0.35 m |
#   8 kg actuator | 0.35 m | 4 kg actuator and valves | 0.20 m | 1 kg wrist plate | 0.15 m |
#   10 kg payload (rigid, 0.10 m long, cg in the middle); actuator rotary inertias of solid
#   cylinders (8 kg: r 0.06, h 0.12 -> 0.0168; 4 kg: r 0.05, h 0.10 -> 0.0058 kg m^2); payload
#   0.0167 kg m^2 (10 kg cube of 0.1 m); base joint pinned, PD torque, no motor inertia.
#   Gains: the paper's rule, "eigenvalues of magnitude 10 Hz and damping ratio 1.0 for an
#   equivalent rigid inertia": kp = J w^2, kd = 2 zeta w J, w = 2 pi 10 rad/s, J the rigid
#   inertia about the joint (computed by flexdyn from the elements, recomputed when r changes).
# The tube section is one YAML anchor (&tube), so sweeping elements[1].section.outer_radius
# changes all four tubes.
name: book_arm_9el
boundary: {left: pinned, right: free}
elements:
  - {type: joint, to: ground, controller: {rigid_pd: {frequency_hz: 10, damping_ratio: 1.0}}}
  - {type: timoshenko_beam, length: 0.35, kelvin_voigt: 1.0e-5,
     section: &tube {shape: tube, outer_radius: 0.05, wall: 0.004},
     material: &alu {E: 70.0e9, G: 26.0e9, density: 2700}}
  - {type: mass, mass: 8.0, inertia: 0.0168}
  - {type: timoshenko_beam, length: 0.35, kelvin_voigt: 1.0e-5, section: *tube, material: *alu}
  - {type: mass, mass: 4.0, inertia: 0.0058}
  - {type: timoshenko_beam, length: 0.20, kelvin_voigt: 1.0e-5, section: *tube, material: *alu}
  - {type: mass, mass: 1.0, inertia: 0.001}
  - {type: timoshenko_beam, length: 0.15, kelvin_voigt: 1.0e-5, section: *tube, material: *alu}
  - {type: rigid_body, mass: 10.0, inertia_cg: 0.0167, length: 0.10, cg: 0.05}
analyses:
  eigenvalues: {region: "-400:10:-1.3:3000"}
  frf:
    - {input: right:V, output: right:w, omega: "1:6000:4000", log: true}
  impulse:
    - {input: right:V, output: right:w, t_max: 0.4}     # Fig. 9 (r = 0.05 m)
  sweep:
    - {param: "elements[1].section.outer_radius=0.03:0.08:11", region: "-400:10:-1.3:3000",
       label: "Fig. 8: closed-loop eigenvalues, tube radius 0.03 (o) to 0.08 m"}
    - {param: "elements[0].controller.rigid_pd.damping_ratio=0.3:1.5:13",
       region: "-400:10:-1.3:300",
       label: "velocity gain: rigid-design damping ratio 0.3 (o) to 1.5, r = 0.05 m"}
