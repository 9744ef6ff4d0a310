# Wojdakowski (2015) P11: double gimbal, fixed modal model + fictitious torques,
# zero terminal flex (thesis Table 2: 6.496 s). Angles in radians (40 deg = 0.6981317).
name: wojdakowski P11
dynamics: {type: builtin, model: dgm_fictitious}
initial: {theta: [0.6981317007977318, 0.3490658503988659], omega: [0, 0],
          phi: [0.6981317007977318, 0.3490658503988659], phidot: [0, 0]}
final:   {theta: [0, 0.6981317007977318], omega: [0, 0],
          phi: [0, 0.6981317007977318], phidot: [0, 0]}
controls: {lower: [-1.5, -1.5], upper: [1.5, 1.5]}
path_constraints:
  - {on: omega, lower: -1, upper: 1, name: "|omega| <= 1 rad/s"}
time: {guess: 6.5, upper: 100}
