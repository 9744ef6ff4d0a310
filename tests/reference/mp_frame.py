"""Independent high-precision reference for planar frames of straight members (tests only).

Written from the field equations, sharing nothing with flexdyn: each member carries the
state ``[u, w, psi, N, V, M]`` (axial and transverse displacement in the member's axes,
slope, and the forces on the positive face of a cut along the same axes, and the
moment), with

* the rod ``u' = N / EA``, ``N' = -rhoA omega^2 u`` (closed form in cos/sin);
* the Euler-Bernoulli beam ``w' = psi``, ``psi' = M / EI``, ``M' = -V``,
  ``V' = -rhoA omega^2 w`` (closed form by the Cayley-Hamilton polynomial of the field
  matrix in cos/cosh);
* a rigid corner turning the axes by ``theta``: ``(u, w)`` and ``(N, V)`` are vectors and
  are rotated into the new member's axes; ``psi`` and ``M`` are unchanged.

The clamped start leaves the three forces unknown, the free end gives three conditions: the
frequency determinant is the 3x3 determinant of the forces at the end -- entire in omega.

Members are ``("member", L, EA, EI, rhoA)`` and corners ``("corner", theta_deg)``.
"""

from __future__ import annotations

import mpmath as mp

DPS = 40


def _member(L, EA, EI, rhoA, w2):
    L, EA, EI, rhoA = (mp.mpf(v) for v in (L, EA, EI, rhoA))
    T = mp.zeros(6, 6)
    k = mp.sqrt(rhoA * w2 / EA)
    T[0, 0], T[0, 3] = mp.cos(k * L), mp.sin(k * L) / (EA * k)
    T[3, 0], T[3, 3] = -EA * k * mp.sin(k * L), mp.cos(k * L)
    A = mp.zeros(4, 4)
    A[0, 1] = 1
    A[1, 2] = 1 / EI
    A[2, 3] = -1
    A[3, 0] = -rhoA * w2
    beta = (rhoA * w2 / EI) ** mp.mpf(0.25)
    x = beta * L
    C, c, S, s = mp.cosh(x), mp.cos(x), mp.sinh(x), mp.sin(x)
    A2 = A * A
    B = ((C + c) / 2) * mp.eye(4) + ((S + s) / (2 * beta)) * A + \
        ((C - c) / (2 * beta**2)) * A2 + ((S - s) / (2 * beta**3)) * A2 * A
    # bending state [w, psi, M, V] sits at positions [1, 2, 5, 4] of [u, w, psi, N, V, M]
    pos = [1, 2, 5, 4]
    for i in range(4):
        for j in range(4):
            T[pos[i], pos[j]] = B[i, j]
    return T


def _corner(theta_deg):
    t = mp.radians(mp.mpf(theta_deg))
    c, s = mp.cos(t), mp.sin(t)
    R = mp.eye(6)
    for a, b in ((0, 1), (3, 4)):          # components in the new axes
        R[a, a], R[a, b], R[b, a], R[b, b] = c, s, -s, c
    return R


def determinant(items, omega):
    """The frequency determinant of a clamped-free frame at a real ``omega``."""
    with mp.workdps(DPS):
        w2 = mp.mpf(omega) ** 2
        Z = mp.zeros(6, 3)
        Z[3, 0] = Z[4, 1] = Z[5, 2] = 1          # clamped: the forces are the unknowns
        for it in items:
            Z = (_member(*it[1:], w2) if it[0] == "member" else _corner(it[1])) * Z
        M = mp.matrix([[Z[i, j] for j in range(3)] for i in (3, 4, 5)])
        return mp.det(M)


def root_near(items, omega, rel=1e-6):
    """The root of :func:`determinant` bracketed in ``omega (1 -+ rel)`` (bisection)."""
    with mp.workdps(DPS):
        a, b = mp.mpf(omega) * (1 - rel), mp.mpf(omega) * (1 + rel)
        fa = determinant(items, a)
        if mp.sign(fa) == mp.sign(determinant(items, b)):
            raise ValueError(f"no sign change around {omega}")
        for _ in range(120):
            m = (a + b) / 2
            fm = determinant(items, m)
            if mp.sign(fm) == mp.sign(fa):
                a, fa = m, fm
            else:
                b = m
        return (a + b) / 2
