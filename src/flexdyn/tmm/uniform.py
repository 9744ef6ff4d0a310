r"""Exact uniform Timoshenko member (shear deformation and rotary inertia).

Field equations (see :mod:`flexdyn.tmm`), state ``z = [w, psi, V, M]`` (``[u; f]``)::

    w' = psi + V/kGA,  psi' = M/EI,  V' = rhoA s^2 w,  M' = rhoI s^2 psi - V.

Method. The member is treated as ``2^K`` identical pieces of length ``h = L/2^K``,
short enough that (i) the piece's transfer matrix is well conditioned and exact by a
rapidly converging series, and (ii) on the undamped path the piece has no
clamped-clamped natural frequency below ``omega`` (so its Wittrick-Williams
``J0`` is zero, proved by the bound below). The piece transfer matrix
``T = exp(A h)`` is evaluated by Cayley-Hamilton: with the dimensionless matrix
``A~`` (length ``h``, stiffness ``EI``) and its characteristic polynomial
``k^4 - sigma1 k^2 - sigma0`` (``sigma1 = beta + alpha phi``,
``sigma0 = -alpha (1 + beta phi)``, ``alpha = rhoA s^2 h^4/EI``,
``beta = rhoI s^2 h^2/EI``, ``phi = EI/(kGA h^2)``),
``exp(A~) = c0 I + c1 A~ + c2 A~^2 + c3 A~^3`` where the ``c_k`` are summed from the
exponential series reduced by ``A~^4 = sigma1 A~^2 + sigma0 I``. The piece is
converted to a dynamic stiffness and the pieces are joined by ``K`` exact
doublings (condensing the middle node); each doubling adds the number of negative
eigenvalues of the condensed middle block to ``J0`` (Wittrick & Williams 1971).
This replaces a closed form for ``J0`` of Timoshenko members (Howson & Williams
1973) by an exact count.

Bound used for ``J0(piece) = 0`` (Rayleigh quotient with Poincare inequalities on
``H^1_0(0, h)``): every clamped-clamped eigenvalue of a piece satisfies
``omega^2 >= (pi/h)^2 min(kGA / (2 rhoA), EI / (2 rhoA (h/pi)^2 + rhoI))``.

Rounding. With ``bound=True`` every function also returns an entrywise error bound
(:mod:`flexdyn.tmm.bounds`): the series' terms are bounded by ``exp(||A~||_inf)``, the
doublings propagate bounds through their Schur complements, and a doubling whose
middle block's inertia is not certain makes the count uncertain.

The same routine serves Euler-Bernoulli members (``kGA = inf``, ``rhoI = 0``); for
those it is an independent check of :mod:`flexdyn.tmm.eb` in the tests, and it gives
their transfer matrices (short members, grouped by the sweep).
"""

from __future__ import annotations

import numpy as np

from flexdyn.tmm.bounds import SAFETY, U, badd, binv, bmul, bschur, inertia_certain
from flexdyn.tmm.small import empty, inv2, mul, neg_count_sym2

__all__ = ["timoshenko_dynamic_stiffness", "timoshenko_transfer", "doublings_needed",
           "stiffness_from_uf", "transfer_product", "piece_ok", "daa_from_uf",
           "timoshenko_log_det_tuf", "short_transfer", "chain_product"]

_NSERIES = 24
_PERM = [0, 1, 3, 2]           # [w, psi, M, V] <-> [w, psi, V, M] (an involution)


def _amax(a):
    return float(np.max(np.abs(a))) if np.size(a) else 0.0


