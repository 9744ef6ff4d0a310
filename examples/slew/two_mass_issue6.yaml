# The YAML form of issue 6: two masses, spring between them, force on mass 1,
# rest-to-rest move of 1 with |x1 - x2| <= 0.3.
name: two-mass with deflection limit
dynamics: {type: mck, M: [[1,0],[0,1]], C: [[0,0],[0,0]], K: [[1,-1],[-1,1]], B: [[1],[0]]}
initial: {x: [0, 0], v: [0, 0]}
final:   {x: [1, 1], v: [0, 0]}
controls: {lower: [-1], upper: [1]}
objective: {time: 1.0, effort: 0.0}
path_constraints:
  - {on: x, row: [1, -1], lower: -0.3, upper: 0.3}
time: {guess: 4.5}
