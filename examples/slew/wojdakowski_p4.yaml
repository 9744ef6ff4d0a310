# Wojdakowski (2015) P4: 3-DOF slew model (eq. 3.9) in modal coordinates, zero terminal
# flex, |Xdot| <= 0.75, |f2|, |f3| <= 1.5 (thesis Table 1: 35.14 s).
name: wojdakowski P4
dynamics:
  type: rigid_flex
  coordinates: modal
  M: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
  C: [[2, -1, 0], [-1, 2, -1], [0, -1, 1]]
  K: [[2, -1, 0], [-1, 2, -1], [0, -1, 1]]
  B: [[0, 0], [1, 0], [0, 1]]
initial: {X: [0, -10, 5], Xdot: [0, 0, 0.1], q: [0, 0, 0], qdot: [0, 0, 0]}
final:   {X: [0, 15, -15], Xdot: [0, 0.1, 0]}
terminal_zero_flex: true
controls: {lower: [-1.5, -1.5], upper: [1.5, 1.5]}
path_constraints:
  - {on: Xdot, entries: [1, 2], lower: -0.75, upper: 0.75, name: "|Xdot| <= 0.75"}
time: {guess: 34.0, upper: 200}