def piece_ok(*, EI, kGA, rhoA, rhoI, mass_abs_max, length, count):
    """True if pieces of ``length`` satisfy the series limits (and the ``J0 = 0`` bound).

    ``EI``, ``kGA`` are the moduli of the (possibly complex) stiffnesses, ``rhoA`` and
    ``rhoI`` the real inertias, ``mass_abs_max`` the largest ``|rhoA s^2 + c s|``.
    """
    h = float(length)
    EIa = float(abs(EI))
    kGAa = float(abs(kGA))
    rho_ratio = rhoI / rhoA if rhoA > 0 else 0.0
    alpha = mass_abs_max * h**4 / EIa
    beta = mass_abs_max * rho_ratio * h**2 / EIa
    shear = mass_abs_max * h**2 / kGAa if np.isfinite(kGAa) else 0.0
    ok = alpha <= 1.0 and beta <= 1.0 and shear <= 1.0
    if ok and count:
        terms = [EIa / (2.0 * (h / np.pi) ** 2 + rho_ratio)]
        if np.isfinite(kGAa):
            terms.append(kGAa / 2.0)
        ok = mass_abs_max < 0.5 * (np.pi / h) ** 2 * min(terms)
    return ok


def doublings_needed(*, EI, kGA, mass_abs_max, rhoI_abs_max, length, count):
    """Smallest ``K`` such that pieces of length ``L/2^K`` meet the accuracy and J0 bounds.

    Parameters
    ----------
    EI, kGA : float
        Moduli of the (possibly complex) stiffnesses.
    mass_abs_max, rhoI_abs_max : float
        Largest ``|rhoA s^2|`` and ``|rhoI s^2|`` over the batch.
    length : float
    count : bool
        Also require ``J0(piece) = 0`` (undamped path): the bound of the module
        docstring multiplied by ``rhoA`` and used with a factor-2 margin,
        ``rhoA omega^2 < 0.5 (pi/h)^2 min(kGA/2, EI/(2 (h/pi)^2 + rhoI/rhoA))``.
    """
    ratio = rhoI_abs_max / mass_abs_max if mass_abs_max > 0 else 0.0
    K = 0
    while True:
        if piece_ok(EI=EI, kGA=kGA, rhoA=1.0, rhoI=ratio, mass_abs_max=mass_abs_max,
                    length=length / 2.0**K, count=count) or K >= 60:
            return K
        K += 1


def _pieces(EI, kGA, mass_term, rhoI_s2, length, count):
    """Doublings ``K``, piece length ``h`` and the piece's dimensionless parameters."""
    K = doublings_needed(EI=np.min(np.abs(EI)), kGA=np.min(np.abs(kGA)),
                         mass_abs_max=_amax(mass_term), rhoI_abs_max=_amax(rhoI_s2),
                         length=length, count=count)
    h = length / 2.0**K
    alpha = mass_term * h**4 / EI
    beta = rhoI_s2 * h**2 / EI
    kGA = np.asarray(kGA)
    with np.errstate(all="ignore"):
        phi = np.where(np.isfinite(kGA), EI / (np.where(np.isfinite(kGA), kGA, 1.0) * h**2),
                       0.0) * np.ones_like(alpha)
    return K, h, alpha, beta, phi


def _series_tables():
    """``exp(A) = sum_k c_k A^k`` with ``A^4 = s1 A^2 + s0 I``: each ``c_k`` is a polynomial
    ``sum_ij C_k[i, j] s0^i s1^j``; the tables come from the exponential series (24
    terms) reduced by the characteristic polynomial, computed once in exact rationals."""
    from fractions import Fraction as F
    from math import factorial

    nmax = _NSERIES
    # a^(n) = coefficients of A^n in the basis I, A, A^2, A^3, each a dict {(i, j): coef}
    a = [{(0, 0): F(1)}, {}, {}, {}]
    tables = [dict(a[k]) for k in range(4)]
    for n in range(1, nmax):
        a0, a1, a2, a3 = a
        new0 = {(i + 1, j): c for (i, j), c in a3.items()}        # s0 * a3
        new2 = dict(a1)
        for (i, j), c in a3.items():                              # a1 + s1 * a3
            new2[(i, j + 1)] = new2.get((i, j + 1), F(0)) + c
        a = [new0, dict(a0), new2, dict(a2)]
        for k in range(4):
            for key, c in a[k].items():
                tables[k][key] = tables[k].get(key, F(0)) + c / factorial(n)
    imax = 1 + max(i for t in tables for (i, _) in t)
    jmax = 1 + max(j for t in tables for (_, j) in t)
    C = np.zeros((4, imax, jmax))
    for k in range(4):
        for (i, j), c in tables[k].items():
            C[k, i, j] = float(c)
    return C


