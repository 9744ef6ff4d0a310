"""Rational operators in ``z`` applied to finite rest-to-rest sequences.

A sequence ``x[k]`` on a grid ``k = 0..n-1`` stands for a signal that is ``0`` before
the grid (the grid starts at rest) and equal to ``x[n-1]`` after it (the grid ends at
rest): exactly the situation of a rest-to-rest reference. ``z`` is the one-step
advance, ``(z x)[k] = x[k+1]``. Polynomials are ascending coefficient arrays.
"""

from __future__ import annotations

import numpy as np
import numpy.polynomial.polynomial as P
from scipy.signal import lfilter, lfilter_zi

__all__ = ["advance", "differences", "apply_rational", "anticausal_inverse",
           "series_coefficients"]


def _extend(x, extra):
    x = np.asarray(x, dtype=float)
    if extra <= 0:
        return x
    return np.concatenate([x, np.full(extra, x[-1])])


def advance(x, *, poly) -> np.ndarray:
    """``poly(z) x``: ``sum_i c_i x[k + i]`` (non-causal FIR; end value held)."""
    c = np.asarray(poly, dtype=float)
    n = len(x)
    xe = _extend(x, c.size)
    if c.size * n > 5_000_000:
        from scipy.signal import fftconvolve

        return fftconvolve(xe, c[::-1], mode="valid")[:n]
    return np.correlate(xe, c, mode="valid")[:n]


def differences(x, *, order: int) -> np.ndarray:
    """``(z - 1)^order x``: forward differences (exact integer coefficients)."""
    out = np.asarray(x, dtype=float)
    n = out.size
    for _ in range(order):
        ext = np.concatenate([out, out[-1:]])
        out = ext[1:n + 1] - ext[:n]
    return out


def apply_rational(x, *, num, den) -> np.ndarray:
    """``(num(z)/den(z)) x`` with the causal (forward-stable) expansion of ``1/den``.

    An improper ratio is split by polynomial division, ``num = q den + r``: the
    polynomial ``q`` acts by advances (preview of ``deg q`` samples), ``r/den`` is a
    strictly proper causal filter started at rest.
    """
    num = np.trim_zeros(np.asarray(num, dtype=float), "b")
    den = np.trim_zeros(np.asarray(den, dtype=float), "b")
    if num.size == 0:
        return np.zeros(len(x))
    qdeg = den.size - 1
    if num.size - 1 >= qdeg:
        q, r = P.polydiv(num, den)
    else:
        q, r = np.zeros(1), num
    out = advance(x, poly=q) if np.any(q) else np.zeros(len(x))
    if qdeg == 0:
        return out
    rr = np.zeros(qdeg + 1)
    rr[:min(r.size, qdeg)] = r[:qdeg]
    # r(z)/den(z) in powers of z^-1: b[m] = r_{q-m}, a[m] = den_{q-m}
    b = rr[::-1]
    a = den[::-1]
    return out + lfilter(b, a, np.asarray(x, dtype=float))


def anticausal_inverse(x, *, poly) -> np.ndarray:
    """``(1/poly(z)) x`` with the anti-causal expansion ``sum_j h_j z^j`` (poly's roots
    outside the unit circle): filtering backwards in time from the steady state at the end.

    In reversed time ``x~[m] = x[-m]`` the operator is causal with transfer
    ``1/sum_i c_i w^-i``, i.e. ``lfilter([1], c)`` (``c`` ascending coefficients).
    """
    c = np.asarray(poly, dtype=float)
    xr = np.asarray(x, dtype=float)[::-1]
    if c.size == 1:
        return np.asarray(x, dtype=float) / c[0]
    zi = lfilter_zi([1.0], c) * xr[0]
    y, _ = lfilter([1.0], c, xr, zi=zi)
    return y[::-1]


def series_coefficients(*, num, den, count: int) -> np.ndarray:
    """First ``count`` coefficients of the power series ``num(z)/den(z) = sum_j h_j z^j``
    about ``z = 0`` (``den(0) != 0``): the anti-causal impulse response."""
    num = np.asarray(num, dtype=float)
    den = np.asarray(den, dtype=float)
    h = np.zeros(count)
    for j in range(count):
        acc = num[j] if j < num.size else 0.0
        m = min(j, den.size - 1)
        if m:
            acc -= den[1:m + 1] @ h[j - 1::-1][:m]
        h[j] = acc / den[0]
    return h
