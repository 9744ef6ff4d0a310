"""Independent finite-element model of planar frames (tests only).

Euler-Bernoulli frame elements (axial rod + Hermite beam, consistent mass), local DOFs
(u, w, theta) with theta = dw/dx, rotated into the first link's frame by the accumulated
elbow angles (right-handed about y: components (u, w) -> (c u - s w, s u + c w)).
Supports chains of beams, angles and point masses with clamped/free/pinned ends.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as sl

from flexdyn.model import elements as E


def _element(EA, EI, rhoA, L):
    k = np.zeros((6, 6))
    m = np.zeros((6, 6))
    ia, ib = [0, 3], [1, 2, 4, 5]
    k[np.ix_(ia, ia)] = EA / L * np.array([[1, -1], [-1, 1]])
    m[np.ix_(ia, ia)] = rhoA * L / 6 * np.array([[2, 1], [1, 2]])
    k[np.ix_(ib, ib)] = EI / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                                              [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]])
    m[np.ix_(ib, ib)] = rhoA * L / 420 * np.array([[156, 22 * L, 54, -13 * L], [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                                                   [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L**2, -22 * L, 4 * L**2]])
    return k, m


def frequencies(chain, *, per_member=16):
    """Natural frequencies (rad/s) of a planar frame chain."""
    nodes = 1
    entries = []
    point = []
    angle = 0.0
    for el in chain.elements:
        if isinstance(el, E.Beam):
            k, m = _element(el.EA, el.EI, el.mass_per_length, el.length / per_member)
            c, s = math.cos(angle), math.sin(angle)
            R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])    # global -> local
            T = np.zeros((6, 6))
            T[:3, :3] = R
            T[3:, 3:] = R
            for _ in range(per_member):
                entries.append((nodes - 1, T.T @ k @ T, T.T @ m @ T))
                nodes += 1
        elif isinstance(el, E.Angle):
            angle += math.radians(el.angle_deg)
        elif isinstance(el, E.PointMass):
            point.append((nodes - 1, el.mass, el.inertia))
        else:
            raise TypeError(el)
    n = 3 * nodes
    K = np.zeros((n, n))
    M = np.zeros((n, n))
    for a, k, m in entries:
        idx = list(range(3 * a, 3 * a + 6))
        K[np.ix_(idx, idx)] += k
        M[np.ix_(idx, idx)] += m
    for a, mass, J in point:
        M[3 * a, 3 * a] += mass
        M[3 * a + 1, 3 * a + 1] += mass
        M[3 * a + 2, 3 * a + 2] += J
    bc = {"clamped": (0, 1, 2), "pinned": (0, 1), "free": ()}
    fixed = [i for i in bc[chain.left]]
    fixed += [3 * (nodes - 1) + i for i in bc[chain.right]]
    keep = [i for i in range(n) if i not in fixed]
    vals = sl.eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True)
    return np.sqrt(np.clip(vals, 0, None))
