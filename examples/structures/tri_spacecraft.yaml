# A hub with three flexible appendages at 120 degrees (the classic slewing benchmark),
# free in the plane: 3 rigid-body modes.
name: tri_spacecraft
state: planar_frame
nodes:
  hub: {mass: 3.0, inertia: 1.5}
  a: {}
  b: {}
  c: {}
members:
  - {from: hub, to: a, direction_deg: 0,   elements: [{type: beam, length: 1.0, EI: 1.0, EA: 100.0, mass_per_length: 1.0}]}
  - {from: hub, to: b, direction_deg: 120, elements: [{type: beam, length: 1.0, EI: 1.0, EA: 100.0, mass_per_length: 1.0}]}
  - {from: hub, to: c, direction_deg: 240, elements: [{type: beam, length: 1.0, EI: 1.0, EA: 100.0, mass_per_length: 1.0}]}
supports: {}