_C_TABLE = _series_tables()


def _series_coefficients(sigma0, sigma1):
    """``c0..c3`` of ``exp(A) = c0 I + c1 A + c2 A^2 + c3 A^3`` given ``A^4 = s1 A^2 + s0 I``
    (the 24-term exponential series, evaluated from precomputed polynomial tables)."""
    P0, P1 = _powers(sigma0, sigma1)
    c = np.einsum("kij,i...,j...->k...", _C_TABLE, P0, P1)
    return c[0], c[1], c[2], c[3]


def _powers(sigma0, sigma1):
    """The powers of ``sigma0`` and ``sigma1`` the series tables multiply."""
    s0 = np.asarray(sigma0)
    s1 = np.asarray(sigma1)
    ni, nj = _C_TABLE.shape[1], _C_TABLE.shape[2]
    P0 = np.ones((ni,) + s0.shape, dtype=s0.dtype)
    for i in range(1, ni):
        P0[i] = P0[i - 1] * s0
    dt = np.result_type(s0, s1)
    P1 = np.ones((nj,) + s1.shape, dtype=dt)
    for j in range(1, nj):
        P1[j] = P1[j - 1] * s1
    return P0, P1


def _rows(c0, c1, c2, c3, alpha, beta, phi, sign=1.0, c1_link=None):
    """Entries of ``exp(A~)`` in ``[w, psi, M, V]`` order. ``sign = -1`` gives the values;
    ``sign = +1`` the magnitudes (every term added, inputs already absolute). ``c0`` enters
    the diagonal only and ``c1_link`` (default ``c1``) the rigid link's entries ``(w, psi)``
    and ``(M, V)`` only: with ``c0 - 1`` and ``c1 - 1`` for them the entries are those of
    ``exp(A~) - L~``, ``L~`` the dimensionless rigid link (:func:`short_excess`)."""
    ap = alpha * phi
    g = sign
    c1l = c1 if c1_link is None else c1_link
    return (
        (c0 + c2 * ap, c1l + c3 * (ap + beta), c2, c1 * phi + c3 * (phi * ap + g * 1.0)),
        (g * c3 * alpha, c0 + c2 * beta, c1 + c3 * beta, g * c2),
        (g * c2 * alpha, c1 * beta + c3 * (beta * beta + g * alpha), c0 + c2 * beta,
         g * c1l + g * c3 * (ap + beta)),
        (c1 * alpha + c3 * alpha * ap, c2 * alpha, c3 * alpha, c0 + c2 * ap),
    )


def _piece_transfer(alpha, beta, phi, bound=False):
    """Dimensionless exact transfer matrix of one piece, state order ``[w, psi, V, M]``.

    The bound is entrywise: the same entry formulas evaluated with every term in
    absolute value (the coefficients ``c_k`` summed from absolute series terms) give a
    magnitude ``M_ij``; each entry is in error by at most ``SAFETY 40 u M_ij`` (24 series
    terms and a few operations per entry) plus the series remainder, bounded through the
    growth rate of the majorizing recursion (not through ``||A~||``, which the shear
    term makes large for a nilpotent-like matrix).
    """
    sigma1 = beta + alpha * phi
    sigma0 = -alpha * (1.0 + beta * phi)
    c = _series_coefficients(sigma0, sigma1)
    T = empty(np.shape(alpha) + (4, 4), np.result_type(alpha, beta, phi))
    rows = _rows(*c, alpha, beta, phi, sign=-1.0)
    for i in range(4):
        for j in range(4):
            T[..., _PERM[i], _PERM[j]] = rows[i][j]
    if not bound:
        return T
    aa, ab, af = np.abs(alpha), np.abs(beta), np.abs(phi)
    cm = _series_coefficients(aa * (1.0 + ab * af), ab + aa * af)
    return T, _series_bound(_rows(*cm, aa, ab, af, sign=1.0), aa, ab, af, T.shape)


