# A two-link planar arm with its elbow at 90 degrees (state planar_frame: axial and bending
# motion coupled at the elbow). Links: aluminium tubes, outer radius 25 mm, wall 3 mm, 0.6 m
# and 0.5 m long (ASSUMED); base and elbow joints held by their proportional gains (static
# stiffness kp, undamped) so that the natural frequencies are defined; a 2 kg elbow actuator
# and a 1 kg payload. `flexdyn run examples/two_link_arm_90.yaml --out out/arm90` gives the
# certified frequencies, the deformed mode shapes and the frequencies against the elbow
# angle from 0 to 180 degrees.
name: two_link_arm_90
state: planar_frame
boundary: {left: clamped, right: free}
elements:
  - {type: joint, to: link, motor_inertia: 0.002, controller: {kp: 4000}}   # base (clamped housing)
  - {type: beam, length: 0.6, section: &tube {shape: tube, outer_radius: 0.025, wall: 0.003},
     material: &alu {E: 70.0e9, G: 26.0e9, density: 2700}}
  - {type: mass, mass: 2.0, inertia: 0.002}                                # elbow actuator
  - {type: angle, angle_deg: 90}
  - {type: joint, to: link, motor_inertia: 0.001, controller: {kp: 1500}}   # elbow
  - {type: beam, length: 0.5, section: *tube, material: *alu}
  - {type: mass, mass: 1.0, inertia: 0.001}                                # payload
analyses:
  frequencies: {count: 8}
  modes: {count: 4, points: 21}
  sweep:
    - {param: "elements[3].angle_deg=0:180:19", count: 6,
       label: "natural frequencies against the elbow angle (0 to 180 deg)"}
