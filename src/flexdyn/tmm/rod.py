r"""Exact uniform rods in extension or torsion (the axial and torsional fields of members).

``(EA u')' = rhoA s^2 u`` (or ``(GJ theta')' = rhoIp s^2 theta``). With
``x^2 = -rhoA s^2 L^2 / EA``, forces ``[F_a, F_b]`` applied at the ends
(``F_a = -N(0)``, ``F_b = N(L)``, ``N = EA u'``) on ``[u_a, u_b]``::

    D = (EA / L) [[x cot x, -x csc x], [-x csc x, x cot x]]

(static limit ``EA/L [[1, -1], [-1, 1]]``). For ``|x| <= 1`` both functions come from
their power series in ``x^2`` (even in ``x``, no branch choice; 20 terms, remainder below
``(1/pi^2)^20``); otherwise ``x`` is chosen with ``Im x >= 0`` and the trigonometric
functions are written with ``t = e^{2 i x}`` (``|t| <= 1``), so nothing overflows for
complex ``s``. Clamped-clamped count: ``J0 = ceil(x / pi) - 1`` natural frequencies
strictly below ``omega`` (``x`` real). The transfer matrix of ``[u, N]`` (short rods,
grouped by the sweep) is summed from the series of ``cos x`` and ``sin x / x`` in ``x^2``.

With ``bound=True`` entrywise error bounds follow the rules of :mod:`flexdyn.tmm.bounds`:
``eps = SAFETY 8 u`` on every factor of the closed form, ``SAFETY 40 u`` on the series,
divided by the magnitude of the denominator (``sin x``), so that near a clamped-clamped
frequency the bound grows honestly. They hold at the computed ``x``; its own rounding is
a perturbation of the rod's inertia by a few ulps (see :mod:`flexdyn.tmm.eb`).
"""

from __future__ import annotations

import numpy as np
from math import factorial

from flexdyn.tmm.bounds import SAFETY, U
from flexdyn.tmm.small import empty

__all__ = ["rod_dynamic_stiffness", "rod_clamped_count", "rod_transfer", "rod_log_det_tuf"]

_NT = 20
_SERIES_X2 = 1.0     # |x|^2 below which the series are used


# Bernoulli numbers: x cot x = sum (-1)^k 2^(2k) B_2k x^(2k) / (2k)!,
# x csc x = sum (-1)^(k+1) 2 (2^(2k-1) - 1) B_2k x^(2k) / (2k)!
def _bernoulli(n):
    from fractions import Fraction as F

    B = [F(0)] * (n + 1)
    B[0] = F(1)
    for m in range(1, n + 1):
        B[m] = -sum(F(factorial(m), factorial(k) * factorial(m + 1 - k)) * B[k]
                    for k in range(m))
    return B


def _coefficients():
    from fractions import Fraction as F

    B = _bernoulli(2 * _NT)
    cot, csc = [], []
    for k in range(_NT):
        b = B[2 * k]
        cot.append(float((-1) ** k * F(2) ** (2 * k) * b / factorial(2 * k)))
        if k == 0:
            csc.append(1.0)
        else:
            csc.append(float((-1) ** (k + 1) * 2 * (F(2) ** (2 * k - 1) - 1) * b
                             / factorial(2 * k)))
    return np.array(cot), np.array(csc)


_XCOT, _XCSC = _coefficients()
_COS = np.array([(-1.0) ** k / factorial(2 * k) for k in range(_NT)])       # cos x
_SINC = np.array([(-1.0) ** k / factorial(2 * k + 1) for k in range(_NT)])  # sin x / x


def _poly(coef, z):
    out = np.zeros_like(z) + coef[-1]
    for c in coef[-2::-1]:
        out = out * z + c
    return out


def _xcot_xcsc(x2, bound=False):
    """``(x cot x, x csc x)`` for an array of ``x^2`` (and their error bounds)."""
    x2 = np.asarray(x2)
    small = np.abs(x2) <= _SERIES_X2
    cot = np.empty(x2.shape, dtype=np.result_type(x2, float))
    csc = np.empty_like(cot)
    ec = np.zeros(x2.shape)
    es = np.zeros(x2.shape)
    if np.any(small):
        z = x2[small]
        cot[small] = _poly(_XCOT, z)
        csc[small] = _poly(_XCSC, z)
        if bound:
            az = np.abs(z)
            eps = SAFETY * 40.0 * U
            ec[small] = eps * _poly(np.abs(_XCOT), az)
            es[small] = eps * _poly(np.abs(_XCSC), az)
    big = ~small
    if np.any(big):
        z = x2[big]
        if np.iscomplexobj(cot):
            x = np.sqrt(z.astype(complex))
            x = np.where(x.imag < 0, -x, x)
            t = np.exp(2j * x)
            e1 = np.exp(1j * x)
            den = t - 1
            cot[big] = x * 1j * (t + 1) / den
            csc[big] = x * 2j * e1 / den
            if bound:
                ax = np.abs(x)
                eps = SAFETY * 8.0 * U
                md = np.abs(t) + 1.0
                ad = np.abs(den)
                ec[big] = eps * ax * (np.abs(t) + 1.0 + np.abs((t + 1) / den) * md) / ad
                es[big] = eps * ax * (2.0 * np.abs(e1) + np.abs(2.0 * e1 / den) * md) / ad
        else:
            neg = z < 0
            out_c = np.empty(z.shape)
            out_s = np.empty(z.shape)
            err_c = np.zeros(z.shape)
            err_s = np.zeros(z.shape)
            if np.any(~neg):
                x = np.sqrt(z[~neg])
                sx, cx = np.sin(x), np.cos(x)
                out_c[~neg] = x * cx / sx
                out_s[~neg] = x / sx
                if bound:
                    eps = SAFETY * 8.0 * U
                    err_c[~neg] = eps * x * (1.0 + np.abs(cx / sx)) / np.abs(sx)
                    err_s[~neg] = eps * x * (1.0 + 1.0 / np.abs(sx)) / np.abs(sx)
            if np.any(neg):
                # imaginary x = i y: x cot x = y coth y, x csc x = y csch y (scaled)
                y = np.sqrt(-z[neg])
                e = np.exp(-2 * y)
                out_c[neg] = y * (1 + e) / (1 - e)
                out_s[neg] = y * 2 * np.exp(-y) / (1 - e)
                if bound:
                    eps = SAFETY * 8.0 * U
                    err_c[neg] = eps * np.abs(out_c[neg]) * 4.0
                    err_s[neg] = eps * np.abs(out_s[neg]) * 4.0
            cot[big], csc[big] = out_c, out_s
            ec[big], es[big] = err_c, err_s
    if bound:
        return cot, csc, ec, es
    return cot, csc