def _series_bound(mag, aa, ab, af, shape):
    """Entrywise bound ``SAFETY 40 u mag + remainder`` from the entries' magnitudes
    ``mag`` (``[w, psi, M, V]`` rows) and the pieces' ``|alpha|, |beta|, |phi|``."""
    # remainder of the series: its terms are majorized by the recursion with |sigma|,
    # whose growth rate is the largest root r of k^4 - |s1| k^2 - |s0|; the entries of
    # A~^k (k <= 3) are at most a^3 with a = ||A~||_inf
    s0a, s1a = aa * (1.0 + ab * af), ab + aa * af
    r = np.sqrt(0.5 * (s1a + np.sqrt(s1a * s1a + 4.0 * s0a)))
    a = np.maximum.reduce([1.0 + af, 1.0 + ab, aa, np.ones_like(aa)])
    rem = 2.0 * np.maximum(r, 1.0) ** 3 * r**_NSERIES / 6.2e23 * a**3
    E = np.empty(shape)
    for i in range(4):
        for j in range(4):
            E[..., _PERM[i], _PERM[j]] = SAFETY * 40.0 * U * mag[i][j] + rem
    return E


#: the series tables without the leading ``1`` of ``c0`` and ``c1`` (:func:`short_excess`)
_C_EXCESS = _C_TABLE.copy()
_C_EXCESS[0, 0, 0] = 0.0
_C_EXCESS[1, 0, 0] = 0.0


def _excess_coefficients(sigma0, sigma1):
    """``c0 - 1, c1, c2, c3, c1 - 1`` of the series (the leading ones dropped from the
    tables, not subtracted)."""
    P0, P1 = _powers(sigma0, sigma1)
    c = np.einsum("kij,i...,j...->k...", _C_TABLE, P0, P1)
    cm = np.einsum("kij,i...,j...->k...", _C_EXCESS[:2], P0, P1)
    return cm[0], c[1], c[2], c[3], cm[1]


def short_excess(*, EI, kGA, mass_term, rhoI_s2, length, bound=False):
    r"""``T - L(h)`` of one short member (phase at most one, a single series piece), its
    exact transfer matrix ``T`` less the rigid link ``L(h)`` over its length (``[w, psi,
    V, M]``, batch ``(n, 4, 4)``), computed without forming ``T``: the entries of ``T``
    near one or near ``h`` (``c0``, ``c1`` of the series) are summed without their leading
    term, so the difference keeps its relative accuracy (``T - L`` is ``O(alpha)`` and the
    static flexibility). For parallel elements of short members
    (:mod:`flexdyn.tmm.short_parallel`), whose branches must differ by exactly these
    terms. The bound is that of :func:`_piece_transfer` with the magnitudes of the
    difference's own terms.
    """
    EI = np.asarray(EI)
    L = float(length)
    mass_term = np.asarray(mass_term)
    alpha = mass_term * L**4 / EI
    beta = np.broadcast_to(np.asarray(rhoI_s2), mass_term.shape) * L**2 / EI
    kGA = np.asarray(kGA)
    with np.errstate(all="ignore"):
        phi = np.where(np.isfinite(kGA), EI / (np.where(np.isfinite(kGA), kGA, 1.0) * L**2),
                       0.0) * np.ones_like(alpha)
    alpha, beta, phi = np.broadcast_arrays(alpha, beta, phi)
    *c, c1m1 = _excess_coefficients(-alpha * (1.0 + beta * phi), beta + alpha * phi)
    rows = _rows(*c, alpha, beta, phi, sign=-1.0, c1_link=c1m1)
    D = np.empty(alpha.shape + (4, 4), np.result_type(alpha, beta, phi))
    for i in range(4):
        for j in range(4):
            D[..., _PERM[i], _PERM[j]] = rows[i][j]
    S = _scale(L, EI, np.ones_like(alpha))
    D = D * S[..., :, None] / S[..., None, :]
    if not bound:
        return D
    aa, ab, af = np.abs(alpha), np.abs(beta), np.abs(phi)
    *cm, cm1m1 = _excess_coefficients(aa * (1.0 + ab * af), ab + aa * af)
    E = _series_bound(_rows(*cm, aa, ab, af, sign=1.0, c1_link=cm1m1), aa, ab, af, D.shape)
    aS = np.abs(S)
    return D, E * aS[..., :, None] / aS[..., None, :] + 4.0 * SAFETY * U * np.abs(D)


