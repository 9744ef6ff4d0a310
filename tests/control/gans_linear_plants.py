"""Linear plant matrices of the Gans (2015) systems as listed in gans-cases.md (S1–S4).

Written out by hand here (independently of flexdyn.cases.gans) so the design tests check
the library against the reference document, not against itself.
"""

import numpy as np

G = 9.81


def servo(K=0.868, R=4.0, I=10.0):
    """S1: x = [θ, θ̇], A = [[0, 1], [0, -Kα]], b = [0, α], α = K/(IR)."""
    a = K / (I * R)
    return np.array([[0, 1], [0, -K * a]]), np.array([0, a])


def maglev(n=2, z0=-0.5, m=1.0, Cn=1.0, L=0.01, R=1.0):
    """S2: A = [[0,1,0],[-ng/z0,0,2g/i0],[0,0,-R/L]], b = [0,0,1/L], i0 = sqrt(mg|z0|^n/Cn)."""
    i0 = np.sqrt(m * G * abs(z0) ** n / Cn)
    A = np.array([[0, 1, 0], [-n * G / z0, 0, 2 * G / i0], [0, 0, -R / L]])
    return A, np.array([0, 0, 1 / L]), i0


def crane4(M=100.0, m=50.0, l=2.0, r=0.4, K=0.868, R=4.0):
    """S3 low-inductance crane, x = [y, θ, ẏ, θ̇]."""
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                  [0, m * G / M, -K**2 / (M * r**2 * R), 0],
                  [0, -(M + m) * G / (M * l), K**2 / (l * M * r**2 * R), 0]])
    b = K / (M * l * r * R) * np.array([0, 0, -l, 1])
    return A, b


def crane5(M=100.0, m=50.0, l=2.0, r=0.4, K=0.868, R=4.0, L=0.01, inverted=False):
    """S4 high-inductance crane / inverted pendulum, x = [y, θ, ẏ, θ̇, i] (A53 = +K/(rL))."""
    s = -1.0 if inverted else 1.0
    A = np.array([[0, 0, 1, 0, 0], [0, 0, 0, 1, 0],
                  [0, s * m * G / M, 0, 0, -K / (M * r)],
                  [0, -s * (M + m) * G / (M * l), 0, 0, K / (M * l * r)],
                  [0, 0, K / (r * L), 0, -R / L]])
    return A, np.array([0, 0, 0, 0, 1 / L])


def pendulum_on_cart():
    """Ex. 8.7 with Table 8.3 values but r = 0.3 (gans-cases.md)."""
    return crane5(M=20.0, m=2.0, l=1.0, r=0.3, inverted=True)
