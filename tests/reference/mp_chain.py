"""Independent high-precision reference for planar chains (tests only).

Written for the stress harness and deliberately different from flexdyn everywhere:

* the chain is described by plain tuples built by the harness itself
  (``("beam", L, EI, rhoA)``, ``("timo", L, EI, kGA, rhoA, rhoI)``, ``("mass", m, J)``,
  ``("rigid", m, Jcg, L, cg)``, ``("spring", k, krot)``, ``("hinge", k)``, ``("pin",)``,
  ``("support",)``, ``("joint", to, kp, Jm, n, ks)``, ``("parallel", [branch, ...])``),
  never from flexdyn's element classes or their methods;
* classical transfer matrices of the state ``[w, psi, M, V]`` in mpmath, with as many
  digits as the product of transfer matrices needs (its entries grow like
  ``exp(total phase)``), from the field equations: Krylov functions for Euler-Bernoulli
  members, ``expm`` of the field matrix for Timoshenko members;
* releases (pins, supports) by the "Z c" bookkeeping: the state is a linear function of
  unknown boundary values and jumps, each release adding one unknown and one condition;
  the frequency determinant is the determinant of the conditions -- entire in omega once
  the joints' rational impedances are cleared of denominators;
* a controlled joint (static proportional gain ``kp``, motor inertia ``Jm`` behind a gear
  of ratio ``n``, shaft stiffness ``ks``) written from its own mechanics: the motor angle
  ``phi`` obeys ``(kp - Jm omega^2) phi = ks (theta/n - phi)`` ... reflected, so the joint
  is a rotational spring of dynamic stiffness
  ``Z = n^2 Zm ks / (n^2 Zm + ks)`` with ``Zm = kp - Jm omega^2`` (``ks = inf``: ``n^2 Zm``);
* a parallel element in the same bookkeeping: the branches share the start displacement,
  the start force is split among them by new unknowns (two per extra branch), each branch
  carries its state by its own transfer matrices, and the ends give conditions (equal
  displacements) and the common state (the sum of the forces) -- so the determinant stays
  entire (no two-port, whose branch clamped-clamped poles would fake sign changes).

:func:`determinant` takes a real ``omega`` (undamped chains); :func:`determinant_s` a complex
``s`` (``omega^2 = -s^2``) for damped and controlled chains, with the items
``("beam_kv", L, EI, rhoA, eta)`` and ``("timo_kv", L, EI, kGA, rhoA, rhoI, eta)``
(Kelvin-Voigt: every modulus times ``1 + eta s``, written here from the constitutive law
``sigma = E (eps + eta eps_dot)``) and ``("pd_joint", to, kp, kd, Jm, n, ks)`` (a PD law
``kp + kd s`` on the motor angle, ``Zm = kp + kd s + Jm s^2``).
"""

from __future__ import annotations

import mpmath as mp

DPS = 40


def _eb(L, EI, rhoA, w2):
    EI, rhoA, L = mp.mpmathify(EI), mp.mpf(rhoA), mp.mpf(L)
    A = mp.matrix(4, 4)
    A[0, 1] = 1
    A[1, 2] = 1 / EI
    A[2, 3] = -1
    A[3, 0] = -rhoA * w2
    if w2 == 0:
        return mp.eye(4) + A * L + A * A * L**2 / 2 + A * A * A * L**3 / 6
    beta = (rhoA * w2 / EI) ** mp.mpf(0.25)
    x = beta * L
    C, c, S, s = mp.cosh(x), mp.cos(x), mp.sinh(x), mp.sin(x)
    A2 = A * A
    return ((C + c) / 2) * mp.eye(4) + ((S + s) / (2 * beta)) * A + \
        ((C - c) / (2 * beta**2)) * A2 + ((S - s) / (2 * beta**3)) * A2 * A


def _timo(L, EI, kGA, rhoA, rhoI, w2):
    A = mp.matrix(4, 4)
    A[0, 1] = 1
    A[0, 3] = 1 / mp.mpmathify(kGA)
    A[1, 2] = 1 / mp.mpmathify(EI)
    A[2, 1] = -mp.mpf(rhoI) * w2
    A[2, 3] = -1
    A[3, 0] = -mp.mpf(rhoA) * w2
    return mp.expm(A * mp.mpf(L))


def _point(Pww, Ppp):
    T = mp.eye(4)
    T[3, 0] = Pww
    T[2, 1] = Ppp
    return T


def _joint_Z(kp, Jm, n, ks, w2):
    Zm = mp.mpmathify(kp) - mp.mpf(Jm) * w2
    n2 = mp.mpf(n) ** 2
    if ks is None:
        return n2 * Zm, mp.mpf(1)
    ks = mp.mpf(ks)
    return n2 * Zm * ks, n2 * Zm + ks          # numerator, denominator