def _scale(h, EI, one):
    """``z = S z~`` for ``z = [w, psi, V, M]``: ``S = diag(h, 1, EI/h^2, EI/h)``."""
    return np.stack([h * one, one, EI / h**2 * one, EI / h * one], axis=-1)


def stiffness_from_uf(T, E=None):
    """Dynamic stiffness ``D`` (forces ``[-f_a; f_b]`` on ``[u_a; u_b]``) from ``T`` in
    ``[u; f]`` order (``(..., 2d, 2d)``); with ``E`` also its error bound.

    ``D_aa = T_uf^-1 T_uu``, ``D_ab = -T_uf^-1``, ``D_ba = T_fu - T_ff T_uf^-1 T_uu``,
    ``D_bb = T_ff T_uf^-1``. Only for well-conditioned (short) pieces: ``T_uf`` is
    inverted.
    """
    d = T.shape[-1] // 2
    Tuu, Tuf = T[..., :d, :d], T[..., :d, d:]
    Tfu, Tff = T[..., d:, :d], T[..., d:, d:]
    if E is None:
        iT = inv2(Tuf) if d == 2 else np.linalg.inv(Tuf)
        iTuu = mul(iT, Tuu)
        D = empty(T.shape, T.dtype)
        D[..., :d, :d] = iTuu
        D[..., :d, d:] = -iT
        D[..., d:, :d] = Tfu - mul(Tff, iTuu)
        D[..., d:, d:] = mul(Tff, iT)
        return D
    Euu, Euf = E[..., :d, :d], E[..., :d, d:]
    Efu, Eff = E[..., d:, :d], E[..., d:, d:]
    iT, EiT = binv(Tuf, Euf)
    iTuu, EiTuu = bmul(iT, EiT, Tuu, Euu)
    X, EX = bmul(Tff, Eff, iTuu, EiTuu)
    Dba, EDba = badd(Tfu, Efu, X, EX, sign=-1.0)
    Dbb, EDbb = bmul(Tff, Eff, iT, EiT)
    D = np.empty(T.shape, T.dtype)
    ED = np.empty(T.shape)
    D[..., :d, :d], ED[..., :d, :d] = iTuu, EiTuu
    D[..., :d, d:], ED[..., :d, d:] = -iT, EiT
    D[..., d:, :d], ED[..., d:, :d] = Dba, EDba
    D[..., d:, d:], ED[..., d:, d:] = Dbb, EDbb
    return D, ED


def daa_from_uf(T, E=None):
    """``D_aa = T_uf^-1 T_uu`` of a short piece (and its bound): a product, no cancellation."""
    d = T.shape[-1] // 2
    Tuu, Tuf = T[..., :d, :d], T[..., :d, d:]
    if E is None:
        iT = inv2(Tuf) if d == 2 else np.linalg.inv(Tuf)
        return mul(iT, Tuu), None
    iT, EiT = binv(Tuf, E[..., :d, d:])
    return bmul(iT, EiT, Tuu, E[..., :d, :d])


