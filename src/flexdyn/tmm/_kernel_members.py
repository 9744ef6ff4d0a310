"""Numba implementation of the count kernel's members (see :mod:`flexdyn.tmm.kernel`).

Small linear algebra with the rounding-error rules of :mod:`flexdyn.tmm.bounds`
(``gamma``, inverse, ``log|det|``, certified inertia of a 2 x 2 or larger pivot), and the
members' exact matrices one frequency at a time: Euler-Bernoulli dynamic stiffness
(closed form and power series), rods, Timoshenko/Euler-Bernoulli transfer matrices and
the transfer products of groups of short members. Every function mirrors a numpy
function of :mod:`flexdyn.tmm` (named in its docstring). The sweep that uses them is in
:mod:`flexdyn.tmm._kernel_impl`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

U = 2.0**-53
SAFETY = 2.0
F_BEND, F_ROD = 0, 1   # field codes (as in :mod:`flexdyn.tmm.kernel`)
_NT = 10          # EB power series terms
_NS = 24          # Timoshenko exponential series terms
_NR = 20          # rod series terms

@njit(cache=True)
def gamma(k):
    return SAFETY * k * U / (1.0 - k * U)


# ------------------------------------------------------------------- small matrices
@njit(cache=True)
def inv(A):
    n = A.shape[0]
    if n == 1:
        out = np.empty((1, 1))
        out[0, 0] = 1.0 / A[0, 0]
        return out
    if n == 2:
        det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        out = np.empty((2, 2))
        out[0, 0] = A[1, 1] / det
        out[1, 1] = A[0, 0] / det
        out[0, 1] = -A[0, 1] / det
        out[1, 0] = -A[1, 0] / det
        return out
    return np.linalg.inv(A)


@njit(cache=True)
def slogdet(A):
    n = A.shape[0]
    if n == 0:
        return 1.0, 0.0
    if n == 1:
        v = A[0, 0]
    elif n == 2:
        v = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    else:
        s, la = np.linalg.slogdet(A)
        return s, la
    if v == 0.0:
        return 0.0, -np.inf
    return (1.0 if v > 0 else -1.0), math.log(abs(v))


@njit(cache=True)
def inertia(P, EP):
    """(negatives, certain, ratio) -- :func:`flexdyn.tmm.bounds.inertia_certain`."""
    m = P.shape[0]
    if m == 0:
        return 0, True, 0.0
    s = np.empty(m)
    for i in range(m):
        a = abs(P[i, i])
        s[i] = 1.0 / math.sqrt(a) if a > 0 else 1.0
    Ps = np.empty((m, m))
    Es2 = 0.0
    Pn2 = 0.0
    for i in range(m):
        for j in range(m):
            v = 0.5 * (P[i, j] + P[j, i]) * s[i] * s[j]
            Ps[i, j] = v
            e = EP[i, j] * s[i] * s[j]
            Es2 += e * e
            Pn2 += v * v
    if not (math.isfinite(Es2) and math.isfinite(Pn2)):
        return 0, False, np.inf
    if m == 1:
        lam0 = Ps[0, 0]
        lmin = abs(lam0)
        neg = 1 if lam0 < 0 else 0
    elif m == 2:
        tr = 0.5 * (Ps[0, 0] + Ps[1, 1])
        df = 0.5 * (Ps[0, 0] - Ps[1, 1])
        r = math.sqrt(df * df + Ps[0, 1] * Ps[0, 1])
        l1, l2 = tr - r, tr + r
        neg = (1 if l1 < 0 else 0) + (1 if l2 < 0 else 0)
        lmin = min(abs(l1), abs(l2))
    else:
        lam = np.linalg.eigvalsh(Ps)
        neg = 0
        lmin = np.inf
        for v in lam:
            if v < 0:
                neg += 1
            lmin = min(lmin, abs(v))
    margin = math.sqrt(Es2) + gamma(4 * m) * math.sqrt(Pn2)
    ratio = margin / lmin if lmin > 0 else np.inf
    return neg, ratio < 1.0, ratio


@njit(cache=True)
def mm_into(A, B, out):
    """``out = A @ B`` with :func:`flexdyn.tmm._kernel_impl._mm`'s arithmetic (which calls it) (the same sums in the same order),
    into workspace; returns ``out``."""
    n, k = A.shape
    m = B.shape[1]
    for i in range(n):
        for j in range(m):
            out[i, j] = 0.0
    for i in range(n):
        for p in range(k):
            a = A[i, p]
            for j in range(m):
                out[i, j] += a * B[p, j]
    return out


@njit(cache=True)
def abs_into(A, out):
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            out[i, j] = abs(A[i, j])
    return out


@njit(cache=True)
def inv_into(A, out):
    """:func:`inv` (the same closed forms up to 2 x 2) into
    workspace."""
    n = A.shape[0]
    if n == 1:
        out[0, 0] = 1.0 / A[0, 0]
    elif n == 2:
        det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
        out[0, 0] = A[1, 1] / det
        out[1, 1] = A[0, 0] / det
        out[0, 1] = -A[0, 1] / det
        out[1, 0] = -A[1, 0] / det
    else:
        out[:, :] = np.linalg.inv(np.ascontiguousarray(A))
    return out


@njit(cache=True)
def inertia_small(P, EP):
    """:func:`inertia` for pivots up to 2 x 2 without its
    scratch arrays (the same arithmetic); larger ones go to it."""
    m = P.shape[0]
    if m > 2:
        return inertia(P, EP)
    if m == 0:
        return 0, True, 0.0
    s0 = 1.0
    s1 = 1.0
    a = abs(P[0, 0])
    if a > 0:
        s0 = 1.0 / math.sqrt(a)
    if m == 2:
        a = abs(P[1, 1])
        if a > 0:
            s1 = 1.0 / math.sqrt(a)
    Es2 = 0.0
    Pn2 = 0.0
    p00 = 0.0
    p01 = 0.0
    p11 = 0.0
    for i in range(m):
        si = s0 if i == 0 else s1
        for j in range(m):
            sj = s0 if j == 0 else s1
            v = 0.5 * (P[i, j] + P[j, i]) * si * sj
            if i == 0 and j == 0:
                p00 = v
            elif i == 0 and j == 1:
                p01 = v
            elif i == 1 and j == 1:
                p11 = v
            e = EP[i, j] * si * sj
            Es2 += e * e
            Pn2 += v * v
    if not (math.isfinite(Es2) and math.isfinite(Pn2)):
        return 0, False, np.inf
    if m == 1:
        lmin = abs(p00)
        neg = 1 if p00 < 0 else 0
    else:
        tr = 0.5 * (p00 + p11)
        df = 0.5 * (p00 - p11)
        r = math.sqrt(df * df + p01 * p01)
        l1, l2 = tr - r, tr + r
        neg = (1 if l1 < 0 else 0) + (1 if l2 < 0 else 0)
        lmin = min(abs(l1), abs(l2))
    margin = math.sqrt(Es2) + gamma(4 * m) * math.sqrt(Pn2)
    ratio = margin / lmin if lmin > 0 else np.inf
    return neg, ratio < 1.0, ratio


# --------------------------------------------------------------------- EB closed form
@njit(cache=True)
def _fact(n):
    f = 1.0
    for k in range(2, n + 1):
        f *= k
    return f


@njit(cache=True)
def _eb_series(mu, absval):
    """The seven series of :mod:`flexdyn.tmm.eb` at ``mu`` (``absval``: |coefficients|)."""
    out = np.zeros(7)
    p = 1.0
    for k in range(_NT):
        c = np.empty(7)
        c[0] = -((-4.0) ** (k + 1)) / _fact(4 * k + 4)
        c[1] = (-1.0) ** k * 2.0 ** (2 * k + 1) / _fact(4 * k + 1)
        c[2] = (-1.0) ** k * 2.0 ** (2 * k + 1) / _fact(4 * k + 2)
        c[3] = 2.0 / _fact(4 * k + 1)
        c[4] = 2.0 / _fact(4 * k + 2)
        c[5] = (-1.0) ** k * 2.0 ** (2 * k + 2) / _fact(4 * k + 3)
        c[6] = 2.0 / _fact(4 * k + 3)
        for i in range(7):
            out[i] += (abs(c[i]) if absval else c[i]) * p
        p *= mu
    return out


@njit(cache=True)
def eb_member(EI, rhoA, L, w, bound):
    """Dynamic stiffness (4x4), its bound, J0, J0 certain, log|det T_uf|, its sign --
    :func:`flexdyn.tmm.eb.eb_dynamic_stiffness`, ``eb_clamped_count``, ``eb_log_det_tuf``."""
    mu = rhoA * w * w * L**4 / EI
    lam = mu**0.25
    d = np.empty(6)
    e = np.zeros(6)
    if lam <= 1.5:
        ser = _eb_series(mu, False)
        den = ser[0]
        vals = (ser[1], ser[2], -ser[3], ser[4], ser[5], ser[6])
        for k in range(6):
            d[k] = vals[k] / den
        if bound:
            mag = _eb_series(abs(mu), True)
            eps = SAFETY * 40.0 * U
            for k in range(6):
                e[k] = eps * (mag[k + 1] + abs(d[k]) * mag[0]) / abs(den)
        ldt = math.log(abs(den / 2.0))
        sdt = 1.0 if den > 0 else -1.0
    else:
        E = math.exp(-lam)
        E2 = E * E
        ct = math.cos(lam)
        st = math.sin(lam)
        den = 2.0 * E - ct * (1.0 + E2)
        one_p, one_m = 1.0 + E2, 1.0 - E2
        l1, l2, l3 = lam, lam * lam, lam * lam * lam
        pw = (l3, l2, -l3, l2, l1, l1)
        nums = (ct * one_m + st * one_p, st * one_m, one_m + 2.0 * E * st,
                one_p - 2.0 * E * ct, st * one_p - ct * one_m, one_m - 2.0 * E * st)
        for k in range(6):
            d[k] = pw[k] * nums[k] / den
        if bound:
            eps = SAFETY * 8.0 * U
            mcs = abs(ct) + abs(st)
            m1 = 1.0 + E2
            mt1 = 2.0 * m1 + 4.0 * E * mcs
            mags = (4.0 * mcs * m1, 2.0 * mcs * m1, mt1, mt1, 4.0 * mcs * m1, mt1)
            mden = 4.0 * E + 2.0 * mcs * m1
            for k in range(6):
                e[k] = abs(pw[k]) * eps * (mags[k] + abs(nums[k] / den) * mden) / abs(den) \
                    + eps * abs(d[k])
        ldt = lam + math.log(abs(den)) - math.log(4.0) - 4.0 * math.log(lam)
        sdt = 1.0 if den > 0 else -1.0
    ldt += math.log(L**4 / (EI * EI))
    k3, k2, k1 = EI / L**3, EI / L**2, EI / L
    kk = (k3, k2, k3, k2, k1, k1)
    D = np.empty((4, 4))
    ED = np.empty((4, 4))
    a, b, c, f4, f, g = (k3 * d[0], k2 * d[1], k3 * d[2], k2 * d[3], k1 * d[4], k1 * d[5])
    _place(D, a, b, c, f4, f, g, True)
    if bound:
        ev = np.empty(6)
        vals2 = (a, b, c, f4, f, g)
        for k in range(6):
            ev[k] = kk[k] * e[k] + 8.0 * U * abs(vals2[k])
        _place(ED, ev[0], ev[1], ev[2], ev[3], ev[4], ev[5], False)
    else:
        ED[:, :] = 0.0
    # J0 (Williams-Wittrick) from the sign of the scaled denominator
    j = int(math.floor(lam / math.pi))
    Ej = math.exp(-lam)
    val = 2.0 * Ej - math.cos(lam) * (1.0 + Ej * Ej)
    sgn = 1.0 if val > 0 else (-1.0 if val < 0 else 0.0)
    parity = 1.0 if j % 2 == 0 else -1.0
    J0 = int(j - (1.0 - parity * sgn) / 2.0)
    ok = abs(val) > SAFETY * 8.0 * U * (4.0 * Ej + 2.0 * (1.0 + Ej * Ej))
    return D, ED, J0, ok, ldt, sdt


@njit(cache=True)
def _place(D, a, b, c, e, f, g, sign):
    s = -1.0 if sign else 1.0
    D[0, 0] = a
    D[0, 1] = b
    D[0, 2] = c
    D[0, 3] = e
    D[1, 1] = f
    D[1, 2] = s * e
    D[1, 3] = g
    D[2, 2] = a
    D[2, 3] = s * b
    D[3, 3] = f
    for i in range(4):
        for k in range(i):
            D[i, k] = D[k, i]


# ------------------------------------------------------------------------ rod closed form
@njit(cache=True)
def _bern_coefs():
    # x cot x and x csc x series coefficients (first _NR), computed once per call site
    cot = np.array([1.0, -1.0 / 3, -1.0 / 45, -2.0 / 945, -1.0 / 4725, -2.0 / 93555,
                    -1382.0 / 638512875, -4.0 / 18243225, -3617.0 / 162820783125,
                    -87734.0 / 38979295480125])
    csc = np.array([1.0, 1.0 / 6, 7.0 / 360, 31.0 / 15120, 127.0 / 604800, 73.0 / 3421440,
                    1414477.0 / 653837184000, 8191.0 / 37362124800,
                    16931177.0 / 762187345920000, 5749691557.0 / 2554547108585472000])
    return cot, csc


@njit(cache=True)
def rod_member(EA, rho, L, w, bound):
    """2x2 dynamic stiffness, bound, J0, certain, log|det T_uf|, sign --
    :func:`flexdyn.tmm.rod.rod_dynamic_stiffness` and friends (real x)."""
    x2 = rho * w * w * L * L / EA
    x = math.sqrt(x2)
    if x2 <= 0.25:
        cot_c, csc_c = _bern_coefs()
        cot = 0.0
        csc = 0.0
        mc = 0.0
        ms = 0.0
        p = 1.0
        for k in range(10):
            cot += cot_c[k] * p
            csc += csc_c[k] * p
            mc += abs(cot_c[k]) * p
            ms += abs(csc_c[k]) * p
            p *= x2
        eps = SAFETY * 40.0 * U
        ec, es = eps * mc, eps * ms
        sn = 1.0
        c = 1.0
        # sinc series for det T_uf
        sc = 0.0
        p = 1.0
        for k in range(_NR):
            sc += (-1.0) ** k * p / _fact(2 * k + 1)
            p *= x2
        ldt = math.log(abs(sc))
        sdt = 1.0 if sc > 0 else -1.0
    else:
        sn = math.sin(x)
        c = math.cos(x)
        cot = x * c / sn
        csc = x / sn
        eps = SAFETY * 8.0 * U
        ec = eps * x * (1.0 + abs(c / sn)) / abs(sn)
        es = eps * x * (1.0 + 1.0 / abs(sn)) / abs(sn)
        ldt = math.log(abs(sn / x))
        sdt = 1.0 if sn / x > 0 else -1.0
    ldt += math.log(L / EA)
    k = EA / L
    D = np.empty((2, 2))
    D[0, 0] = D[1, 1] = k * cot
    D[0, 1] = D[1, 0] = -k * csc
    ED = np.zeros((2, 2))
    if bound:
        ED[0, 0] = ED[1, 1] = k * ec + 4.0 * U * abs(D[0, 0])
        ED[0, 1] = ED[1, 0] = k * es + 4.0 * U * abs(D[0, 1])
    J = max(int(math.ceil(x / math.pi)) - 1, 0)
    r = abs(x - math.pi * round(x / math.pi))
    ok = (r > SAFETY * 8.0 * U * max(x, 1.0)) or (x < 1.0)
    return D, ED, J, ok, ldt, sdt


# ---------------------------------------------------------------- transfer series
@njit(cache=True)
def _coefs(s0, s1):
    a0, a1, a2, a3 = 1.0, 0.0, 0.0, 0.0
    c0, c1, c2, c3 = 1.0, 0.0, 0.0, 0.0
    fact = 1.0
    for n in range(1, _NS):
        a0, a1, a2, a3 = s0 * a3, a0, a1 + s1 * a3, a2
        fact *= n
        c0 += a0 / fact
        c1 += a1 / fact
        c2 += a2 / fact
        c3 += a3 / fact
    return c0, c1, c2, c3


@njit(cache=True)
def bend_transfer(EI, rhoA, kGA, rhoI, L, w, bound):
    """Transfer matrix (4x4, [w, psi, V, M]) of a short bending piece and its bound --
    :func:`flexdyn.tmm.uniform.short_transfer` (:func:`bend_transfer_into` on new arrays)."""
    T = np.empty((4, 4))
    E = np.zeros((4, 4))
    bend_transfer_into(EI, rhoA, kGA, rhoI, L, w, bound, T, E, np.empty((4, 4)),
                       np.empty((4, 4)))
    return T, E


@njit(cache=True)
def rod_transfer(EA, rho, L, w, bound):
    """2x2 transfer matrix [u, N] of a short rod and its bound -- ``rod_transfer``."""
    x2 = rho * w * w * L * L / EA
    c = 0.0
    sn = 0.0
    cm = 0.0
    sm = 0.0
    p = 1.0
    for k in range(_NR):
        ck = (-1.0) ** k / _fact(2 * k)
        sk = (-1.0) ** k / _fact(2 * k + 1)
        c += ck * p
        sn += sk * p
        cm += abs(ck) * p
        sm += abs(sk) * p
        p *= x2
    T = np.empty((2, 2))
    T[0, 0] = T[1, 1] = c
    T[0, 1] = L * sn / EA
    T[1, 0] = -EA * x2 * sn / L
    E = np.zeros((2, 2))
    if bound:
        eps = SAFETY * 40.0 * U
        E[0, 0] = E[1, 1] = eps * cm
        E[0, 1] = eps * sm * abs(L / EA)
        E[1, 0] = eps * sm * abs(EA * x2 / L)
    return T, E


@njit(cache=True)
def _rows_into(c0, c1, c2, c3, alpha, beta, phi, g, T, R):
    """:func:`flexdyn.tmm.uniform._rows`, written into T in [w, psi, V, M] order (scratch
    ``R``, no allocation)."""
    ap = alpha * phi
    R[0, 0] = c0 + c2 * ap
    R[0, 1] = c1 + c3 * (ap + beta)
    R[0, 2] = c2
    R[0, 3] = c1 * phi + c3 * (phi * ap + g * 1.0)
    R[1, 0] = g * c3 * alpha
    R[1, 1] = c0 + c2 * beta
    R[1, 2] = c1 + c3 * beta
    R[1, 3] = g * c2
    R[2, 0] = g * c2 * alpha
    R[2, 1] = c1 * beta + c3 * (beta * beta + g * alpha)
    R[2, 2] = c0 + c2 * beta
    R[2, 3] = g * c1 + g * c3 * (ap + beta)
    R[3, 0] = c1 * alpha + c3 * alpha * ap
    R[3, 1] = c2 * alpha
    R[3, 2] = c3 * alpha
    R[3, 3] = c0 + c2 * ap
    for i in range(4):
        pi_ = i if i < 2 else 5 - i          # [w, psi, M, V] rows -> [w, psi, V, M]
        for j in range(4):
            pj = j if j < 2 else 5 - j
            T[pi_, pj] = R[i, j]


@njit(cache=True)
def bend_transfer_into(EI, rhoA, kGA, rhoI, L, w, bound, T, E, M, R):
    """Transfer matrix (4x4, [w, psi, V, M]) of a short bending piece and its bound into
    ``T`` and ``E`` (``E`` untouched without ``bound``; scratch ``M``, ``R``) --
    :func:`flexdyn.tmm.uniform.short_transfer`."""
    alpha = -rhoA * w * w * L**4 / EI
    beta = -rhoI * w * w * L * L / EI
    phi = 0.0 if not math.isfinite(kGA) else EI / (kGA * L * L)
    s1 = beta + alpha * phi
    s0 = -alpha * (1.0 + beta * phi)
    c0, c1, c2, c3 = _coefs(s0, s1)
    _rows_into(c0, c1, c2, c3, alpha, beta, phi, -1.0, T, R)
    if bound:
        aa, ab, af = abs(alpha), abs(beta), abs(phi)
        s0a, s1a = aa * (1.0 + ab * af), ab + aa * af
        m0, m1, m2, m3 = _coefs(s0a, s1a)
        _rows_into(m0, m1, m2, m3, aa, ab, af, 1.0, M, R)
        r = math.sqrt(0.5 * (s1a + math.sqrt(s1a * s1a + 4.0 * s0a)))
        a = max(1.0 + af, 1.0 + ab, aa, 1.0)
        rem = 2.0 * max(r, 1.0) ** 3 * r**_NS / 6.2e23 * a**3
        for i in range(4):
            for j in range(4):
                E[i, j] = SAFETY * 40.0 * U * M[i, j] + rem
    S0, S1, S2, S3 = L, 1.0, EI / (L * L), EI / L
    for i in range(4):
        si = S0 if i == 0 else (S1 if i == 1 else (S2 if i == 2 else S3))
        for j in range(4):
            sj = S0 if j == 0 else (S1 if j == 1 else (S2 if j == 2 else S3))
            T[i, j] = T[i, j] * si / sj
            if bound:
                E[i, j] = E[i, j] * si / sj + 4.0 * SAFETY * U * abs(T[i, j])


@njit(cache=True)
def group_transfer(ip, fp, io, fo, d, w, bound, Mx, Ex, B4, E4, M4, R4, tmp, tmpE):
    """Transfer matrix ``T`` (2d x 2d over [u; f]) of a group of members encoded at
    ``(io, fo)`` -- the product of the members' :func:`member_matrices` -- and its bound
    ``ET`` (``|T_m| ET + E_m |T| + E_m ET + gamma |T_m| |T|`` per factor, as in
    :meth:`flexdyn.tmm.groups.GroupTransfers`), with scratch arrays and no allocation per
    member."""
    nm = ip[io]
    nf = ip[io + 1]
    n2 = 2 * d
    T = np.eye(n2)
    ET = np.zeros((n2, n2))
    g = gamma(2 * d + 1)
    off = fo
    for mi in range(nm):
        _member_transfer_into(ip, fp, io + 1, off, d, w, bound, Mx, Ex, B4, E4, M4, R4)
        for i in range(n2):
            for j in range(n2):
                acc = 0.0
                acce = 0.0
                for p in range(n2):
                    a = Mx[i, p]
                    t = T[p, j]
                    acc += a * t
                    if bound:
                        at = abs(t)
                        acce += abs(a) * (ET[p, j] + g * at) + Ex[i, p] * (at + ET[p, j])
                tmp[i, j] = acc
                tmpE[i, j] = acce
        for i in range(n2):
            for j in range(n2):
                T[i, j] = tmp[i, j]
                ET[i, j] = tmpE[i, j]
        off += 1 + 5 * nf
    return T, ET


@njit(cache=True)
def _member_transfer_into(ip, fp, io, fo, d, w, bound, Mx, Ex, B4, E4, M4, R4):
    """:func:`member_matrices` with ``transfer=True`` into ``Mx``, ``Ex``."""
    nf = ip[io]
    n2 = 2 * d
    for i in range(n2):
        for j in range(n2):
            Mx[i, j] = 0.0
            Ex[i, j] = 0.0
    L = fp[fo]
    for k in range(nf):
        t = ip[io + 1 + 4 * k]
        i0 = ip[io + 3 + 4 * k]
        i1 = ip[io + 4 + 4 * k]
        base = fo + 1 + 5 * k
        sign = fp[base]
        p1, p2, p3, p4 = fp[base + 1], fp[base + 2], fp[base + 3], fp[base + 4]
        if t == F_BEND:
            bend_transfer_into(p1, p2, p3, p4, L, w, bound, B4, E4, M4, R4)
            for a in range(4):
                ia = i0 if a == 0 else (i1 if a == 1 else (d + i0 if a == 2 else d + i1))
                sa = sign if (a == 1 or a == 3) else 1.0
                for b in range(4):
                    ib = i0 if b == 0 else (i1 if b == 1 else (d + i0 if b == 2 else d + i1))
                    sb = sign if (b == 1 or b == 3) else 1.0
                    Mx[ia, ib] = B4[a, b] * sa * sb
                    Ex[ia, ib] = E4[a, b] if bound else 0.0
        else:
            B, EB = rod_transfer(p1, p2, L, w, bound)
            Mx[i0, i0] = B[0, 0]
            Mx[i0, d + i0] = B[0, 1]
            Mx[d + i0, i0] = B[1, 0]
            Mx[d + i0, d + i0] = B[1, 1]
            Ex[i0, i0] = EB[0, 0]
            Ex[i0, d + i0] = EB[0, 1]
            Ex[d + i0, i0] = EB[1, 0]
            Ex[d + i0, d + i0] = EB[1, 1]


# ---------------------------------------------------------------- member assembly
@njit(cache=True)
def member_matrices(ip, fp, io, fo, d, w, bound, transfer):
    """D (2d x 2d over [u_a; u_b]) or T (2d x 2d over [u; f]) of one member encoded at
    (io, fo); plus bound, J0, J0 certain, log|det T_uf| and its sign."""
    nf = ip[io]
    Mx = np.zeros((2 * d, 2 * d))
    Ex = np.zeros((2 * d, 2 * d))
    J0 = 0
    ok = True
    ldt = 0.0
    sdt = 1.0
    L = fp[fo]
    for k in range(nf):
        t = ip[io + 1 + 4 * k]
        nd = ip[io + 2 + 4 * k]
        i0 = ip[io + 3 + 4 * k]
        i1 = ip[io + 4 + 4 * k]
        base = fo + 1 + 5 * k
        sign = fp[base]
        p1, p2, p3, p4 = fp[base + 1], fp[base + 2], fp[base + 3], fp[base + 4]
        if t == F_BEND:
            if transfer:
                B, EB = bend_transfer(p1, p2, p3, p4, L, w, bound)
            else:
                B, EB, j, o, l_, s_ = eb_member(p1, p2, L, w, bound)
                J0 += j
                ok = ok and o
                ldt += l_
                sdt *= s_
            idx = (i0, i1, d + i0, d + i1)
            sg = (1.0, sign, 1.0, sign)
            for a in range(4):
                for b in range(4):
                    Mx[idx[a], idx[b]] = B[a, b] * sg[a] * sg[b]
                    Ex[idx[a], idx[b]] = EB[a, b]
        else:
            if transfer:
                B, EB = rod_transfer(p1, p2, L, w, bound)
            else:
                B, EB, j, o, l_, s_ = rod_member(p1, p2, L, w, bound)
                J0 += j
                ok = ok and o
                ldt += l_
                sdt *= s_
            idx2 = (i0, d + i0)
            for a in range(2):
                for b in range(2):
                    Mx[idx2[a], idx2[b]] = B[a, b]
                    Ex[idx2[a], idx2[b]] = EB[a, b]
    return Mx, Ex, J0, ok, ldt, sdt
