# Gans (2015) quarter car: unsprung mass m1 on the tyre k1, sprung mass m2 on the
# suspension k3 with damper c3 (lb, in, s units as in the book). Input: road force on m1.
name: quarter-car
M: [[0.194, 0], [0, 2.479]]
C: [[15.06, -15.06], [-15.06, 15.06]]
K: [[1341, -143], [-143, 143]]
B: [[1], [0]]
dofs: [wheel, body]
