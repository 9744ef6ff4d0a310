r"""Exact Euler-Bernoulli member: exponent-scaled dynamic stiffness and clamped count.

For a uniform member of length ``L``, ``EI w'''' + rhoA s^2 w = 0``. With
``mu = lambda^4 = -rhoA s^2 L^4 / EI`` and ``c, s, C, S = cos, sin, cosh, sinh`` of
``lambda``, the dynamic stiffness (forces ``[-V_a, -M_a, V_b, M_b]`` on
``[w_a, psi_a, w_b, psi_b]``, see :mod:`flexdyn.tmm`) is, with
``delta = 1 - c C`` (Banerjee 1997; Williams & Wittrick 1970)::

    D11 = D33 =  EI/L^3 lambda^3 (cS + sC) / delta
    D12 = -D34 = EI/L^2 lambda^2 sS / delta
    D13 =       -EI/L^3 lambda^3 (S + s) / delta
    D14 = -D23 = EI/L^2 lambda^2 (C - c) / delta
    D22 = D44 =  EI/L   lambda (sC - cS) / delta
    D24 =        EI/L   lambda (S - s) / delta

which tends to the static stiffness ``EI/L^3 [[12, 6L, -12, 6L], ...]`` as
``lambda -> 0``.

Numerics. Two regimes, both with full relative accuracy:

* ``|lambda| <= 1.5``: every entry is a ratio of power series in ``mu`` (no
  cancellation, no branch of the fourth root needed).
* ``|lambda| > 1.5``: ``lambda`` is the fourth root with ``|arg| <= pi/4`` and every
  numerator and ``delta`` is multiplied by ``2 e^{-lambda} e^{-|Im lambda|}``, so
  nothing overflows for any length or frequency (the plain product of transfer
  matrices loses every digit past about the tenth cantilever mode).

The clamped-clamped count (number of clamped-clamped natural frequencies below
``omega``) is ``J0 = j - (1 - (-1)^j sgn(1 - cos(lambda) cosh(lambda))) / 2`` with
``j = floor(lambda / pi)`` (Williams & Wittrick 1970, the "J0" of their algorithm).
"""

from __future__ import annotations

from math import factorial

import numpy as np

from flexdyn.tmm.small import empty

__all__ = ["eb_stiffness_normalized", "eb_dynamic_stiffness", "eb_clamped_count",
           "eb_log_det_tuf",
           "eb_clamped_frequency_bound"]

_NTERMS = 10
_SERIES_LIMIT = 1.5  # |lambda| below which power series are used


def _coef(f):
    return np.array([f(k) for k in range(_NTERMS)], dtype=float)


# Power-series coefficients in mu = lambda^4 (each numerator divided by its lowest
# power of lambda so that all are series in mu):
_DELTA = _coef(lambda k: -((-4.0) ** (k + 1)) / factorial(4 * k + 4))          # delta / mu
_CS_P_SC = _coef(lambda k: (-1) ** k * 2.0 ** (2 * k + 1) / factorial(4 * k + 1))  # /lambda
_SC_M_CS = _coef(lambda k: (-1) ** k * 2.0 ** (2 * k + 2) / factorial(4 * k + 3))  # /lambda^3
_S_S = _coef(lambda k: (-1) ** k * 2.0 ** (2 * k + 1) / factorial(4 * k + 2))      # /lambda^2
_SH_P_S = _coef(lambda k: 2.0 / factorial(4 * k + 1))                               # /lambda
_SH_M_S = _coef(lambda k: 2.0 / factorial(4 * k + 3))                               # /lambda^3
_CH_M_C = _coef(lambda k: 2.0 / factorial(4 * k + 2))                               # /lambda^2


_SERIES = np.stack([_DELTA, _CS_P_SC, _S_S, _SH_P_S, _CH_M_C, _SC_M_CS, _SH_M_S])


def _series_all(mu):
    """All seven power series at once: ``_SERIES @ [mu^0 .. mu^9]``."""
    P = np.empty((_NTERMS,) + mu.shape, dtype=mu.dtype)
    P[0] = 1.0
    for k in range(1, _NTERMS):
        np.multiply(P[k - 1], mu, out=P[k])
    return _SERIES @ P