def _double(D, count, E=None):
    """Two identical pieces ``[a, m]``, ``[m, b]`` joined (middle node condensed)."""
    Daa, Dab = D[..., 0:2, 0:2], D[..., 0:2, 2:4]
    Dba, Dbb = D[..., 2:4, 0:2], D[..., 2:4, 2:4]
    P = Dbb + Daa
    if E is None:
        Pi = inv2(P)
        out = empty(D.shape, D.dtype)
        DabPi, DbaPi = mul(Dab, Pi), mul(Dba, Pi)
        out[..., 0:2, 0:2] = Daa - mul(DabPi, Dba)
        out[..., 0:2, 2:4] = -mul(DabPi, Dab)
        out[..., 2:4, 0:2] = -mul(DbaPi, Dba)
        out[..., 2:4, 2:4] = Dbb - mul(DbaPi, Dab)
        neg = neg_count_sym2(P) if count else None
        return out, neg, None, None
    # condense the middle node m of [a, m, b]: retained [a, b], pivot at m
    P, EP = badd(Dbb, E[..., 2:4, 2:4], Daa, E[..., 0:2, 0:2])
    neg, ok = inertia_certain(P.real, EP) if count else (None, None)
    n = D.shape[:-2]
    R = np.zeros(n + (4, 4), D.dtype)
    R[..., 0:2, 0:2] = Daa
    R[..., 2:4, 2:4] = Dbb
    ER = np.zeros(n + (4, 4))
    ER[..., 0:2, 0:2] = E[..., 0:2, 0:2]
    ER[..., 2:4, 2:4] = E[..., 2:4, 2:4]
    C = np.concatenate([Dba, Dab], axis=-1)        # coupling of m with [a, b]
    EC = np.concatenate([E[..., 2:4, 0:2], E[..., 0:2, 2:4]], axis=-1)
    out, Eo, _, _ = bschur(R, ER, C, EC, P, EP)
    return out, neg, Eo, ok


def timoshenko_log_det_tuf(*, EI, kGA, mass_term, rhoI_s2, length):
    """``(phase, log|.|)`` of ``det T_uf`` of the member, through the doublings:
    ``D_ab(2h) = -D_ab(h) P^-1 D_ab(h)`` gives ``det D_ab(2h) = det(D_ab(h))^2 / det P``,
    accumulated in logarithms (``det T_uf = 1 / det D_ab``); the piece's value comes
    from its (well-conditioned) transfer matrix."""
    from flexdyn.tmm.small import logabs_det

    mass_term = np.asarray(mass_term)
    rhoI_s2 = np.broadcast_to(np.asarray(rhoI_s2), mass_term.shape)
    EI = np.asarray(EI)
    K, h, alpha, beta, phi = _pieces(EI, np.asarray(kGA), mass_term, rhoI_s2, length, False)
    T = _piece_transfer(alpha, beta, phi)
    ph, la = logabs_det(T[..., :2, 2:])                # det T~_uf of the piece
    ph, la = 1.0 / ph, -la                              # det D~_ab = 1 / det T~_uf
    D = stiffness_from_uf(T)
    for _ in range(K):
        P = D[..., 2:4, 2:4] + D[..., 0:2, 0:2]
        pp, lp = logabs_det(P)
        ph, la = ph * ph / pp, 2.0 * la - lp
        D, _, _, _ = _double(D, False)
    # SI: det D_ab = EI^2 / h^4 det D~_ab
    la_c = np.log(complex(1.0) * EI * EI / h**4) if np.ndim(EI) == 0 else \
        np.log((EI * EI / h**4).astype(complex))
    la = la + la_c.real
    ph = ph * np.exp(1j * la_c.imag)
    # det T_uf = 1 / det D_ab
    ph = 1.0 / ph
    la = -la
    if not np.iscomplexobj(mass_term) and not np.iscomplexobj(EI):
        ph = np.sign(np.real(ph))
    return ph, la


