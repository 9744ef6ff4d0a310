r"""Exact uniform Timoshenko member (shear deformation and rotary inertia).

Field equations (see :mod:`flexdyn.tmm`)::

    w' = psi + V/kGA,  psi' = M/EI,  M' = rhoI s^2 psi - V,  V' = rhoA s^2 w.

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

The same routine serves Euler-Bernoulli members (``kGA = inf``, ``rhoI = 0``) and is
used in the tests as an independent check of :mod:`flexdyn.tmm.eb`.
"""

from __future__ import annotations

import numpy as np

from flexdyn.tmm.small import empty, inv2, mul, neg_count_sym2

__all__ = ["timoshenko_dynamic_stiffness", "timoshenko_transfer", "doublings_needed",
           "batched_transfer", "chain_product"]

_NSERIES = 24


def _amax(a):
    return float(np.max(np.abs(a))) if np.size(a) else 0.0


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
    EIa = float(abs(EI))
    kGAa = float(abs(kGA))
    K = 0
    while True:
        h = length / 2.0**K
        alpha = mass_abs_max * h**4 / EIa
        beta = rhoI_abs_max * h**2 / EIa
        shear = mass_abs_max * h**2 / kGAa if np.isfinite(kGAa) else 0.0
        ok = alpha <= 1.0 and beta <= 1.0 and shear <= 1.0
        if ok and count:
            ratio = rhoI_abs_max / mass_abs_max if mass_abs_max > 0 else 0.0
            terms = [EIa / (2.0 * (h / np.pi) ** 2 + ratio)]
            if np.isfinite(kGAa):
                terms.append(kGAa / 2.0)
            ok = mass_abs_max < 0.5 * (np.pi / h) ** 2 * min(terms)
        if ok or K >= 60:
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
    phi = (EI / (np.asarray(kGA) * h**2)) * np.ones_like(alpha)
    return K, h, alpha, beta, phi


def _series_coefficients(sigma0, sigma1):
    """``c0..c3`` of ``exp(A) = c0 I + c1 A + c2 A^2 + c3 A^3`` given ``A^4 = s1 A^2 + s0 I``."""
    a0 = np.ones_like(sigma0)
    a1 = np.zeros_like(sigma0)
    a2 = np.zeros_like(sigma0)
    a3 = np.zeros_like(sigma0)
    c0, c1, c2, c3 = a0.copy(), a1.copy(), a2.copy(), a3.copy()
    fact = 1.0
    for n in range(1, _NSERIES):
        a0, a1, a2, a3 = sigma0 * a3, a0, a1 + sigma1 * a3, a2
        fact *= n
        c0 = c0 + a0 / fact
        c1 = c1 + a1 / fact
        c2 = c2 + a2 / fact
        c3 = c3 + a3 / fact
    return c0, c1, c2, c3


def _piece_transfer(alpha, beta, phi):
    """Dimensionless exact transfer matrix of one piece, state order [w, psi, M, V]."""
    sigma1 = beta + alpha * phi
    sigma0 = -alpha * (1.0 + beta * phi)
    c0, c1, c2, c3 = _series_coefficients(sigma0, sigma1)
    T = empty(np.shape(alpha) + (4, 4), np.result_type(alpha, beta, phi))
    ap = alpha * phi
    T[..., 0, 0] = c0 + c2 * ap
    T[..., 0, 1] = c1 + c3 * (ap + beta)
    T[..., 0, 2] = c2
    T[..., 0, 3] = c1 * phi + c3 * (phi * ap - 1.0)
    T[..., 1, 0] = -c3 * alpha
    T[..., 1, 1] = c0 + c2 * beta
    T[..., 1, 2] = c1 + c3 * beta
    T[..., 1, 3] = -c2
    T[..., 2, 0] = -c2 * alpha
    T[..., 2, 1] = c1 * beta + c3 * (beta * beta - alpha)
    T[..., 2, 2] = c0 + c2 * beta
    T[..., 2, 3] = -c1 - c3 * (ap + beta)
    T[..., 3, 0] = c1 * alpha + c3 * alpha * ap
    T[..., 3, 1] = c2 * alpha
    T[..., 3, 2] = c3 * alpha
    T[..., 3, 3] = c0 + c2 * ap
    return T


def stiffness_from_transfer(T):
    """Dynamic stiffness ``D`` (forces ``[-V_a, -M_a, V_b, M_b]``) from ``T`` (``[w, psi, M, V]``).

    Only for well-conditioned (short) pieces: uses the inverse of the ``u``-``f`` block.
    """
    Tuu = T[..., 0:2, 0:2]
    Tuf = T[..., 0:2, [3, 2]]
    Tfu = T[..., [3, 2], 0:2]
    Tff = T[..., [3, 2], :][..., [3, 2]]
    iT = inv2(Tuf)
    D = empty(T.shape, T.dtype)
    iTuu = mul(iT, Tuu)
    D[..., 0:2, 0:2] = iTuu
    D[..., 0:2, 2:4] = -iT
    D[..., 2:4, 0:2] = Tfu - mul(Tff, iTuu)
    D[..., 2:4, 2:4] = mul(Tff, iT)
    return D


