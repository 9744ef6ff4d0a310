# Gans (2015) Ex. 4.2b: ten-storey shear building, m = k = 1 (frequencies in units of
# sqrt(k/m)), proportional damping C = 2*eta*K with eta = 0.01, ground-floor force input.
name: building
chain:
  masses: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]
  springs: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]
  dampers: [0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02]
  ends: fixed-free
B: [[1], [0], [0], [0], [0], [0], [0], [0], [0], [0]]
