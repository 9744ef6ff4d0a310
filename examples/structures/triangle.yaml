# A closed triangular frame (equilateral, 1 m sides), pinned at a.
name: triangle
state: planar_frame
nodes:
  a: {}
  b: {}
  c: {}
members:
  - {from: a, to: b, direction_deg: 0,   elements: [{type: beam, length: 1.0, EI: 1.0, EA: 1000.0, mass_per_length: 1.0}]}
  - {from: b, to: c, direction_deg: 120, elements: [{type: beam, length: 1.0, EI: 1.0, EA: 1000.0, mass_per_length: 1.0}]}
  - {from: c, to: a, direction_deg: 240, elements: [{type: beam, length: 1.0, EI: 1.0, EA: 1000.0, mass_per_length: 1.0}]}
supports: {a: pinned}