def timoshenko_dynamic_stiffness(*, EI, kGA, mass_term, rhoI_s2, length, count=False,
                                 bound=False):
    """Exact dynamic stiffness (and clamped count) of one uniform Timoshenko member.

    Parameters
    ----------
    EI, kGA : float or ndarray (n,)
        Bending and shear stiffness; may be complex arrays over the batch for
        damping (e.g. ``EI (1 + eta s)``). ``kGA = inf`` gives Euler-Bernoulli.
    mass_term : ndarray (n,)
        ``rhoA s^2`` (plus ``c s`` for viscous damping per length).
    rhoI_s2 : ndarray (n,)
        ``rhoI s^2`` (rotary inertia term).
    length : float
    count : bool
        Also return the number of clamped-clamped natural frequencies below
        ``omega = sqrt(-s2)`` (undamped real path only).
    bound : bool
        Also return an entrywise error bound of ``D`` and (with ``count``) whether the
        count is certain.

    Returns
    -------
    D : ndarray (n, 4, 4)
    J0 : ndarray (n,) of int, only if ``count``
    E, certain : ndarrays, only if ``bound`` (``certain`` only with ``count``)
    """
    mass_term = np.asarray(mass_term)
    rhoI_s2 = np.broadcast_to(np.asarray(rhoI_s2), mass_term.shape)
    EI = np.asarray(EI)
    kGA = np.asarray(kGA)
    # The number of doublings follows the largest |s| of the batch; evaluate batches that
    # span several octaves of |s|^2 in groups, so low frequencies are not computed with
    # needlessly many doublings (each adds rounding).
    mag = np.abs(mass_term)
    if mass_term.ndim == 1 and mass_term.size > 1:
        with np.errstate(divide="ignore"):
            bucket = np.floor(np.log(np.maximum(mag, 1e-300)) / np.log(16.0))
        if bucket.max() - bucket.min() >= 1:
            n = mass_term.shape[0]
            D = np.empty(mass_term.shape + (4, 4), dtype=np.result_type(mass_term, EI, kGA,
                                                                        float))
            J0 = np.zeros(n, dtype=np.int64)
            Eo = np.zeros(mass_term.shape + (4, 4))
            ok = np.ones(n, dtype=bool)
            for b in sorted(set(bucket.tolist())):     # (np.unique imports numpy.ma)
                idx = np.flatnonzero(bucket == b)
                sub = lambda a: a[idx] if np.ndim(a) else a  # noqa: E731
                out = timoshenko_dynamic_stiffness(EI=sub(EI), kGA=sub(kGA),
                                                   mass_term=mass_term[idx],
                                                   rhoI_s2=rhoI_s2[idx], length=length,
                                                   count=count, bound=bound)
                out = out if isinstance(out, tuple) else (out,)
                D[idx] = out[0]
                k = 1
                if count:
                    J0[idx] = out[1]
                    k = 2
                if bound:
                    Eo[idx] = out[k]
                    if count:
                        ok[idx] = out[k + 1]
            res = (D,) + ((J0,) if count else ()) + ((Eo,) + ((ok,) if count else ())
                                                        if bound else ())
            return res if len(res) > 1 else D
    K, h, alpha, beta, phi = _pieces(EI, kGA, mass_term, rhoI_s2, length, count)
    if bound:
        T, ET = _piece_transfer(alpha, beta, phi, bound=True)
        D, E = stiffness_from_uf(T, ET)
    else:
        D, E = stiffness_from_uf(_piece_transfer(alpha, beta, phi)), None
    J0 = np.zeros(mass_term.shape, dtype=np.int64) if count else None
    ok = np.ones(mass_term.shape, dtype=bool)
    for _ in range(K):
        D, neg, E, ok_k = _double(D, count, E)
        if count:
            J0 = 2 * J0 + neg
        if ok_k is not None:
            ok = ok & ok_k
    # back to SI: D = (EI/h) U^-1 D~ U^-1, U = diag(h, 1, h, 1)
    u_inv = np.array([1.0 / h, 1.0, 1.0 / h, 1.0])
    sc = u_inv[:, None] * u_inv[None, :]
    D = D * sc
    D = D * (EI / h)[..., None, None] if np.ndim(EI) else D * (EI / h)
    if bound:
        E = E * sc * (np.abs(EI / h)[..., None, None] if np.ndim(EI) else abs(EI / h))
        E = E + 4.0 * SAFETY * U * np.abs(D)
    res = (D,) + ((J0,) if count else ()) + ((E,) + ((ok,) if count else ()) if bound else ())
    return res if len(res) > 1 else D


