# A spatial two-link arm: the second link leaves the plane of the first (state spatial, 12
# states: bending in two planes, torsion, extension). Base joint about the vertical z axis
# and a shoulder pitch joint about y, both held by their static gains; the elbow turns the
# second link 90 degrees about the first link's x axis and then 60 degrees about the new z
# axis, out of the first link's plane. Circular steel tubes (ASSUMED: outer radius 20 mm,
# wall 2 mm, 0.5 m links), 1.5 kg elbow actuator, 0.5 kg payload.
name: spatial_arm
state: spatial
boundary: {left: clamped, right: free}
elements:
  - {type: joint, to: link, axis: z, motor_inertia: 0.001, controller: {kp: 3000}}
  - {type: joint, to: link, axis: y, motor_inertia: 0.001, controller: {kp: 3000}}
  - {type: beam, length: 0.5, section: &tube {shape: tube, outer_radius: 0.02, wall: 0.002},
     material: &steel {E: 2.0e11, G: 8.0e10, density: 7800}}
  - {type: mass, mass: 1.5, inertia: 0.001}
  - {type: angle, axis: x, angle_deg: 90}
  - {type: angle, axis: z, angle_deg: 60}
  - {type: beam, length: 0.5, section: *tube, material: *steel}
  - {type: mass, mass: 0.5, inertia: 0.0002}
analyses:
  frequencies: {count: 10}
  modes: {count: 4, points: 21}
  frf:
    - {input: right:Vz, output: right:w, omega: "1:3000:2000", log: true}
