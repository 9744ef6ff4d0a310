"""Independent finite-element reference for Euler-Bernoulli chains (tests only).

Hermite cubic beam elements with consistent mass (frequency error O(h^4)); point
masses, ground springs, rigid bodies (master-slave constraint), hinges and pins
(separate slope DOFs coupled by a spring or not), supports and boundary conditions
(DOFs removed). Generalized eigenproblem by scipy.linalg.eigh, posed as
``M x = mu (K + sigma M) x`` (``lambda = 1/mu - sigma``, ``sigma > 0`` small so that
rigid-body modes do not make the left matrix singular): the low modes then come with a
relative accuracy of a few ulps, instead of ``u (omega_max / omega_1)^2`` for ``eigh(K, M)``
with rotation DOFs of tiny inertia (the FE round-off floor).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sl

from flexdyn.model import elements as E


def beam_matrices(EI, rhoA, L):
    k = EI / L**3 * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                              [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]])
    m = rhoA * L / 420 * np.array([[156, 22 * L, 54, -13 * L], [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                                   [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L**2, -22 * L, 4 * L**2]])
    return k, m


def frequencies(chain, *, per_member=20):
    """Natural frequencies (rad/s, ascending, rigid modes as ~0) of an EB chain."""
    K, M, N, _ = assemble(chain, per_member=per_member)
    Kn, Mn = N.T @ K @ N, N.T @ M @ N
    lam_max = np.max(np.abs(np.diag(Kn)) / np.maximum(np.abs(np.diag(Mn)), 1e-300))
    sigma = 1e-9 * lam_max
    mu = sl.eigh(Mn, Kn + sigma * Mn, eigvals_only=True)
    vals = np.sort(1.0 / mu[mu > 0] - sigma)
    return np.sqrt(np.clip(vals, 0, None))


def harmonic(chain, *, station_in, kind, station_out, quantity, omega, per_member=20):
    """Harmonic response (K - w^2 M) q = f at the stations (undamped), FE reference."""
    K, M, N, stations = assemble(chain, per_member=per_member)
    idx_in, T_in = stations[station_in]
    idx_out, T_out = stations[station_out]
    f = np.zeros(K.shape[0])
    load = np.array([1.0, 0.0]) if kind == "V" else np.array([0.0, 1.0])
    f[idx_in] += T_in.T @ load
    out = []
    for w in np.atleast_1d(omega):
        A = N.T @ (K - w**2 * M) @ N
        q = N @ np.linalg.solve(A, N.T @ f)
        u = T_out @ q[idx_out]
        out.append(u[0] if quantity == "w" else u[1])
    return np.array(out)


def assemble(chain, *, per_member=20):
    """Global K, M, constraint null-space basis N and per-station (dof indices, map)."""
    # DOF bookkeeping: each station has (w index, psi index) into a growing list;
    # a station's DOF may be a linear combination (rigid body): store maps u = T q.
    ndof = 0
    K_entries, M_entries = [], []

    def new():
        nonlocal ndof
        ndof += 1
        return ndof - 1

    # current station map: u = [w, psi] = T @ q[idx]
    idx = [new(), new()]
    T = np.eye(2)
    fixed = []
    bc = {"clamped": (0, 1), "pinned": (0,), "sliding": (1,), "free": ()}

    def constrain_station(comp):
        fixed.append((list(idx), T[comp].copy()))

    for comp in bc[chain.left]:
        constrain_station(comp)
    stations = [(list(idx), T.copy())]

    def add(block_idx, Tmap, k, m):
        K_entries.append((block_idx, Tmap, k))
        M_entries.append((block_idx, Tmap, m))

    for el in chain.elements:
        if isinstance(el, E.Beam):
            n = per_member
            h = el.length / n
            k, m = beam_matrices(el.EI, el.mass_per_length, h)
            for _ in range(n):
                nidx = [new(), new()]
                Tmap = np.zeros((4, len(idx) + 2))
                Tmap[0:2, 0:len(idx)] = T
                Tmap[2:4, len(idx):] = np.eye(2)
                add(idx + nidx, Tmap, k, m)
                idx, T = nidx, np.eye(2)
        elif isinstance(el, E.PointMass):
            add(list(idx), T, np.zeros((2, 2)), np.diag([el.mass, el.inertia]))
        elif isinstance(el, E.GroundSpring):
            add(list(idx), T, np.diag([el.k, el.k_rot]), np.zeros((2, 2)))
        elif isinstance(el, E.RigidBody):
            c = el.cg
            Mrb = np.array([[el.mass, el.mass * c], [el.mass * c, el.mass * c * c + el.inertia_cg]])
            add(list(idx), T, np.zeros((2, 2)), Mrb)
            T = np.array([[1.0, el.length], [0.0, 1.0]]) @ T
        elif isinstance(el, (E.Hinge, E.Pin)):
            npsi = new()
            old_idx, oldT = list(idx), T
            idx = old_idx + [npsi]
            T = np.zeros((2, len(idx)))
            T[0, :-1] = oldT[0]
            T[1, -1] = 1.0
            if isinstance(el, E.Hinge):
                g = np.zeros(len(idx))
                g[:-1] = -oldT[1]
                g[-1] = 1.0
                K_entries.append((idx, np.eye(len(idx)), el.k_rot * np.outer(g, g)))
        elif isinstance(el, E.Support):
            constrain_station(0)
        else:
            raise TypeError(el)
        stations.append((list(idx), T.copy()))
    for comp in bc[chain.right]:
        constrain_station(comp)
    K = np.zeros((ndof, ndof))
    M = np.zeros((ndof, ndof))
    for blk, Tm, k in K_entries:
        Kb = Tm.T @ k @ Tm
        K[np.ix_(blk, blk)] += Kb
    for blk, Tm, m in M_entries:
        Mb = Tm.T @ m @ Tm
        M[np.ix_(blk, blk)] += Mb
    # constraints c . q = 0 -> null-space basis
    C = np.zeros((len(fixed), ndof))
    for r, (blk, row) in enumerate(fixed):
        C[r, blk] = row
    N = sl.null_space(C) if len(fixed) else np.eye(ndof)
    return K, M, N, stations
