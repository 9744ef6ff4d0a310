# Double integrator rest-to-rest, |u| <= 1, distance 1: analytic t_f = 2.
name: double integrator
dynamics: {type: linear, A: [[0, 1], [0, 0]], B: [[0], [1]]}
initial: {x1: [0], x2: [0]}
final:   {x1: [1], x2: [0]}
controls: {lower: [-1], upper: [1]}
time: {guess: 1.0}