def eb_stiffness_normalized(mu, *, bound: bool = False):
    """Dimensionless entries ``(d11, d12, d13, d14, d22, d24)`` for ``mu = lambda^4``.

    ``D11 = EI/L^3 d11``, ``D12 = EI/L^2 d12``, ``D13 = EI/L^3 d13``,
    ``D14 = EI/L^2 d14``, ``D22 = EI/L d22``, ``D24 = EI/L d24``.

    Parameters
    ----------
    mu : ndarray (real or complex)
        ``-rhoA s^2 L^4 / EI``; positive real for undamped harmonic motion.
    bound : bool
        Also return entrywise rounding-error bounds (same tuple layout) of the entries
        *at the computed* ``lambda``. Every numerator and the denominator ``delta`` are sums
        of products of factors whose errors are bounded by ``eps * m`` (``m`` a magnitude
        of the factor; ``eps = SAFETY 8 u`` for the closed form, ``SAFETY 40 u`` for the
        series), so an entry ``l^p N / delta`` is in error by at most
        ``|l^p| eps (M_N + |N / delta| M_delta) / |delta|`` (see :mod:`flexdyn.tmm.bounds`).
        Near a clamped-clamped frequency ``delta -> 0`` and the bound grows, honestly.
        The rounding of ``lambda`` itself (a few ulps, which the trigonometric functions
        would amplify by ``lambda``) is *not* a forward error: the matrix at the computed
        ``lambda`` is the exact matrix of the member with its mass per length changed by
        a few ulps, and :mod:`flexdyn.analysis.frequencies` widens every enclosure by the
        eigenvalue shift such perturbations can cause.
    """
    from flexdyn.tmm.bounds import SAFETY, U

    mu = np.asarray(mu)
    real = not np.iscomplexobj(mu)
    out_dtype = np.float64 if real else np.complex128
    d = [np.empty(mu.shape, dtype=out_dtype) for _ in range(6)]
    err = [np.empty(mu.shape) for _ in range(6)] if bound else None
    small = np.abs(mu) <= _SERIES_LIMIT**4
    all_small, any_small = bool(np.all(small)), bool(np.any(small))
    if all_small:
        small = Ellipsis
    if any_small:
        m = np.ravel(mu[small])
        ser = _series_all(m)
        den = ser[0]                                             # delta / mu
        shape = mu[small].shape
        vals = (ser[1], ser[2], -ser[3], ser[4], ser[5], ser[6])
        for k in range(6):
            d[k][small] = (vals[k] / den).reshape(shape)
        if bound:
            mag = _series_abs(np.abs(m))
            eps = SAFETY * 40.0 * U
            aden = np.abs(den)
            for k, idx in enumerate((1, 2, 3, 4, 5, 6)):
                v = vals[k] / den
                err[k][small] = (eps * (mag[idx] + np.abs(v) * mag[0]) / aden).reshape(shape)
    if not all_small:
        big = Ellipsis if not any_small else ~small
        m = mu[big]
        if real and np.any(m < 0):
            lam = (m.astype(complex)) ** 0.25
        else:
            lam = m ** 0.25  # principal root: |arg lambda| <= pi/4
        E = np.exp(-lam)
        E2 = E * E
        if np.iscomplexobj(lam):
            tau = np.exp(-np.abs(lam.imag))
        else:
            tau = np.ones_like(lam)
        ct = np.cos(lam) * tau
        st = np.sin(lam) * tau
        den = 2.0 * E * tau - ct * (1.0 + E2)
        one_p, one_m = 1.0 + E2, 1.0 - E2
        l1, l2, l3 = lam, lam * lam, lam * lam * lam
        nums = (
            (l3, ct * one_m + st * one_p),
            (l2, st * one_m),
            (-l3, one_m * tau + 2.0 * E * st),
            (l2, one_p * tau - 2.0 * E * ct),
            (l1, st * one_p - ct * one_m),
            (l1, one_m * tau - 2.0 * E * st),
        )
        for k in range(6):
            v = nums[k][0] * nums[k][1] / den
            d[k][big] = v.real if (real and np.iscomplexobj(v)) else v
        if bound:
            alam = np.abs(lam)
            eps = SAFETY * 8.0 * U
            mE, mcs, m1 = np.abs(E), np.abs(ct) + np.abs(st), 1.0 + np.abs(E2)
            mtau = np.abs(tau)
            m_tau1 = 2.0 * m1 * mtau + 4.0 * mE * mcs
            mags = (4.0 * mcs * m1, 2.0 * mcs * m1, m_tau1, m_tau1, 4.0 * mcs * m1, m_tau1)
            m_den = 4.0 * mE * mtau + 2.0 * mcs * m1
            aden = np.abs(den)
            for k in range(6):
                p = np.abs(nums[k][0])
                N = nums[k][1]
                err[k][big] = p * eps * (mags[k] + np.abs(N / den) * m_den) / aden + \
                    eps * np.abs(nums[k][0] * N / den)
    if bound:
        return tuple(d), tuple(err)
    return tuple(d)


