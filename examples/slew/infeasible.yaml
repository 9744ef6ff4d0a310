# Contradictory: the target x1 = 1 lies outside the path constraint x1 <= 0.5.
name: infeasible double integrator
dynamics: {type: linear, A: [[0, 1], [0, 0]], B: [[0], [1]]}
initial: {x1: [0], x2: [0]}
final:   {x1: [1], x2: [0]}
controls: {lower: [-1], upper: [1]}
path_constraints:
  - {on: x1, lower: -1, upper: 0.5}
