"""Numba implementation of the count kernel's sweep (see :mod:`flexdyn.tmm.kernel`).

One frequency at a time, real arithmetic (undamped path). Every function mirrors a
numpy function of :mod:`flexdyn.tmm` (named in its docstring); the bound rules are those
of :mod:`flexdyn.tmm.bounds`. The members' matrices and the small linear algebra are in
:mod:`flexdyn.tmm._kernel_members`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from flexdyn.tmm._kernel_members import (F_BEND, SAFETY, U, abs_into, gamma, group_transfer,
                                         inertia, inertia_small, inv, inv_into,
                                         member_matrices, mm_into, slogdet)

NQ = 8
MAXSTEPS = 4096
POINT, POINTZ, MAP, RELEASE, CONSTRAIN, MEMBER, GROUP = 0, 1, 2, 3, 4, 5, 6


# ------------------------------------------------------------------------ the sweep
@njit(cache=True)
def _mm(A, B):
    """``A @ B`` by loops: on the kernel's small matrices (at most 8 x 8) much faster
    than a BLAS call (the bounds' ``gamma`` factors hold for any summation order)."""
    return mm_into(A, B, np.empty((A.shape[0], B.shape[1])))


@njit(cache=True)
def sweep(codes, ioff, foff, ip, fp, stop, rows, d, w, bound, Ah, Bh, Eh, dims):
    """One sweep over operations ``0..stop-1`` from a boundary given by constraint
    ``rows`` -- :func:`flexdyn.tmm.program.sweep_to` with :class:`SweepState`.

    Returns ``(K, G, count, certain, ratio, logdet, sign, pole_log, pole_sign, ns)``; the
    error history is written to ``Ah, Bh, Eh, dims`` (``ns`` steps)."""
    # initial G: null space of the boundary rows
    if rows.shape[0] == 0:
        G = np.eye(d)
    else:
        u, sv, vt = np.linalg.svd(rows)
        rank = 0
        for v in sv:
            if v > 1e-12:
                rank += 1
        G = np.ascontiguousarray(vt[rank:].T)
    nq = G.shape[1]
    K = np.zeros((nq, nq))
    count = 0
    certain = True
    ratio = 0.0
    logdet = 0.0
    sign = 1.0
    plog = 0.0
    psign = 1.0
    # error history: step 0 is the fresh error of the start
    ns = 1
    dims[0, 0] = -1
    dims[0, 1] = nq
    dims[0, 3] = 1          # marks (refreshes): count in dims[0, 3], see _push
    Eh[0, :, :] = 0.0
    fwd = np.zeros((nq, nq))
    since = 0
    # scratch of the groups' products (no allocation per member)
    W = np.empty((32, NQ, NQ))      # workspace of the Riccati steps (see _riccati)
    Mx = np.zeros((2 * d, 2 * d))
    Ex = np.zeros((2 * d, 2 * d))
    tmp = np.zeros((2 * d, 2 * d))
    tmpE = np.zeros((2 * d, 2 * d))
    B4 = np.zeros((4, 4))
    E4 = np.zeros((4, 4))
    M4 = np.zeros((4, 4))
    R4 = np.zeros((4, 4))
    for k in range(stop):
        code = codes[k]
        io = ioff[k]
        fo = foff[k]
        if code == POINT:
            P = np.empty((d, d))
            for i in range(d):
                for j in range(d):
                    P[i, j] = fp[fo + i * d + j] - w * w * fp[fo + d * d + i * d + j]
            K = K + G.T @ P @ G
            if bound:
                e = np.abs(G).T @ (4.0 * U * np.abs(P)) @ np.abs(G) + gamma(d + 1) * np.abs(K)
                m = K.shape[0]
                Eh[ns - 1, :m, :m] += e
                _mark_add(e, Eh, dims, ns)
                fwd = fwd + e
        elif code == POINTZ or code == RELEASE:
            dof = ip[io]
            nn = ip[io + 1]
            nd = ip[io + 2]
            s2 = -w * w
            num = 0.0
            den = 0.0
            mnum = 0.0
            mden = 0.0
            for i in range(nn):
                num = num * s2 + fp[fo + i]
                mnum = mnum * abs(s2) + abs(fp[fo + i])
            for i in range(nd):
                den = den * s2 + fp[fo + nn + i]
                mden = mden * abs(s2) + abs(fp[fo + nn + i])
            Z = num / den
            # the joint's poles leave the characteristic function through D_Z
            plog -= math.log(abs(den)) if den != 0.0 else -np.inf
            psign *= 1.0 if den > 0 else -1.0
            ez = 0.0
            if bound and num != 0.0:
                ez = abs(Z) * SAFETY * (2.0 * (nn + nd) + 4.0) * U * (mnum / abs(num) +
                                                                       mden / abs(den))
            if code == POINTZ:
                P = np.zeros((d, d))
                P[dof, dof] = Z
                K = K + G.T @ P @ G
                if bound:
                    EP = np.zeros((d, d))
                    EP[dof, dof] = ez
                    e = np.abs(G).T @ EP @ np.abs(G) + gamma(d + 1) * np.abs(K)
                    m = K.shape[0]
                    Eh[ns - 1, :m, :m] += e
                    _mark_add(e, Eh, dims, ns)
                    fwd = fwd + e
            else:
                # make the state full if it can be
                K, G, ns, fwd, since = _try_full(K, G, d, bound, Ah, Bh, Eh, dims, ns, fwd,
                                                since)
                if G.shape[1] == d and _is_eye(G):
                    res = _release_full(K, dof, Z, ez, d, bound, Ah, Bh, Eh, dims, ns, fwd,
                                        since)
                    K, ns, fwd, since, c_, ok_, r_, l_, s_ = res
                    count += c_
                    certain = certain and ok_
                    ratio = max(ratio, r_)
                    logdet += l_
                    sign *= s_
                else:
                    res2 = _release_aug(K, G, dof, Z, ez, d, bound, Ah, Bh, Eh, dims, ns,
                                        fwd, since)
                    K, G, ns, fwd, since, c_, ok_, r_, l_, s_ = res2
                    count += c_
                    certain = certain and ok_
                    ratio = max(ratio, r_)
                    logdet += l_
                    sign *= s_
        elif code == MAP:
            R = np.empty((d, d))
            for i in range(d):
                for j in range(d):
                    R[i, j] = fp[fo + i * d + j]
            G = R @ G
        elif code == CONSTRAIN:
            nr = ip[io]
            for r in range(nr):
                c = np.empty(d)
                for j in range(d):
                    c[j] = fp[fo + r * d + j]
                row = c @ G
                nrm = 0.0
                for v in row:
                    nrm += v * v
                if math.sqrt(nrm) <= 1e-12:
                    continue
                u2, sv2, vt2 = np.linalg.svd(row.reshape(1, row.shape[0]))
                T = np.ascontiguousarray(vt2[1:].T)
                K, G, ns, fwd, since = _congruence(K, G, T, bound, Ah, Bh, Eh, dims, ns,
                                                   fwd, since)
        elif code == MEMBER:
            D, ED, J0, okj, ldt, sdt = member_matrices(ip, fp, io + 1, fo, d, w, bound,
                                                       False)
            count += J0
            certain = certain and okj
            plog += -ldt
            psign *= sdt * (-1.0) ** d
            st = _start(K, G, d, logdet)
            if st > 0 and _member_phase(ip, fp, io + 1, fo, w) <= 1.5:
                # :meth:`Uniform.apply`: from a free or partly constrained end a member of
                # phase <= 1.5 enters by its transfer matrix (no cancellation of its
                # stiffness form against the motion the end allows); the pole factor and
                # J0 are the stiffness form's
                T, ET, _j, _o, _l, _s = member_matrices(ip, fp, io + 1, fo, d, w, bound, True)
                if st == 1:
                    res6 = _riccati(K, T, ET, d, bound, Ah, Bh, Eh, dims, ns, fwd, since, W)
                    K, ns, fwd, since, c_, ok_, r_, l_, s_, pl_, ps_ = res6
                else:
                    res7 = _transfer_start(G, T, ET, D[:d, :d].copy(), ED[:d, :d].copy(), d,
                                           bound, Ah, Bh, Eh, dims)
                    K, G, ns, fwd, since, c_, ok_, r_, l_, s_ = res7
            else:
                res3 = _member(K, G, D, ED, d, bound, Ah, Bh, Eh, dims, ns, fwd, since)
                K, G, ns, fwd, since, c_, ok_, r_, l_, s_ = res3
            count += c_
            certain = certain and ok_
            ratio = max(ratio, r_)
            logdet += l_
            sign *= s_
        elif code == GROUP:
            T, ET = group_transfer(ip, fp, io, fo, d, w, bound, Mx, Ex, B4, E4, M4, R4,
                                   tmp, tmpE)
            if _start(K, G, d, logdet) == 2:
                # :meth:`Group.apply`: the first group from a pinned or sliding end
                Daa, EDaa = _daa(T, ET, d, bound, W)
                res8 = _transfer_start(G, T, ET, Daa, EDaa, d, bound, Ah, Bh, Eh, dims)
                K, G, ns, fwd, since, c_, ok_, r_, l_, s_ = res8
                s_t, l_t = slogdet(T[:d, d:])
                pl_, ps_ = -l_t, s_t * (-1.0) ** d
            else:
                K, G, ns, fwd, since = _try_full(K, G, d, bound, Ah, Bh, Eh, dims, ns, fwd,
                                                since)
                if G.shape[1] == d and _is_eye(G):
                    res4 = _riccati(K, T, ET, d, bound, Ah, Bh, Eh, dims, ns, fwd, since, W)
                    K, ns, fwd, since, c_, ok_, r_, l_, s_, pl_, ps_ = res4
                else:
                    D, ED = _stiffness_from_transfer(T, ET, d, bound)
                    s_t, l_t = slogdet(T[:d, d:])
                    pl_ = -l_t
                    ps_ = s_t * (-1.0) ** d
                    res5 = _member(K, G, D, ED, d, bound, Ah, Bh, Eh, dims, ns, fwd, since)
                    K, G, ns, fwd, since, c_, ok_, r_, l_, s_ = res5
            count += c_
            certain = certain and ok_
            ratio = max(ratio, r_)
            logdet += l_
            sign *= s_
            plog += pl_
            psign *= ps_
    return K, G, count, certain, ratio, logdet, sign, plog, psign, ns, fwd


@njit(cache=True)
def _start(K, G, d, logdet):
    """1 at a free start, 2 at a partly constrained one, else 0 --
    :meth:`SweepState.at_free_start` / :meth:`~SweepState.at_boundary_start`: nothing swept
    yet (zero stiffness, no pivot)."""
    if logdet != 0.0:
        return 0
    for v in K.ravel():
        if v != 0.0:
            return 0
    nq = G.shape[1]
    if nq == d and G.shape[0] == d and _is_eye(G):
        return 1
    if 0 < nq < d:
        return 2
    return 0


@njit(cache=True)
def _member_phase(ip, fp, io, fo, w):
    """:meth:`Uniform.phase` of a member encoded at ``(io, fo)`` (Euler-Bernoulli and rod
    fields: the kernel's members) at ``|s|^2 = w^2`` -- the fields' ``phase_of``."""
    nf = ip[io]
    L = fp[fo]
    s2 = w * w
    lam = 0.0
    for k in range(nf):
        base = fo + 1 + 5 * k
        p1, p2 = fp[base + 1], fp[base + 2]
        if ip[io + 1 + 4 * k] == F_BEND:
            lam = max(lam, L * (abs(p2) * s2 / abs(p1)) ** 0.25)
        else:
            lam = max(lam, L * math.sqrt(abs(p2) * s2 / abs(p1)))
    return lam


@njit(cache=True)
def _daa(T, ET, d, bound, W):
    """``D_aa = T_uf^-1 T_uu`` of a transfer matrix and its bound (zero without ``bound``)
    -- :func:`flexdyn.tmm.uniform.daa_from_uf` -- in the workspace ``W`` (slots 0, 1, 3-11;
    ``D_aa`` in slot 1, its bound in slot 3)."""
    Tuu = T[:d, :d]
    Tuf = T[:d, d:]
    X = inv_into(Tuf, W[0, :d, :d])
    Daa = mm_into(X, Tuu, W[1, :d, :d])
    EDaa = W[3, :d, :d]
    for i in range(d):
        for j in range(d):
            EDaa[i, j] = 0.0
    if bound:
        g4d = gamma(4 * d)
        F = W[4, :d, :d]
        for i in range(d):
            for j in range(d):
                F[i, j] = ET[i, d + j] + g4d * abs(Tuf[i, j])
        aX = abs_into(X, W[5, :d, :d])
        t2 = mm_into(mm_into(aX, F, W[6, :d, :d]), abs_into(Daa, W[7, :d, :d]),
                     W[8, :d, :d])
        t3 = mm_into(aX, ET[:d, :d], W[9, :d, :d])
        t4 = mm_into(aX, abs_into(Tuu, W[10, :d, :d]), W[11, :d, :d])
        g1 = gamma(d + 1)
        for i in range(d):
            for j in range(d):
                EDaa[i, j] = 2.0 * (t2[i, j] + t3[i, j] + g1 * t4[i, j])
    return Daa, EDaa


@njit(cache=True)
def _transfer_start(G, T, ET, Daa, EDaa, d, bound, Ah, Bh, Eh, dims):
    """:meth:`SweepState.member_transfer_start`: the first member or group from a partly
    constrained end (``u_a = G q``, reactions ``f_a = N r``), ``K = (T_f B)(T_u B)^-1``
    with ``B = diag(G, N)``; the pivot ``G^T D_aa G`` enters the count and ``log|det|``.
    The error history starts afresh (the state before was exactly zero)."""
    nq = G.shape[1]
    u, sv, vt = np.linalg.svd(np.ascontiguousarray(G.T))
    rank = 0
    for v in sv:
        if v > 1e-12 * max(1.0, sv[0]):
            rank += 1
    N = np.ascontiguousarray(vt[rank:].T)
    B = np.zeros((2 * d, d))
    B[:d, :nq] = G
    B[d:, nq:] = N
    TB = _mm(T, B)
    Mm = TB[:d].copy()
    Nn = TB[d:].copy()
    P = _mm(_mm(np.ascontiguousarray(G.T), Daa), G)
    aG = np.abs(G)
    aGT = np.ascontiguousarray(aG.T)
    local = np.zeros((nq, nq))
    if bound:
        local = _mm(_mm(aGT, EDaa), aG) + gamma(2 * d) * _mm(_mm(aGT, np.abs(Daa)), aG)
    zero = np.zeros((nq, nq))
    fwd0 = np.zeros((nq, nq))
    neg, ok, r, la, s = _pivot_account(P, zero, zero, local, bound, Ah, Bh, Eh, dims, 1, fwd0)
    Mi = inv(Mm)
    Kn = _mm(Nn, Mi)
    fresh = np.zeros((d, d))
    if bound:
        aKn, aMi, aB = np.abs(Kn), np.abs(Mi), np.abs(B)
        EB = _mm(ET, aB) + gamma(2 * d) * _mm(np.abs(T), aB)
        fresh = _mm(EB[d:] + _mm(aKn, EB[:d]) +
                    gamma(2 * d + 2) * (np.abs(Nn) + _mm(aKn, np.abs(Mm))), aMi) + \
            gamma(2 * d + 2) * aKn
        fresh = np.maximum(fresh, fresh.T)
    Kn = 0.5 * (Kn + Kn.T)
    dims[0, 0] = -1
    dims[0, 1] = d
    dims[0, 3] = 1
    Eh[0, :, :] = 0.0
    Eh[0, :d, :d] = fresh
    return Kn, np.eye(d), 1, fresh.copy(), 0, neg, ok, r, la, s


@njit(cache=True)
def _is_eye(G):
    n, m = G.shape
    if n != m:
        return False
    for i in range(n):
        for j in range(m):
            if G[i, j] != (1.0 if i == j else 0.0):
                return False
    return True


@njit(cache=True)
def _push(A, B, e, Ah, Bh, Eh, dims, ns, fwd, since):
    """Record a step ``K -> A K B`` with fresh error ``e`` (:class:`_Errors.step`)."""
    r, c = A.shape[0], A.shape[1]
    Ah[ns, :r, :c] = A
    Bh[ns, :c, :r] = B
    Eh[ns, :, :] = 0.0
    Eh[ns, :r, :r] = e
    dims[ns, 0] = r
    dims[ns, 1] = c
    ns += 1
    fwd = _mm(_mm(np.abs(A), fwd), np.abs(B)) + e
    since += 1
    if since >= 16:
        # :meth:`_Errors.refresh`: back to mark nm - lowbit(nm) (a Fenwick tree). Marks:
        # count dims[0, 3]; mark k at step dims[k, 2], its bound in Eh[MAXSTEPS + k]
        nm = dims[0, 3]
        ex = _window(np.eye(r), np.eye(r), Ah, Bh, Eh, dims, ns, nm - (nm & -nm))
        for i in range(r):
            for j in range(r):
                fwd[i, j] = min(fwd[i, j], ex[i, j])
        since = 0
        if nm < MAXSTEPS:
            dims[nm, 2] = ns - 1
            Eh[MAXSTEPS + nm, :, :] = 0.0
            Eh[MAXSTEPS + nm, :r, :r] = fwd
            dims[0, 3] = nm + 1
    return ns, fwd, since


@njit(cache=True)
def _mark_add(e, Eh, dims, ns):
    """A local error added to the last step also belongs to a mark made at it."""
    k = dims[0, 3] - 1
    if k > 0 and dims[k, 2] == ns - 1:
        m = e.shape[0]
        Eh[MAXSTEPS + k, :m, :m] += e


@njit(cache=True)
def _window(C, D, Ah, Bh, Eh, dims, ns, k):
    """Bound of ``C dK D`` by the backward pass to mark ``k`` (its bound carried through
    the exact product since; mark 0: the whole pass) -- :meth:`_Errors.exact`."""
    if k <= 0:
        return exact(C, D, Ah, Bh, Eh, dims, ns)
    stop = dims[k, 2]
    Lm = C.copy()
    Rm = D.copy()
    out = np.zeros((C.shape[0], D.shape[1]))
    for j in range(ns - 1, stop, -1):
        m = Lm.shape[1]
        out += _mm(_mm(np.abs(Lm), Eh[j, :m, :m]), np.abs(Rm))
        r, c = dims[j, 0], dims[j, 1]
        Lm = _mm(Lm, Ah[j, :r, :c])
        Rm = _mm(Bh[j, :c, :r], Rm)
    m = Lm.shape[1]
    return out + _mm(_mm(np.abs(Lm), Eh[MAXSTEPS + k, :m, :m]), np.abs(Rm))


@njit(cache=True)
def exact(C, D, Ah, Bh, Eh, dims, ns):
    """Backward pass: bound of ``C dK D`` -- :meth:`_Errors.exact`."""
    Lm = C.copy()
    Rm = D.copy()
    out = np.zeros((C.shape[0], D.shape[1]))
    for k in range(ns - 1, -1, -1):
        m = Lm.shape[1]
        e = Eh[k, :m, :m]
        out += _mm(_mm(np.abs(Lm), e), np.abs(Rm))
        if dims[k, 0] < 0:
            break
        r, c = dims[k, 0], dims[k, 1]
        Lm = _mm(Lm, Ah[k, :r, :c])
        Rm = _mm(Bh[k, :c, :r], Rm)
    return out


@njit(cache=True)
def _congruence(K, G, T, bound, Ah, Bh, Eh, dims, ns, fwd, since):
    if bound:
        aT = np.abs(T)
        e = gamma(T.shape[0] + 1) * (aT.T @ np.abs(K) @ aT)
        ns, fwd, since = _push(np.ascontiguousarray(T.T), T, e, Ah, Bh, Eh, dims, ns, fwd,
                               since)
    K = T.T @ K @ T
    G = G @ T
    return K, G, ns, fwd, since


@njit(cache=True)
def _try_full(K, G, d, bound, Ah, Bh, Eh, dims, ns, fwd, since):
    if G.shape[1] != d or _is_eye(G):
        return K, G, ns, fwd, since
    s, la = slogdet(G)
    if s == 0.0 or la < math.log(1e-12):
        return K, G, ns, fwd, since
    Gi = inv(G)
    K, G, ns, fwd, since = _congruence(K, G, Gi, bound, Ah, Bh, Eh, dims, ns, fwd, since)
    return K, np.eye(d), ns, fwd, since


@njit(cache=True)
def _pivot_account(P, Ap, Bp, local, bound, Ah, Bh, Eh, dims, ns, fwd):
    """(count, certain, ratio, logdet, sign) of a pivot -- ``_account_screened``."""
    s, la = slogdet(P)
    if not bound:
        m = P.shape[0]
        if m == 1:
            neg = 1 if P[0, 0] < 0 else 0
        elif m == 2:
            det = P[0, 0] * P[1, 1] - P[0, 1] * P[1, 0]
            tr = P[0, 0] + P[1, 1]
            neg = 1 if det < 0 else (2 if tr < 0 else 0)
        else:
            lam = np.linalg.eigvalsh(0.5 * (P + P.T))
            neg = 0
            for v in lam:
                if v < 0:
                    neg += 1
        return neg, True, 0.0, la, s
    EP = _mm(_mm(np.abs(Ap), fwd), np.abs(Bp)) + local
    neg, ok, r = inertia(P, EP)
    if not ok and dims[0, 3] > 1:      # the pass to the last mark, then the whole one
        EP = np.minimum(EP, _window(Ap, Bp, Ah, Bh, Eh, dims, ns, dims[0, 3] - 1) + local)
        neg, ok, r = inertia(P, EP)
    if not ok:
        EP = np.minimum(EP, exact(Ap, Bp, Ah, Bh, Eh, dims, ns) + local)
        neg, ok, r = inertia(P, EP)
    return neg, ok, r, la, s


@njit(cache=True)
def _schur(F, Ferr, emb, elim, keep, bound, Ah, Bh, Eh, dims, ns, fwd, since):
    """Eliminate ``elim`` of ``F`` -- :meth:`SweepState._schur_step` (and ``bschur``)."""
    ne, nk = elim.shape[0], keep.shape[0]
    N = F.shape[0]
    P = np.empty((ne, ne))
    C = np.empty((ne, nk))
    R = np.empty((nk, nk))
    for a in range(ne):
        for b in range(ne):
            P[a, b] = F[elim[a], elim[b]]
        for b in range(nk):
            C[a, b] = F[elim[a], keep[b]]
    for a in range(nk):
        for b in range(nk):
            R[a, b] = F[keep[a], keep[b]]
    if ne == 0:
        if bound:
            A = np.zeros((nk, emb.shape[1]))
            for a in range(nk):
                A[a] = emb[keep[a]]
            e = np.empty((nk, nk))
            for a in range(nk):
                for b in range(nk):
                    e[a, b] = Ferr[keep[a], keep[b]]
            ns, fwd, since = _push(A, np.ascontiguousarray(A.T), e, Ah, Bh, Eh, dims, ns,
                                   fwd, since)
        return R, ns, fwd, since, 0, True, 0.0, 0.0, 1.0
    Ap = np.zeros((ne, emb.shape[1]))
    for a in range(ne):
        Ap[a] = emb[elim[a]]
    local = np.empty((ne, ne))
    if bound:
        for a in range(ne):
            for b in range(ne):
                local[a, b] = Ferr[elim[a], elim[b]] + gamma(2) * abs(P[a, b])
    neg, ok, r, la, s = _pivot_account(P, Ap, np.ascontiguousarray(Ap.T), local, bound, Ah,
                                       Bh, Eh, dims, ns, fwd)
    X = inv(P)
    W = X @ C
    Y = C.T @ W
    S = R - Y
    if bound:
        EP = local
        EC = np.empty((ne, nk))
        ER = np.empty((nk, nk))
        for a in range(ne):
            for b in range(nk):
                EC[a, b] = Ferr[elim[a], keep[b]]
        for a in range(nk):
            for b in range(nk):
                ER[a, b] = Ferr[keep[a], keep[b]]
        aW, aX, aC = np.abs(W), np.abs(X), np.abs(C)
        Fm = EP + gamma(4 * ne) * np.abs(P)
        rho = 0.0
        XF = aX @ Fm
        for a in range(ne):
            rs = 0.0
            for b in range(ne):
                rs += XF[a, b]
            rho = max(rho, rs)
        if rho < 1.0:
            inv1 = 1.0 / (1.0 - rho)
            ES = ER + EC.T @ aW + aW.T @ EC + (aW.T @ Fm @ aW + EC.T @ aX @ EC) * inv1 + \
                gamma(2 * ne + 2) * (aC.T @ aX @ aC + np.abs(R) + np.abs(Y))
        else:
            ES = np.full((nk, nk), np.inf)
        ES = np.maximum(ES, ES.T)
        J = np.zeros((N, nk))
        for a in range(nk):
            J[keep[a], a] = 1.0
        for a in range(ne):
            for b in range(nk):
                J[elim[a], b] = -W[a, b]
        A = J.T @ emb
        ns, fwd, since = _push(A, np.ascontiguousarray(A.T), ES, Ah, Bh, Eh, dims, ns, fwd,
                               since)
    return S, ns, fwd, since, neg, ok, r, la, s


@njit(cache=True)
def _member(K, G, D, ED, d, bound, Ah, Bh, Eh, dims, ns, fwd, since):
    """:meth:`SweepState.member` (no kept coordinates)."""
    nq = G.shape[1]
    if nq == 0:
        K = D[d:, d:].copy()
        ns = 1
        dims[0, 0] = -1
        dims[0, 1] = d
        dims[0, 3] = 1
        Eh[0, :, :] = 0.0
        if bound:
            Eh[0, :d, :d] = ED[d:, d:]
        fwd = np.zeros((d, d))
        if bound:
            fwd = ED[d:, d:].copy()
        return K, np.eye(d), ns, fwd, 0, 0, True, 0.0, 0.0, 1.0
    Daa = D[:d, :d]
    Dab = D[:d, d:]
    Dbb = D[d:, d:]
    N = nq + d
    F = np.zeros((N, N))
    F[:nq, :nq] = K + G.T @ Daa @ G
    F[:nq, nq:] = G.T @ Dab
    F[nq:, :nq] = F[:nq, nq:].T
    F[nq:, nq:] = Dbb
    Ferr = np.zeros((N, N))
    if bound:
        aG = np.abs(G)
        Ferr[:nq, :nq] = aG.T @ ED[:d, :d] @ aG + gamma(d + 1) * np.abs(F[:nq, :nq])
        Ferr[:nq, nq:] = aG.T @ ED[:d, d:] + gamma(d) * np.abs(F[:nq, nq:])
        Ferr[nq:, :nq] = Ferr[:nq, nq:].T
        Ferr[nq:, nq:] = ED[d:, d:]
    emb = np.zeros((N, nq))
    for i in range(nq):
        emb[i, i] = 1.0
    elim = np.arange(nq)
    keep = np.arange(nq, N)
    S, ns, fwd, since, neg, ok, r, la, s = _schur(F, Ferr, emb, elim, keep, bound, Ah, Bh,
                                                  Eh, dims, ns, fwd, since)
    return S, np.eye(d), ns, fwd, since, neg, ok, r, la, s


@njit(cache=True)
def _stiffness_from_transfer(T, ET, d, bound):
    """:func:`flexdyn.tmm.uniform.stiffness_from_uf` (its bound in the product form)."""
    Tuu = T[:d, :d].copy()
    Tuf = T[:d, d:].copy()
    Tfu = T[d:, :d].copy()
    Tff = T[d:, d:].copy()
    X = inv(Tuf)
    Daa = X @ Tuu
    Dbb = Tff @ X
    D = np.empty((2 * d, 2 * d))
    D[:d, :d] = Daa
    D[:d, d:] = -X
    D[d:, :d] = Tfu - Dbb @ Tuu
    D[d:, d:] = Dbb
    ED = np.zeros((2 * d, 2 * d))
    if bound:
        Euu, Euf, Efu, Eff = ET[:d, :d], ET[:d, d:], ET[d:, :d], ET[d:, d:]
        aX = np.abs(X)
        F = Euf + gamma(4 * d) * np.abs(Tuf)
        EX = aX @ F @ aX
        ED[:d, :d] = aX @ F @ np.abs(Daa) + aX @ Euu + gamma(d + 1) * aX @ np.abs(Tuu)
        ED[:d, d:] = EX
        ED[d:, d:] = np.abs(Dbb) @ F @ aX + Eff @ aX + gamma(d + 1) * np.abs(Tff) @ aX
        ED[d:, :d] = Efu + np.abs(Dbb) @ F @ np.abs(Daa) + Eff @ np.abs(Daa) + \
            np.abs(Dbb) @ Euu + gamma(2 * d + 2) * (np.abs(Tfu) + np.abs(Tff) @ aX @ np.abs(Tuu))
        ED = 2.0 * ED     # the first-order terms' neglected products (rho < 1/2 here)
    return D, ED


@njit(cache=True)
def _riccati(K, T, ET, d, bound, Ah, Bh, Eh, dims, ns, fwd, since, W):
    """:meth:`SweepState.member_transfer`; every intermediate in the workspace ``W``
    (``n x NQ x NQ``, no allocation but the new ``K``, the new bound and, rarely, a
    pivot's exact pass), the same arithmetic as the allocating form it replaced (the
    results bit-identical)."""
    Tuu = T[:d, :d]
    Tuf = T[:d, d:]
    Tfu = T[d:, :d]
    Tff = T[d:, d:]
    Daa, local = _daa(T, ET, d, bound, W)       # the pivot's local bound: EDaa + g |P|
    P = W[2, :d, :d]
    g2 = gamma(2)
    for i in range(d):
        for j in range(d):
            P[i, j] = K[i, j] + Daa[i, j]
            if bound:
                local[i, j] = local[i, j] + g2 * abs(P[i, j])
    g22 = gamma(2 * d + 2)
    neg, ok, r, la, s = _pivot_account_eye(P, local, bound, Ah, Bh, Eh, dims, ns, fwd, W)
    t = mm_into(Tuf, K, W[12, :d, :d])
    M = W[13, :d, :d]
    for i in range(d):
        for j in range(d):
            M[i, j] = Tuu[i, j] + t[i, j]
    t = mm_into(Tff, K, W[12, :d, :d])
    N = W[14, :d, :d]
    for i in range(d):
        for j in range(d):
            N[i, j] = Tfu[i, j] + t[i, j]
    Mi = inv_into(M, W[15, :d, :d])
    Kn = mm_into(N, Mi, W[16, :d, :d])
    if bound:
        aK = abs_into(K, W[17, :d, :d])
        aKn = abs_into(Kn, W[18, :d, :d])
        aMi = abs_into(Mi, W[19, :d, :d])
        # rnd = g (|Tfu| + |Tff| aK + aKn (|Tuu| + |Tuf| aK))
        u1 = mm_into(abs_into(Tuf, W[20, :d, :d]), aK, W[21, :d, :d])
        u2 = W[22, :d, :d]
        for i in range(d):
            for j in range(d):
                u2[i, j] = abs(Tuu[i, j]) + u1[i, j]
        u3 = mm_into(aKn, u2, W[23, :d, :d])
        u4 = mm_into(abs_into(Tff, W[20, :d, :d]), aK, W[21, :d, :d])
        rnd = W[24, :d, :d]
        for i in range(d):
            for j in range(d):
                rnd[i, j] = g22 * (abs(Tfu[i, j]) + u4[i, j] + u3[i, j])
        # fresh = (Efu + Eff aK + aKn (Euu + Euf aK) + rnd) aMi + g aKn
        v1 = mm_into(ET[:d, d:], aK, W[20, :d, :d])
        v2 = W[21, :d, :d]
        for i in range(d):
            for j in range(d):
                v2[i, j] = ET[i, j] + v1[i, j]
        v3 = mm_into(aKn, v2, W[22, :d, :d])
        v4 = mm_into(ET[d:, d:], aK, W[23, :d, :d])
        v5 = W[25, :d, :d]
        for i in range(d):
            for j in range(d):
                v5[i, j] = ET[d + i, j] + v4[i, j] + v3[i, j] + rnd[i, j]
        v6 = mm_into(v5, aMi, W[26, :d, :d])
        fresh = np.empty((d, d))
        for i in range(d):
            for j in range(d):
                fresh[i, j] = v6[i, j] + g22 * aKn[i, j]
        fs = np.empty((d, d))
        for i in range(d):
            for j in range(d):
                fs[i, j] = np.maximum(fresh[i, j], fresh[j, i])
        t = mm_into(Kn, Tuf, W[27, :d, :d])
        A = W[28, :d, :d]
        for i in range(d):
            for j in range(d):
                A[i, j] = Tff[i, j] - t[i, j]
        ns, fwd, since = _push(A, Mi, fs, Ah, Bh, Eh, dims, ns, fwd, since)
    Ks = np.empty((d, d))
    for i in range(d):
        for j in range(d):
            Ks[i, j] = 0.5 * (Kn[i, j] + Kn[j, i])
    s_t, l_t = slogdet(Tuf)
    return Ks, ns, fwd, since, neg, ok, r, la, s, -l_t, s_t * (-1.0) ** d


@njit(cache=True)
def _pivot_account_eye(P, local, bound, Ah, Bh, Eh, dims, ns, fwd, W):
    """:func:`_pivot_account` with ``Ap = Bp = I`` (a Riccati step's pivot), its screen in
    the workspace ``W`` (slots 29-31) with the same arithmetic; a pivot the screen does not
    certify goes through :func:`_pivot_account` itself."""
    m = P.shape[0]
    if not bound:       # (its propagators are not used without a bound)
        return _pivot_account(P, P, P, local, False, Ah, Bh, Eh, dims, ns, fwd)
    eye = W[29, :m, :m]
    for i in range(m):
        for j in range(m):
            eye[i, j] = 1.0 if i == j else 0.0
    t = mm_into(mm_into(eye, fwd, W[30, :m, :m]), eye, W[31, :m, :m])
    for i in range(m):
        for j in range(m):
            t[i, j] = t[i, j] + local[i, j]
    neg, ok, r = inertia_small(P, t)
    if ok:
        s, la = slogdet(P)
        return neg, ok, r, la, s
    e = np.eye(m)
    return _pivot_account(P, e, e, local, bound, Ah, Bh, Eh, dims, ns, fwd)


@njit(cache=True)
def _release_full(K, dof, Z, ez, d, bound, Ah, Bh, Eh, dims, ns, fwd, since):
    """:meth:`SweepState.release_full`."""
    emb = np.zeros((d + 1, d))
    emb[0, dof] = 1.0
    for j in range(d):
        if j != dof:
            emb[j + 1, j] = 1.0
    g = np.zeros(d + 1)
    g[0] = 1.0
    g[dof + 1] = -1.0
    F = emb @ K @ emb.T
    for a in range(d + 1):
        for b in range(d + 1):
            F[a, b] += g[a] * g[b] * Z
    Ferr = np.zeros((d + 1, d + 1))
    if bound:
        for a in range(d + 1):
            for b in range(d + 1):
                Ferr[a, b] = abs(g[a] * g[b]) * (ez + gamma(1) * abs(Z)) + gamma(2) * abs(F[a, b])
    elim = np.zeros(1, dtype=np.int64)
    keep = np.arange(1, d + 1)
    S, ns, fwd, since, neg, ok, r, la, s = _schur(F, Ferr, emb, elim, keep, bound, Ah, Bh,
                                                  Eh, dims, ns, fwd, since)
    return S, ns, fwd, since, neg, ok, r, la, s


@njit(cache=True)
def _release_aug(K, G, dof, Z, ez, d, bound, Ah, Bh, Eh, dims, ns, fwd, since):
    """:meth:`SweepState.release` then ``_reduce``."""
    nq = G.shape[1]
    Kn = np.zeros((nq + 1, nq + 1))
    Kn[:nq, :nq] = K
    g = np.zeros(nq + 1)
    for j in range(nq):
        g[j] = -G[dof, j]
    g[nq] = 1.0
    for a in range(nq + 1):
        for b in range(nq + 1):
            Kn[a, b] += g[a] * g[b] * Z
    if bound:
        emb = np.zeros((nq + 1, nq))
        for i in range(nq):
            emb[i, i] = 1.0
        e = np.zeros((nq + 1, nq + 1))
        for a in range(nq + 1):
            for b in range(nq + 1):
                e[a, b] = abs(g[a] * g[b]) * (ez + gamma(2) * abs(Z)) + gamma(2) * abs(Kn[a, b])
        ns, fwd, since = _push(emb, np.ascontiguousarray(emb.T), e, Ah, Bh, Eh, dims, ns, fwd,
                               since)
    Gn = np.zeros((d, nq + 1))
    Gn[:, :nq] = G
    for j in range(nq):
        Gn[dof, j] = 0.0
    Gn[dof, nq] = 1.0
    # reduce: eliminate coordinates invisible at the station
    u, sv, vt = np.linalg.svd(Gn)
    rank = 0
    for v in sv:
        if v > 1e-12 * max(1.0, sv[0]):
            rank += 1
    if rank == nq + 1:
        return Kn, Gn, ns, fwd, since, 0, True, 0.0, 0.0, 1.0
    T = np.ascontiguousarray(vt.T)
    Kn, Gn, ns, fwd, since = _congruence(Kn, Gn, T, bound, Ah, Bh, Eh, dims, ns, fwd, since)
    N = nq + 1
    emb2 = np.eye(N)
    elim = np.arange(rank, N)
    keep = np.arange(rank)
    Ferr = np.zeros((N, N))
    S, ns, fwd, since, neg, ok, r, la, s = _schur(Kn, Ferr, emb2, elim, keep, bound, Ah, Bh,
                                                  Eh, dims, ns, fwd, since)
    Gr = np.ascontiguousarray(Gn[:, :rank])
    return S, Gr, ns, fwd, since, neg, ok, r, la, s


# ------------------------------------------------------------------------- driver
@njit(cache=True, nogil=True)
def _run_chunk(omega, lo, hi, d, encl, encr, m, nr, rowsl, rowsr, AL, AR, bound, counts,
               certain, ratio, fsign, flog, AhL, BhL, EhL, dimsL, AhR, BhR, EhR, dimsR):
    """Counts at ``omega[lo:hi]``, results written in place: the left sweep to node ``m``,
    the right (mirrored) one to node ``nr``, the meeting pivot ``AL^T K_L AL + AR^T K_R
    AR``. Without the GIL: :func:`flexdyn.tmm.kernel.count_batch` runs one chunk of the
    frequencies per thread, each with its own scratch. The scratch: steps' factors ``Ah,
    Bh`` (``MAXSTEPS x NQ x NQ``), their local errors then the marks' bounds ``Eh`` (``2
    MAXSTEPS x NQ x NQ``), dimensions and marks ``dims`` (``MAXSTEPS x 4``), for each
    sweep (``L``, ``R``)."""
    codesl, ioffl, foffl, ipl, fpl = encl
    codesr, ioffr, foffr, ipr, fpr = encr
    for i in range(lo, hi):
        w = omega[i]
        KL, GL, cL, okL, rL, lL, sL, pL, psL, nsL, fwL = sweep(codesl, ioffl, foffl, ipl, fpl,
                                                             m, rowsl, d, w, bound, AhL, BhL,
                                                             EhL, dimsL)
        KR, GR, cR, okR, rR, lR, sR, pR, psR, nsR, fwR = sweep(codesr, ioffr, foffr, ipr, fpr,
                                                             nr, rowsr, d, w, bound, AhR, BhR,
                                                             EhR, dimsR)
        ALi = AL
        ARi = AR
        if KL.shape[0] != ALi.shape[0] or KR.shape[0] != ARi.shape[0]:
            certain[i] = False
            ratio[i] = np.inf
            continue
        # (contiguous operands: numba's ``@`` would copy them, and warn at compile time)
        KL = np.ascontiguousarray(KL)
        KR = np.ascontiguousarray(KR)
        ALt = np.ascontiguousarray(ALi.T)
        ARt = np.ascontiguousarray(ARi.T)
        Fm = ALt @ KL @ ALi + ARt @ KR @ ARi
        neg = 0
        ok = True
        r = 0.0
        s = 1.0
        la = 0.0
        mm = Fm.shape[0]
        if mm > 0:
            if bound:
                EF = exact(ALt, ALi, AhL, BhL, EhL, dimsL, nsL) + \
                    exact(ARt, ARi, AhR, BhR, EhR, dimsR, nsR) + \
                    gamma(ALi.shape[0] + 2) * (np.abs(ALt) @ np.abs(KL) @ np.abs(ALi) +
                                               np.abs(ARt) @ np.abs(KR) @ np.abs(ARi))
                EF = np.maximum(EF, EF.T)
                neg, ok, r = inertia(Fm, EF)
            else:
                neg, ok, r, la_, s_ = _pivot_account(Fm, np.eye(mm), np.eye(mm),
                                                     np.zeros((mm, mm)), False, AhL, BhL,
                                                     EhL, dimsL, nsL, fwL)
            s, la = slogdet(Fm)
        counts[i] = cL + cR + neg
        certain[i] = okL and okR and ok
        ratio[i] = max(rL, rR, r)
        fsign[i] = sL * sR * s * psL * psR
        flog[i] = lL + lR + la - pL - pR