def _series_abs(amu):
    """The seven series with absolute coefficients at ``|mu|`` (magnitudes for bounds)."""
    P = np.empty((_NTERMS,) + amu.shape)
    P[0] = 1.0
    for k in range(1, _NTERMS):
        np.multiply(P[k - 1], amu, out=P[k])
    return np.abs(_SERIES) @ P


def eb_dynamic_stiffness(*, EI, mass_term, length, bound: bool = False):
    """Batched exact dynamic stiffness of Euler-Bernoulli members.

    Parameters
    ----------
    EI : array_like
        Bending stiffness; may be complex and frequency dependent (Kelvin-Voigt
        ``EI (1 + eta s)``).
    mass_term : array_like
        ``rhoA s^2`` (plus ``c s`` for viscous damping per length); real
        ``-rhoA omega^2`` on the undamped path.
    length : array_like
        Member length.
    bound : bool
        Also return an entrywise rounding-error bound of ``D`` (real array).
    All three broadcast to the output batch shape.

    Returns
    -------
    ndarray, shape ``broadcast(EI, rhoA, length, s2).shape + (4, 4)``
        Symmetric dynamic stiffness, real when all inputs are real.
    """
    from flexdyn.tmm.bounds import U

    EI = np.asarray(EI)
    L = np.asarray(length, dtype=float)
    mu = -np.asarray(mass_term) * L**4 / EI
    out = eb_stiffness_normalized(mu, bound=bound)
    (d11, d12, d13, d14, d22, d24), errs = (out if bound else (out, None))
    k3, k2, k1 = EI / L**3, EI / L**2, EI / L
    shape = mu.shape
    D = empty(shape + (4, 4), np.result_type(d11, k1))
    a, b, c, e, f, g = k3 * d11, k2 * d12, k3 * d13, k2 * d14, k1 * d22, k1 * d24
    _place(D, (a, b, c, e, f, g))
    if not bound:
        return D
    kk = (np.abs(k3), np.abs(k2), np.abs(k3), np.abs(k2), np.abs(k1), np.abs(k1))
    vals = (a, b, c, e, f, g)
    ev = tuple(kk[i] * errs[i] + 8.0 * U * np.abs(vals[i]) for i in range(6))
    E = np.empty(shape + (4, 4))
    _place(E, ev, sign=False)
    return D, E


def _place(D, vals, sign=True):
    """Fill the symmetric 4x4 pattern of the member from its six distinct entries."""
    a, b, c, e, f, g = vals
    s = -1.0 if sign else 1.0
    D[..., 0, 0] = a
    D[..., 0, 1] = b
    D[..., 0, 2] = c
    D[..., 0, 3] = e
    D[..., 1, 1] = f
    D[..., 1, 2] = s * e
    D[..., 1, 3] = g
    D[..., 2, 2] = a
    D[..., 2, 3] = s * b
    D[..., 3, 3] = f
    for i in range(4):
        for j in range(i):
            D[..., i, j] = D[..., j, i]