def _rigid(m, Jcg, L, cg, w2):
    m, Jcg, L, c = (mp.mpf(v) for v in (m, Jcg, L, cg))
    # forces at the right end from the left state: the body's inertia about its cg;
    # V+ = V- - m w2 (w + c psi), M+ = M- - Jcg w2 psi - c m w2 (w + c psi) ... moved to b
    T = mp.matrix(4, 4)
    T[0, 0], T[0, 1], T[1, 1] = 1, L, 1
    a = -m * w2            # translation inertia term (force per displacement of the cg)
    # force at the cg F = a (w + c psi); couple J = -Jcg w2 psi
    # V_b = V_a + F ; M_b = M_a + J + c F - L V_b  (moments about b; see module conventions)
    T[3, 0], T[3, 1], T[3, 3] = a, a * c, 1
    T[2, 0] = c * a - L * a
    T[2, 1] = -Jcg * w2 + c * a * c - L * a * c
    T[2, 2] = 1
    T[2, 3] = -L
    return T


def _transfer(item, w2):
    kind = item[0]
    if kind == "beam":
        return _eb(item[1], item[2], item[3], w2), None
    if kind == "timo":
        return _timo(item[1], item[2], item[3], item[4], item[5], w2), None
    if kind == "mass":
        return _point(-mp.mpf(item[1]) * w2, -mp.mpf(item[2]) * w2), None
    if kind == "spring":
        return _point(mp.mpf(item[1]), mp.mpf(item[2])), None
    if kind == "rigid":
        return _rigid(item[1], item[2], item[3], item[4], w2), None
    if kind == "hinge":
        T = mp.eye(4)
        T[1, 2] = 1 / mp.mpf(item[1])
        return T, None
    if kind == "joint":
        _, to, kp, Jm, n, ks = item
        num, den = _joint_Z(kp, Jm, n, ks, w2)
        if to == "ground":
            # M+ = M- + Z psi ; clear the denominator by the factor returned
            T = mp.eye(4)
            T[2, 1] = num / den
            return T, den
        T = mp.eye(4)
        T[1, 2] = den / num
        return T, num
    if kind == "parallel":
        return _parallel(item[1], w2), None
    raise ValueError(kind)


def _stiffness(T):
    """Two-port stiffness over [w_a, psi_a, w_b, psi_b] from T ([w, psi, M, V] order)."""
    P = [0, 1, 3, 2]                  # to [w, psi, V, M]
    Tp = mp.matrix(4, 4)
    for i in range(4):
        for j in range(4):
            Tp[i, j] = T[P[i], P[j]]
    Tuu, Tuf = Tp[0:2, 0:2], Tp[0:2, 2:4]
    Tfu, Tff = Tp[2:4, 0:2], Tp[2:4, 2:4]
    iT = mp.inverse(Tuf)
    D = mp.matrix(4, 4)
    blocks = ((iT * Tuu, -iT), (Tfu - Tff * iT * Tuu, Tff * iT))
    for a in range(2):
        for b in range(2):
            B = blocks[a][b]
            for i in range(2):
                for j in range(2):
                    D[2 * a + i, 2 * b + j] = B[i, j]
    return D


def _from_stiffness(D):
    Daa, Dab, Dba, Dbb = D[0:2, 0:2], D[0:2, 2:4], D[2:4, 0:2], D[2:4, 2:4]
    iDab = mp.inverse(Dab)
    Tuu = -iDab * Daa
    Tuf = -iDab
    Tfu = Dba + Dbb * Tuu
    Tff = Dbb * Tuf
    Tp = mp.matrix(4, 4)
    for i in range(2):
        for j in range(2):
            Tp[i, j], Tp[i, j + 2] = Tuu[i, j], Tuf[i, j]
            Tp[i + 2, j], Tp[i + 2, j + 2] = Tfu[i, j], Tff[i, j]
    P = [0, 1, 3, 2]
    T = mp.matrix(4, 4)
    for i in range(4):
        for j in range(4):
            T[P[i], P[j]] = Tp[i, j]
    return T


def _parallel(branches, w2):
    D = mp.matrix(4, 4)
    for b in branches:
        T = mp.eye(4)
        for item in b:
            t, _ = _transfer(item, w2)
            T = t * T
        D += _stiffness(T)
    return _from_stiffness(D)


_LEFT_FREE = {"clamped": (2, 3), "free": (0, 1), "pinned": (1, 3), "sliding": (0, 2)}
_ZERO = {"clamped": (0, 1), "free": (2, 3), "pinned": (0, 2), "sliding": (1, 3)}


def _widen(Z, extra):
    Zn = mp.matrix(4, Z.cols + extra)
    for i in range(4):
        for j in range(Z.cols):
            Zn[i, j] = Z[i, j]
    return Zn


