# A high-performance arm in the spirit of W. J. Book (1976), "Dynamic analysis of a class of
# mixed lumped-distributed parameter systems via numerical techniques", design study (Figs. 6-9).
# The paper gives only: slightly more than 1 m long, 10 kg payload, 4 kg and 8 kg masses
# (hydraulic actuators and valves), tubes of outer radius r (0.04 m here), a controlled base
# joint tuned so that an equivalent rigid arm has 10 Hz eigenvalues. Everything else below is
# ASSUMED and stated here (the paper's figures with its data are missing from the text):
#
#   material      aluminium: E = 70 GPa, G = 26 GPa, density 2700 kg/m^3
#   tubes         outer radius 0.04 m, wall 0.004 m (t/r = 0.1); Timoshenko beams
#                 (L/r of about 10: shear and rotary inertia matter), Cowper shear coefficient
#   layout        base joint | 0.35 m tube | 8 kg actuator | 0.35 m tube | 4 kg actuator/valves |
#                 0.20 m tube | 1 kg wrist plate | 0.15 m tube | 10 kg payload (rigid body,
#                 0.10 m long, centre of mass at its middle)  -> 1.05 m to the payload flange
#   inertias      actuators as solid cylinders about a transverse axis (m (3 r^2 + h^2) / 12):
#                 8 kg, r = 0.06 m, h = 0.12 m -> 0.0168 kg m^2; 4 kg, r = 0.05, h = 0.10
#                 -> 0.0058 kg m^2; wrist plate 0.001 kg m^2; payload 10 kg cube of 0.10 m
#                 -> 10 (0.1^2 + 0.1^2) / 12 = 0.0167 kg m^2 about its centre of mass
#   base joint    no feedback controller yet (that comes with the closed-loop analyses): the
#                 joint is a rotational spring to ground at a pinned base, k_rot = J_rigid w^2
#                 with w = 2 pi 10 rad/s and J_rigid = 15.9 kg m^2 (rigid arm about the base:
#                 masses 8(0.35)^2 + 4(0.70)^2 + 1(0.90)^2 + 10(1.10)^2 + tubes 2.58(1.05)^3/3
#                 + point inertias), so k_rot = 15.9 (62.83)^2 = 6.28e4 N m/rad
name: book_arm
description: Book (1976) style two-actuator arm, r = 0.04 m, base joint as a spring
boundary: {left: pinned, right: free}
elements:
  - {type: ground_spring, k_rot: 6.28e4}                                   # base joint
  - {type: timoshenko_beam, length: 0.35,
     section: {shape: tube, outer_radius: 0.04, wall: 0.004},
     material: {E: 70.0e9, G: 26.0e9, density: 2700}}
  - {type: mass, mass: 8.0, inertia: 0.0168}                               # actuator
  - {type: timoshenko_beam, length: 0.35,
     section: {shape: tube, outer_radius: 0.04, wall: 0.004},
     material: {E: 70.0e9, G: 26.0e9, density: 2700}}
  - {type: mass, mass: 4.0, inertia: 0.0058}                               # actuator, valves
  - {type: timoshenko_beam, length: 0.20,
     section: {shape: tube, outer_radius: 0.04, wall: 0.004},
     material: {E: 70.0e9, G: 26.0e9, density: 2700}}
  - {type: mass, mass: 1.0, inertia: 0.001}                                # wrist plate
  - {type: timoshenko_beam, length: 0.15,
     section: {shape: tube, outer_radius: 0.04, wall: 0.004},
     material: {E: 70.0e9, G: 26.0e9, density: 2700}}
  - {type: rigid_body, mass: 10.0, inertia_cg: 0.0167, length: 0.10, cg: 0.05}  # payload
analyses:
  frequencies: {count: 8}
  frf:
    - {input: right:V, output: right:w, omega: "1:20000:4000", log: true}
    - {input: 0:M, output: 0:psi, omega: "1:20000:4000", log: true}
  modes: {count: 4, points: 41}