def eb_log_det_tuf(*, EI, mass_term, length):
    """``(phase, log|.|)`` of ``det T_uf`` of Euler-Bernoulli members, stably.

    The transfer matrix's force-to-displacement block is
    ``T_uf = (1/EI) [[-c3, c2], [-c2, c1]]`` with the Krylov functions
    ``c1 = (S + s)/(2 beta)``, ``c2 = (C - c)/(2 beta^2)``, ``c3 = (S - s)/(2 beta^3)``, so
    ``det T_uf = (1 - cos(lambda) cosh(lambda)) L^4 / (2 lambda^4 EI^2)`` -- the
    clamped-clamped frequency function, which grows like ``e^lambda``: it is evaluated from
    the exponent-scaled denominator ``delta~ = 2 e^-lambda tau - cos(lambda) tau (1 +
    e^-2 lambda)`` as ``e^lambda delta~ / (2 tau)`` in logarithms (the power series of
    ``delta / mu`` for ``|lambda| <= 1.5``). ``det D_ab = 1 / det T_uf`` removes the
    member's poles from the characteristic function.
    """
    EI = np.asarray(EI)
    L = np.asarray(length, dtype=float)
    mu = -np.asarray(mass_term) * L**4 / EI
    mu = np.asarray(mu)
    real = not np.iscomplexobj(mu)
    shape = mu.shape
    out = np.empty(shape, dtype=complex)
    small = np.abs(mu) <= _SERIES_LIMIT**4
    if np.any(small):
        ser = _series_all(np.ravel(mu[small]))[0]            # delta / mu
        out[small] = np.log((ser / 2.0).astype(complex)).reshape(mu[small].shape)
    # (det = delta L^4 / (2 lambda^4 EI^2); both branches include the 1/2)
    big = ~small
    if np.any(big):
        m = mu[big].astype(complex)
        lam = m ** 0.25
        E = np.exp(-lam)
        tau = np.exp(-np.abs(lam.imag))
        den = 2.0 * E * tau - np.cos(lam) * tau * (1.0 + E * E)
        # delta / mu = e^lambda den / (2 tau lambda^4)
        out[big] = lam + np.log(den) - np.log(4.0 * tau) - 4.0 * np.log(lam)
    la_c = out + np.log((L**4 / (EI * EI)).astype(complex) if np.iscomplexobj(EI) else
                        complex(1.0) * L**4 / (EI * EI))
    la = la_c.real
    ph = np.exp(1j * la_c.imag)
    if real and not np.iscomplexobj(EI):
        ph = np.sign(ph.real)
    return ph, la


#: first root of ``cos(lambda) cosh(lambda) = 1`` (the first clamped-clamped frequency)
LAMBDA_1 = 4.730040744862704


def eb_clamped_count(*, EI, rhoA, length, omega, certain: bool = False):
    """Number of clamped-clamped natural frequencies strictly below ``omega``.

    ``J0 = j - (1 - (-1)^j sgn(1 - cos(lambda) cosh(lambda)))/2``, ``j = floor(lambda/pi)``,
    ``lambda = L (rhoA omega^2 / EI)^(1/4)`` (Williams & Wittrick 1970). The sign is
    evaluated in the exponent-scaled form ``2 e^-lambda - cos(lambda)(1 + e^-2lambda)``
    (the formula is continuous where ``j`` jumps). With ``certain`` also return whether
    that sign is certain under the rounding of ``lambda`` (see
    :func:`eb_stiffness_normalized`).

    Below the first clamped-clamped root ``lambda_1 = 4.730040744862704`` the count is
    zero, certainly (with a relative margin of ``1e-12`` for the rounding of ``lambda``):
    there the sign's expression cancels (``1 - cos cosh ~ -lambda^4 / 6``), and a member of
    1e-4 of the chain below a few rad/s got ``J0 = -1``, flagged uncertain -- a count
    uncertain at every low frequency, so its chain was refused.
    """
    from flexdyn.tmm.bounds import SAFETY, U

    lam = np.asarray(length, dtype=float) * (np.asarray(rhoA) * np.asarray(omega, dtype=float) ** 2
                                             / np.asarray(EI)) ** 0.25
    lam = np.asarray(lam, dtype=float)
    j = np.floor(lam / np.pi).astype(np.int64)
    E = np.exp(-lam)
    val = 2.0 * E - np.cos(lam) * (1.0 + E * E)
    sgn = np.sign(val)
    parity = np.where(j % 2 == 0, 1.0, -1.0)
    J0 = (j - (1.0 - parity * sgn) / 2.0).astype(np.int64)
    below = lam < LAMBDA_1 * (1.0 - 1e-12)
    J0 = np.where(below, 0, J0).astype(np.int64)
    if not certain:
        return J0
    eps = SAFETY * 8.0 * U
    ok = below | (np.abs(val) > eps * (4.0 * E + 2.0 * (1.0 + E * E)))
    return J0, ok


def eb_clamped_frequency_bound(*, EI, rhoA, length):
    """First clamped-clamped natural frequency ``(4.730040744862704 / L)^2 sqrt(EI/rhoA)``."""
    return (LAMBDA_1 / np.asarray(length, dtype=float)) ** 2 * np.sqrt(
        np.asarray(EI) / np.asarray(rhoA))
