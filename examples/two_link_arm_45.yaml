# The two-link planar arm with its elbow at 45 degrees and PD-controlled joints: certified
# closed-loop eigenvalues, the tip response, and the closed-loop eigenvalues against the
# elbow angle (0 to 180 degrees). Geometry and masses as in two_link_arm_90.yaml (ASSUMED);
# PD gains chosen for about 8 Hz joint bandwidth; light Kelvin-Voigt damping in the tubes.
name: two_link_arm_45
state: planar_frame
boundary: {left: clamped, right: free}
elements:
  - {type: joint, to: link, motor_inertia: 0.002, controller: {kp: 4000, kd: 40}}
  - {type: beam, length: 0.6, kelvin_voigt: 1.0e-5,
     section: &tube {shape: tube, outer_radius: 0.025, wall: 0.003},
     material: &alu {E: 70.0e9, G: 26.0e9, density: 2700}}
  - {type: mass, mass: 2.0, inertia: 0.002}
  - {type: angle, angle_deg: 45}
  - {type: joint, to: link, motor_inertia: 0.001, controller: {kp: 1500, kd: 12}}
  - {type: beam, length: 0.5, kelvin_voigt: 1.0e-5, section: *tube, material: *alu}
  - {type: mass, mass: 1.0, inertia: 0.001}
analyses:
  eigenvalues: {region: "-1600:5:-1:3500"}
  frf:
    - {input: right:V, output: right:w, omega: "1:3000:3000", log: true}
  sweep:
    - {param: "elements[3].angle_deg=0:180:19", region: "-1600:5:-1:3500",
       label: "closed-loop eigenvalues, elbow angle 0 (o) to 180 deg"}
