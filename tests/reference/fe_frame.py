"""Independent finite-element model of planar frames (tests only).

Euler-Bernoulli frame elements (axial rod + Hermite beam, consistent mass), local DOFs
(u, w, theta) with theta = dw/dx, rotated into the first link's frame by the accumulated
elbow angles (right-handed about y: components (u, w) -> (c u - s w, s u + c w)).
Supports chains of beams, angles, point masses and rigid bodies with clamped/free/pinned
ends.

A rigid body (length ``L``, mass ``m``, ``J_cg``, centre of mass at ``cg`` along the local
axis) is written from small-rotation kinematics, not from flexdyn's rigid links: with the
body's axis ``e = (cos a, -sin a)`` in global ``(u, w)`` (the elements' local x axis), a point at ``r`` from the left node
moves by ``(u - theta r_w, w + theta r_u)``; the body's mass matrix at its left node is
``m [[1, 0, -r_w], [0, 1, r_u], [-r_w, r_u, |r|^2]] + J_cg e_theta e_theta^T`` with
``r = cg e``, and the right node is a slave of the left one (``r = L e``), eliminated by
expressing every later DOF through a 3x3 map of the master node's DOFs.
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
    entries = []            # (master node of the left end, 3x3 map G, k, m) per element
    point = []              # (master node, G, 3x3 mass matrix)
    angle = 0.0
    G = np.eye(3)           # current station's DOFs = G @ (master node's DOFs)
    for el in chain.elements:
        if isinstance(el, E.Beam):
            k, m = _element(el.EA, el.EI, el.mass_per_length, el.length / per_member)
            c, s = math.cos(angle), math.sin(angle)
            R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])    # global -> local
            T = np.zeros((6, 6))
            T[:3, :3] = R
            T[3:, 3:] = R
            for _ in range(per_member):
                entries.append((nodes - 1, G, T.T @ k @ T, T.T @ m @ T))
                G = np.eye(3)
                nodes += 1
        elif isinstance(el, E.Angle):
            angle += math.radians(el.angle_deg)
        elif isinstance(el, E.PointMass):
            point.append((nodes - 1, G, np.diag([el.mass, el.mass, el.inertia])))
        elif isinstance(el, E.RigidBody):
            e = np.array([math.cos(angle), -math.sin(angle)])    # R^T of the local x axis
            ru, rw = el.cg * e
            Mb = el.mass * np.array([[1.0, 0.0, -rw], [0.0, 1.0, ru],
                                     [-rw, ru, ru * ru + rw * rw]])
            Mb[2, 2] += el.inertia_cg
            point.append((nodes - 1, G, Mb))
            lu, lw = el.length * e
            slave = np.array([[1.0, 0.0, -lw], [0.0, 1.0, lu], [0.0, 0.0, 1.0]])
            G = slave @ G
        else:
            raise TypeError(el)
    n = 3 * nodes
    K = np.zeros((n, n))
    M = np.zeros((n, n))
    for a, Ga, k, m in entries:
        # element DOFs = blockdiag(Ga, I) @ (master DOFs of node a, DOFs of node a + 1)
        Tm = np.eye(6)
        Tm[:3, :3] = Ga
        idx = list(range(3 * a, 3 * a + 6))
        K[np.ix_(idx, idx)] += Tm.T @ k @ Tm
        M[np.ix_(idx, idx)] += Tm.T @ m @ Tm
    for a, Ga, Mp in point:
        idx = list(range(3 * a, 3 * a + 3))
        M[np.ix_(idx, idx)] += Ga.T @ Mp @ Ga
    bc = {"clamped": (0, 1, 2), "pinned": (0, 1), "free": ()}
    if bc[chain.right] and not np.array_equal(G, np.eye(3)):
        raise NotImplementedError("a fixed right end after a rigid body")
    fixed = [i for i in bc[chain.left]]
    fixed += [3 * (nodes - 1) + i for i in bc[chain.right]]
    keep = [i for i in range(n) if i not in fixed]
    vals = sl.eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True)
    return np.sqrt(np.clip(vals, 0, None))