def _double(D, count):
    Daa, Dab = D[..., 0:2, 0:2], D[..., 0:2, 2:4]
    Dba, Dbb = D[..., 2:4, 0:2], D[..., 2:4, 2:4]
    P = Dbb + Daa
    Pi = inv2(P)
    out = empty(D.shape, D.dtype)
    DabPi, DbaPi = mul(Dab, Pi), mul(Dba, Pi)
    out[..., 0:2, 0:2] = Daa - mul(DabPi, Dba)
    out[..., 0:2, 2:4] = -mul(DabPi, Dab)
    out[..., 2:4, 0:2] = -mul(DbaPi, Dba)
    out[..., 2:4, 2:4] = Dbb - mul(DbaPi, Dab)
    neg = neg_count_sym2(P) if count else None
    return out, neg


def timoshenko_dynamic_stiffness(*, EI, kGA, mass_term, rhoI_s2, length, count=False):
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

    Returns
    -------
    D : ndarray (n, 4, 4)
    J0 : ndarray (n,) of int, only if ``count``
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
            D = np.empty(mass_term.shape + (4, 4), dtype=np.result_type(mass_term, EI, kGA,
                                                                        float))
            J0 = np.zeros(mass_term.shape, dtype=np.int64)
            for b in np.unique(bucket):
                idx = np.flatnonzero(bucket == b)
                sub = lambda a: a[idx] if np.ndim(a) else a  # noqa: E731
                out = timoshenko_dynamic_stiffness(EI=sub(EI), kGA=sub(kGA),
                                                   mass_term=mass_term[idx],
                                                   rhoI_s2=rhoI_s2[idx], length=length,
                                                   count=count)
                if count:
                    D[idx], J0[idx] = out
                else:
                    D[idx] = out
            return (D, J0) if count else D
    K, h, alpha, beta, phi = _pieces(EI, kGA, mass_term, rhoI_s2, length, count)
    D = stiffness_from_transfer(_piece_transfer(alpha, beta, phi))
    J0 = np.zeros(mass_term.shape, dtype=np.int64) if count else None
    for _ in range(K):
        D, neg = _double(D, count)
        if count:
            J0 = 2 * J0 + neg
    # back to SI: D = (EI/h) U^-1 D~ U^-1, U = diag(h, 1, h, 1)
    u_inv = np.array([1.0 / h, 1.0, 1.0 / h, 1.0])
    D = D * (u_inv[:, None] * u_inv[None, :])
    D = D * (EI / h)[..., None, None] if np.ndim(EI) else D * (EI / h)
    if count:
        return D, J0
    return D


def timoshenko_transfer(*, EI, kGA, mass_term, rhoI_s2, length):
    """Transfer matrix ``z(L) = T z(0)``, state ``[w, psi, M, V]`` (batch (n, 4, 4)).

    Computed as ``2^K`` exact pieces multiplied together; like every product of
    transfer matrices it is ill-conditioned for long members at high frequency and
    is provided for interoperability and tests, not used for eigenvalues.
    """
    mass_term = np.asarray(mass_term)
    rhoI_s2 = np.broadcast_to(np.asarray(rhoI_s2), mass_term.shape)
    EI = np.asarray(EI)
    K, h, alpha, beta, phi = _pieces(EI, kGA, mass_term, rhoI_s2, length, False)
    T = _piece_transfer(alpha, beta, phi)
    for _ in range(K):
        T = mul(T, T)
    # z = S z~ with S = diag(h, 1, EI/h, EI/h^2): T = S T~ S^-1
    one = np.ones_like(alpha)
    S = np.stack([h * one, one, EI / h * one, EI / h**2 * one], axis=-1)
    return T * S[..., :, None] / S[..., None, :]


def batched_transfer(terms, lengths):
    """Transfer matrices of several short members at once.

    Parameters
    ----------
    terms : list of tuples ``(EI, kGA, mass_term, rhoI_s2)``
        Per member, each broadcastable to the batch ``(n,)``.
    lengths : sequence of float

    Returns
    -------
    ndarray (m, n, 4, 4)
    """
    n = max(np.size(t[2]) for t in terms)
    EI = np.stack([np.broadcast_to(np.asarray(t[0]), (n,)) for t in terms])
    kGA = np.stack([np.broadcast_to(np.asarray(t[1]), (n,)) for t in terms])
    mass = np.stack([np.broadcast_to(np.asarray(t[2]), (n,)) for t in terms])
    rot = np.stack([np.broadcast_to(np.asarray(t[3]), (n,)) for t in terms])
    L = np.asarray(lengths, dtype=float)[:, None]
    K = 0
    for j in range(len(terms)):
        K = max(K, doublings_needed(EI=np.min(np.abs(EI[j])), kGA=np.min(np.abs(kGA[j])),
                                    mass_abs_max=_amax(mass[j]), rhoI_abs_max=_amax(rot[j]),
                                    length=float(L[j, 0]), count=False))
    h = L / 2.0**K
    alpha = mass * h**4 / EI
    beta = rot * h**2 / EI
    phi = EI / (kGA * h**2)
    T = _piece_transfer(alpha, beta, phi)
    for _ in range(K):
        T = mul(T, T)
    one = np.ones_like(alpha)
    S = np.stack([h * one, one, EI / h * one, EI / h**2 * one], axis=-1)
    return T * S[..., :, None] / S[..., None, :]


def chain_product(T):
    """``T[m-1] @ ... @ T[1] @ T[0]`` for a stack ``(m, n, 4, 4)`` (pairwise tree)."""
    while T.shape[0] > 1:
        if T.shape[0] % 2:
            last = T[-1:]
            T = np.concatenate([mul(T[1:-1:2], T[0:-1:2]), last], axis=0)
        else:
            T = mul(T[1::2], T[0::2])
    return T[0]
