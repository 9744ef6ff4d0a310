# Two-mass bang-bang (no deflection limit): analytic t_f = 4.2178665104510 (switching equations).
name: two-mass bang-bang
dynamics: {type: mck, M: [[1,0],[0,1]], C: [[0,0],[0,0]], K: [[1,-1],[-1,1]], B: [[1],[0]]}
initial: {x: [0, 0], v: [0, 0]}
final:   {x: [1, 1], v: [0, 0]}
controls: {lower: [-1], upper: [1]}
time: {guess: 4.0}