def timoshenko_transfer(*, EI, kGA, mass_term, rhoI_s2, length, bound=False):
    """Transfer matrix ``z(L) = T z(0)``, state ``[w, psi, V, M]`` (batch (n, 4, 4)).

    Computed as ``2^K`` exact pieces multiplied together; like every product of
    transfer matrices it is ill-conditioned for long members at high frequency and is
    used for short members (phase below one), mode shapes inside members and tests.
    """
    mass_term = np.asarray(mass_term)
    rhoI_s2 = np.broadcast_to(np.asarray(rhoI_s2), mass_term.shape)
    EI = np.asarray(EI)
    K, h, alpha, beta, phi = _pieces(EI, kGA, mass_term, rhoI_s2, length, False)
    if bound:
        T, E = _piece_transfer(alpha, beta, phi, bound=True)
        for _ in range(K):
            T, E = bmul(T, E, T, E)
    else:
        T = _piece_transfer(alpha, beta, phi)
        for _ in range(K):
            T = mul(T, T)
    S = _scale(h, EI, np.ones_like(alpha))
    T = T * S[..., :, None] / S[..., None, :]
    if bound:
        aS = np.abs(S)
        return T, E * aS[..., :, None] / aS[..., None, :] + 4.0 * SAFETY * U * np.abs(T)
    return T


def short_transfer(*, EI, kGA, mass_term, rhoI_s2, length, bound=False):
    """Transfer matrices of many short members at once (phase at most one: a single
    series piece each, no squaring). All arguments broadcast to ``(m, n)`` (members x
    frequencies), ``length`` to ``(m, 1)``; returns ``(m, n, 4, 4)`` in ``[w, psi, V, M]``."""
    EI = np.asarray(EI)
    L = np.asarray(length, dtype=float)
    alpha = np.asarray(mass_term) * L**4 / EI
    beta = np.asarray(rhoI_s2) * L**2 / EI
    kGA = np.asarray(kGA)
    with np.errstate(all="ignore"):
        phi = np.where(np.isfinite(kGA), EI / (np.where(np.isfinite(kGA), kGA, 1.0) * L**2),
                       0.0) * np.ones_like(alpha)
    alpha, beta, phi = np.broadcast_arrays(alpha, beta, phi)
    out = _piece_transfer(alpha, beta, phi, bound=bound)
    T, E = out if bound else (out, None)
    S = _scale(L, EI, np.ones_like(alpha))
    T = T * S[..., :, None] / S[..., None, :]
    if bound:
        aS = np.abs(S)
        return T, E * aS[..., :, None] / aS[..., None, :] + 4.0 * SAFETY * U * np.abs(T)
    return T


def chain_product(T, E=None):
    """``T[m-1] @ ... @ T[0]`` for a stack ``(m, n, k, k)`` (pairwise tree), with bounds."""
    while T.shape[0] > 1:
        odd = T.shape[0] % 2
        last = T[-1:] if odd else None
        lastE = E[-1:] if (odd and E is not None) else None
        hi, lo = T[1:T.shape[0] - odd:2], T[0:T.shape[0] - odd:2]
        if E is None:
            T = mul(hi, lo)
        else:
            T, E = bmul(hi, E[1:E.shape[0] - odd:2], lo, E[0:E.shape[0] - odd:2])
        if odd:
            T = np.concatenate([T, last], axis=0)
            if E is not None:
                E = np.concatenate([E, lastE], axis=0)
    return (T[0], E[0]) if E is not None else T[0]


def transfer_product(Ts, Es=None):
    """``T[m-1] @ ... @ T[0]`` for a list of batches (left to right along the chain)."""
    T = Ts[0]
    E = Es[0] if Es is not None else None
    for k in range(1, len(Ts)):
        if Es is None:
            T = mul(Ts[k], T)
        else:
            T, E = bmul(Ts[k], Es[k], T, E)
    return (T, E) if Es is not None else T