def _parallel_z(Z, branches, w2, rows, factor):
    """Carry the state ``z = Z c`` through branches joined at both ends."""
    nb = len(branches)
    base = Z.cols
    Z = _widen(Z, 2 * (nb - 1))
    starts = []
    for b in range(nb):
        S = mp.matrix(4, Z.cols)
        for j in range(Z.cols):
            S[0, j], S[1, j] = Z[0, j], Z[1, j]
        if b == 0:
            for j in range(Z.cols):
                S[2, j], S[3, j] = Z[2, j], Z[3, j]
            for k in range(nb - 1):
                S[2, base + 2 * k] -= 1
                S[3, base + 2 * k + 1] -= 1
        else:
            S[2, base + 2 * (b - 1)] = 1
            S[3, base + 2 * (b - 1) + 1] = 1
        starts.append(S)
    ends = []
    for b, items in enumerate(branches):
        S = starts[b]
        for it in items:
            T, f = _transfer(it, w2)
            if f is not None:
                factor *= f
            S = T * S
        ends.append(S)
    for b in range(1, nb):
        for i in (0, 1):
            rows.append([ends[b][i, j] - ends[0][i, j] for j in range(Z.cols)])
    out = mp.matrix(4, Z.cols)
    for j in range(Z.cols):
        out[0, j], out[1, j] = ends[0][0, j], ends[0][1, j]
        out[2, j] = sum(e[2, j] for e in ends)
        out[3, j] = sum(e[3, j] for e in ends)
    return out, factor


def _phase(items, omega):
    ph = 0.0
    for it in items:
        if it[0] in ("beam", "timo"):
            L, EI, rhoA = it[1], abs(it[2]), (it[3] if it[0] == "beam" else it[4])
            ph += L * (rhoA * omega * omega / EI) ** 0.25
            if it[0] == "timo":
                ph += L * omega * (it[4] / abs(it[3])) ** 0.5
        elif it[0] == "parallel":
            ph += max(_phase(b, omega) for b in it[1])
    return ph


def _at_s(item, s):
    """A damped or PD item as the undamped item with complex moduli / gains at ``s``."""
    kind = item[0]
    if kind == "beam_kv":
        _, L, EI, rhoA, eta = item
        return ("beam", L, EI * (1 + eta * s), rhoA)
    if kind == "timo_kv":
        _, L, EI, kGA, rhoA, rhoI, eta = item
        return ("timo", L, EI * (1 + eta * s), kGA * (1 + eta * s), rhoA, rhoI)
    if kind == "pd_joint":
        _, to, kp, kd, Jm, n, ks = item
        return ("joint", to, kp + kd * s, Jm, n, ks)
    if kind == "parallel":
        return ("parallel", [[_at_s(it, s) for it in b] for b in item[1]])
    return item


def determinant_s(chain, s):
    """The determinant of :func:`determinant` at a complex ``s`` (``omega^2 = -s^2``)."""
    left, right, items = chain
    with mp.workdps(max(DPS, 40 + int(0.5 * _phase(items, abs(complex(s)))))):
        s = mp.mpmathify(s)
        return _determinant(left, right, [_at_s(it, s) for it in items], -s * s)


def determinant(chain, omega):
    """Frequency determinant (entire in omega) of ``chain = (left, right, items)``."""
    left, right, items = chain
    with mp.workdps(max(DPS, 40 + int(0.5 * _phase(items, float(omega))))):
        return _determinant(left, right, items, mp.mpf(omega) ** 2)


def _determinant(left, right, items, w2):
    """Determinant of the boundary conditions on the state carried through ``items``."""
    free = _LEFT_FREE[left]
    Z = mp.matrix(4, 2)
    Z[free[0], 0] = 1
    Z[free[1], 1] = 1
    rows = []
    factor = mp.mpf(1)
    for it in items:
        if it[0] == "parallel":
            Z, factor = _parallel_z(Z, it[1], w2, rows, factor)
            continue
        if it[0] in ("pin", "support"):
            rows.append([Z[2 if it[0] == "pin" else 0, j] for j in range(Z.cols)])
            Zn = mp.matrix(4, Z.cols + 1)
            for i in range(4):
                for j in range(Z.cols):
                    Zn[i, j] = Z[i, j]
            Zn[1 if it[0] == "pin" else 3, Z.cols] = 1
            Z = Zn
            continue
        T, f = _transfer(it, w2)
        if f is not None:
            factor *= f
        Z = T * Z
    for i in _ZERO[right]:
        rows.append([Z[i, j] for j in range(Z.cols)])
    n = Z.cols
    M = mp.matrix(n, n)
    for r, row in enumerate(rows):
        for j, v in enumerate(row):
            M[r, j] = v
    return mp.det(M) * factor


class ReferenceUndecided(ArithmeticError):
    """The determinant's sign did not settle with growing precision."""


def sign(chain, omega, *, extra=(0, 30, 90, 270)):
    """Sign of :func:`determinant`, trusted only when two working precisions (``extra``
    digits more than the phase needs, successively) give the same nonzero sign: releases
    across very short members cancel digits that the phase alone does not predict."""
    left, right, items = chain
    base = max(DPS, 40 + int(0.5 * _phase(items, float(omega))))
    prev = None
    for e in extra:
        with mp.workdps(base + e):
            s = int(mp.sign(_determinant(left, right, items, mp.mpf(omega) ** 2)))
        if s != 0 and s == prev:
            return s
        prev = s
    raise ReferenceUndecided(f"reference sign at omega = {omega!r} undecided up to "
                             f"{base + extra[-1]} digits")
