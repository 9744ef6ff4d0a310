# Gans (2015) Ex. 5.1 / Table 5.1: fixed-free four-mass chain with an accelerometer
# (mu = 0.02, kappa = 50) on mass 4; eta = 0.02 dampers on the chain, none on the sensor.
name: four-dof-accelerometer
chain:
  masses: [1, 1, 1, 1, 0.02]
  springs: [1, 1, 1, 1, 50]
  dampers: [0.04, 0.04, 0.04, 0.04, 0]
B: [[1], [0], [0], [0], [0]]
