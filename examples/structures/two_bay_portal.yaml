# Two-bay portal frame: three steel columns (3 m, clamped bases) and two beams (4 m).
name: two_bay_portal
state: planar_frame
nodes:
  base1: {}
  top1: {}
  base2: {}
  top2: {}
  base3: {}
  top3: {}
members:
  - {from: base1, to: top1, direction_deg: 90, elements: [{type: beam, length: 3.0, EI: 2.1e6, EA: 4.2e8, mass_per_length: 78.5}]}
  - {from: top1, to: top2, direction_deg: 0, elements: [{type: beam, length: 4.0, EI: 2.1e6, EA: 4.2e8, mass_per_length: 78.5}]}
  - {from: base2, to: top2, direction_deg: 90, elements: [{type: beam, length: 3.0, EI: 2.1e6, EA: 4.2e8, mass_per_length: 78.5}]}
  - {from: top2, to: top3, direction_deg: 0, elements: [{type: beam, length: 4.0, EI: 2.1e6, EA: 4.2e8, mass_per_length: 78.5}]}
  - {from: base3, to: top3, direction_deg: 90, elements: [{type: beam, length: 3.0, EI: 2.1e6, EA: 4.2e8, mass_per_length: 78.5}]}
supports: {base1: clamped, base2: clamped, base3: clamped}
