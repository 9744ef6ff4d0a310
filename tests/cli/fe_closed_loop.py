"""An independent finite-element model of test_cli_closedloop's arm (tests only).

Pinned base with a PD joint (rotational spring kp, damper kd and the motor inertia J at the
root slope: the joint's impedance J s^2 + kd s + kp), one Euler-Bernoulli beam with
Kelvin-Voigt damping (EI -> EI (1 + eta s), so C_beam = eta K_beam exactly), a tip mass
with rotary inertia. Hermite cubic elements with consistent mass (eigenvalues converge at
O(h^4)). Shares no code with flexdyn.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sl

PARAMS = dict(J=0.05, kp=400.0, kd=20.0, L=0.5, EI=10.0, m=1.0, eta=0.002, tip_mass=0.5,
              tip_inertia=0.01)


def matrices(*, per_member=40, **overrides):
    p = dict(PARAMS, **overrides)
    n, h = per_member, p["L"] / per_member
    EI, m = p["EI"], p["m"]
    k = EI / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h**2, -6 * h, 2 * h**2],
                              [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h**2, -6 * h, 4 * h**2]])
    me = m * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h**2, 13 * h, -3 * h**2],
                                 [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h**2, -22 * h, 4 * h**2]])
    size = 2 * (n + 1)
    K, M = np.zeros((size, size)), np.zeros((size, size))
    for e in range(n):
        i = slice(2 * e, 2 * e + 4)
        K[i, i] += k
        M[i, i] += me
    C = p["eta"] * K
    K[1, 1] += p["kp"]
    C[1, 1] += p["kd"]
    M[1, 1] += p["J"]
    M[-2, -2] += p["tip_mass"]
    M[-1, -1] += p["tip_inertia"]
    keep = np.arange(1, size)           # pinned: w(0) = 0
    return K[np.ix_(keep, keep)], C[np.ix_(keep, keep)], M[np.ix_(keep, keep)]


def eigenvalues(**kw):
    """All eigenvalues of M q'' + C q' + K q = 0 (first-order form)."""
    K, C, M = matrices(**kw)
    n = K.shape[0]
    I, Z = np.eye(n), np.zeros((n, n))
    # generalized form [[0, I], [-K, -C]] x = s [[I, 0], [0, M]] x (no inverse of M)
    return sl.eigvals(np.block([[Z, I], [-K, -C]]), np.block([[I, Z], [Z, M]]))


def tip_receptance(s, **kw):
    """w(L) / V(L): tip deflection per unit tip force at the complex frequencies s."""
    K, C, M = matrices(**kw)
    f = np.zeros(K.shape[0])
    f[-2] = 1.0                         # tip w is the second-last DOF
    return np.array([np.linalg.solve(sk**2 * M + sk * C + K, f)[-2] for sk in np.atleast_1d(s)])
