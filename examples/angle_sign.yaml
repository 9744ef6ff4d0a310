# The sense of a chain's turns (README, "Geometry and the sense of turns"): three 1 m links
# of a planar frame, turned by +30 and then by -60 degrees about y. A positive angle turns
# the following links right-handedly about y, toward -z: clockwise in the drawing of
# `flexdyn show examples/angle_sign.yaml --plot angle_sign.png` (x to the right, z up).
# The second link points 30 degrees below +x (direction -30 deg, measured from +x toward
# +z), the third 30 degrees above it (+30 deg); the tip is back on z = 0 at x = 1 + 2 cos 30.
name: angle_sign
state: planar_frame
boundary: {left: clamped, right: free}
elements:
  - {type: beam, length: 1.0, EI: 1.0, EA: 100.0, mass_per_length: 1.0}
  - {type: angle, angle_deg: 30}       # +30: the next link turns toward -z (clockwise)
  - {type: beam, length: 1.0, EI: 1.0, EA: 100.0, mass_per_length: 1.0}
  - {type: angle, angle_deg: -60}      # -60: toward +z (counterclockwise), 30 deg above +x
  - {type: beam, length: 1.0, EI: 1.0, EA: 100.0, mass_per_length: 1.0}
  - {type: mass, mass: 0.5}