def rod_dynamic_stiffness(*, EA, mass_term, length, bound=False):
    """Batched 2x2 dynamic stiffness of uniform rods; ``mass_term = rhoA s^2`` (+ ``c s``)."""
    L = float(length)
    x2 = -np.asarray(mass_term) * L * L / np.asarray(EA)
    if not np.iscomplexobj(x2):
        x2 = x2.astype(float)
    out = _xcot_xcsc(x2, bound=bound)
    cot, csc = out[0], out[1]
    k = np.asarray(EA) / L
    D = empty(np.shape(x2) + (2, 2), np.result_type(cot, k))
    D[..., 0, 0] = k * cot
    D[..., 1, 1] = k * cot
    D[..., 0, 1] = -k * csc
    D[..., 1, 0] = -k * csc
    if not bound:
        return D
    ak = np.abs(k)
    E = np.empty(np.shape(x2) + (2, 2))
    E[..., 0, 0] = E[..., 1, 1] = ak * out[2] + 4 * U * np.abs(D[..., 0, 0])
    E[..., 0, 1] = E[..., 1, 0] = ak * out[3] + 4 * U * np.abs(D[..., 0, 1])
    return D, E


def rod_log_det_tuf(*, EA, mass_term, length):
    """``(phase, log|.|)`` of ``T_uf = L sin(x) / (x EA)`` (stable for complex ``x``:
    ``sin x = e^-ix (e^2ix - 1) / 2i`` with ``Im x >= 0``; series of ``sin x / x`` for
    ``|x| <= 1``)."""
    L = float(length)
    EA = np.asarray(EA)
    x2 = -np.asarray(mass_term) * L * L / EA
    x2 = np.asarray(x2, dtype=complex)
    out = np.empty(x2.shape, dtype=complex)
    small = np.abs(x2) <= _SERIES_X2
    if np.any(small):
        out[small] = np.log(_poly(_SINC, x2[small]))
    big = ~small
    if np.any(big):
        x = np.sqrt(x2[big])
        x = np.where(x.imag < 0, -x, x)
        t = np.exp(2j * x)
        out[big] = -1j * x + np.log((t - 1.0) / 2j) - np.log(x)
    la_c = out + np.log(complex(1.0) * L / EA)
    ph = np.exp(1j * la_c.imag)
    if not np.iscomplexobj(mass_term) and not np.iscomplexobj(EA):
        ph = np.sign(ph.real)
    return ph, la_c.real


def rod_clamped_count(*, EA, rho, length, omega, certain=False):
    """Clamped-clamped natural frequencies strictly below ``omega``: ``ceil(x/pi) - 1``.

    With ``certain``, also whether ``x`` is farther than its rounding from a multiple of
    ``pi`` (where the count jumps).
    """
    x = float(length) * np.asarray(omega, dtype=float) * np.sqrt(rho / EA)
    J = np.maximum(np.ceil(x / np.pi) - 1, 0).astype(np.int64)
    if not certain:
        return J
    r = np.abs(x - np.pi * np.round(x / np.pi))
    ok = (r > SAFETY * 8.0 * U * np.maximum(x, 1.0)) | (x < 1.0)
    return J, ok


def rod_transfer(*, EA, mass_term, length, bound=False):
    """Transfer matrix ``[u, N](L) = T [u, N](0)`` of a short rod (series; ``|x| <= 1``).

    ``T = [[cos x, L sinc x / EA], [-EA x^2 sinc x / L, cos x]]`` with ``x^2 = -m L^2/EA``
    (``cos`` and ``sinc`` as series in ``x^2``, exact for any complex ``x^2``).
    """
    L = np.asarray(length, dtype=float)
    EA = np.asarray(EA)
    x2 = -np.asarray(mass_term) * L * L / EA
    c = _poly(_COS, x2)
    sn = _poly(_SINC, x2)
    T = empty(np.shape(x2) + (2, 2), np.result_type(c, EA))
    T[..., 0, 0] = c
    T[..., 1, 1] = c
    T[..., 0, 1] = L * sn / EA
    T[..., 1, 0] = -EA * x2 * sn / L
    if not bound:
        return T
    ax = np.abs(x2)
    cm = _poly(np.abs(_COS), ax)            # magnitudes: every series term added
    sm = _poly(np.abs(_SINC), ax)
    eps = SAFETY * 40.0 * U
    rem = ax**_NT / 1e30
    E = np.empty(T.shape)
    E[..., 0, 0] = E[..., 1, 1] = eps * cm + rem
    E[..., 0, 1] = (eps * sm + rem) * np.abs(L / EA)
    E[..., 1, 0] = (eps * sm + rem) * np.abs(EA * x2 / L)
    return T, E
