r"""Exact uniform rods in extension or torsion (the axial and torsional members of frames).

``(EA u')' = rhoA s^2 u`` (or ``(GJ theta')' = rhoIp s^2 theta``). With
``k^2 = -rhoA s^2 / EA`` and ``x = k L``, forces ``[F_a, F_b]`` applied at the ends
(``F_a = -N(0)``, ``F_b = N(L)``, ``N = EA u'``) on ``[u_a, u_b]``::

    D = (EA / L) [[x cot x, -x csc x], [-x csc x, x cot x]]

(static limit ``EA/L [[1, -1], [-1, 1]]``). For ``|x| < 0.5`` both functions come from
their power series (even in ``x``, no branch choice); otherwise ``k`` is chosen with
``Im k >= 0`` and the trigonometric functions are written with ``t = e^{2 i x}``
(``|t| <= 1``), so nothing overflows for complex ``s``. Clamped-clamped count:
``J0 = ceil(x / pi) - 1`` natural frequencies strictly below ``omega`` (``x`` real).
"""

from __future__ import annotations

import numpy as np

from flexdyn.tmm.small import empty

__all__ = ["rod_dynamic_stiffness", "rod_clamped_count", "rod_transfer"]

# x cot x and x csc x as series in x^2
_XCOT = np.array([1.0, -1 / 3, -1 / 45, -2 / 945, -1 / 4725, -2 / 93555, -1382 / 638512875,
                  -4 / 18243225])
_XCSC = np.array([1.0, 1 / 6, 7 / 360, 31 / 15120, 127 / 604800, 73 / 3421440,
                  1414477 / 653837184000, 8191 / 37362124800])


def _xcot_xcsc(x2):
    x2 = np.asarray(x2)
    small = np.abs(x2) < 0.25
    cot = np.empty(x2.shape, dtype=np.result_type(x2, float))
    csc = np.empty_like(cot)
    if np.any(small):
        z = x2[small]
        cot[small] = np.polyval(_XCOT[::-1], z)
        csc[small] = np.polyval(_XCSC[::-1], z)
    big = ~small
    if np.any(big):
        z = x2[big]
        if np.iscomplexobj(cot):
            x = np.sqrt(z.astype(complex))
            x = np.where(x.imag < 0, -x, x)
            t = np.exp(2j * x)
            cot[big] = x * 1j * (t + 1) / (t - 1)
            csc[big] = x * 2j * np.exp(1j * x) / (t - 1)
        else:
            neg = z < 0
            out_c = np.empty(z.shape)
            out_s = np.empty(z.shape)
            if np.any(~neg):
                x = np.sqrt(z[~neg])
                out_c[~neg] = x * np.cos(x) / np.sin(x)
                out_s[~neg] = x / np.sin(x)
            if np.any(neg):
                # imaginary x = i y: x cot x = y coth y, x csc x = y csch y (scaled)
                y = np.sqrt(-z[neg])
                e = np.exp(-2 * y)
                out_c[neg] = y * (1 + e) / (1 - e)
                out_s[neg] = y * 2 * np.exp(-y) / (1 - e)
            cot[big], csc[big] = out_c, out_s
    return cot, csc


def rod_dynamic_stiffness(*, EA, mass_term, length):
    """Batched 2x2 dynamic stiffness of uniform rods; ``mass_term = rhoA s^2`` (+ ``c s``)."""
    L = float(length)
    x2 = -np.asarray(mass_term) * L * L / np.asarray(EA)
    if not np.iscomplexobj(x2):
        x2 = x2.astype(float)
    cot, csc = _xcot_xcsc(x2)
    k = np.asarray(EA) / L
    D = empty(np.shape(x2) + (2, 2), np.result_type(cot, k))
    D[..., 0, 0] = k * cot
    D[..., 1, 1] = k * cot
    D[..., 0, 1] = -k * csc
    D[..., 1, 0] = -k * csc
    return D


def rod_clamped_count(*, EA, rho, length, omega):
    """Clamped-clamped natural frequencies strictly below ``omega``: ``ceil(x/pi) - 1``."""
    x = float(length) * np.asarray(omega, dtype=float) * np.sqrt(rho / EA)
    return np.maximum(np.ceil(x / np.pi) - 1, 0).astype(np.int64)


def rod_transfer(*, EA, mass_term, length):
    """Transfer matrix ``[u, N](L) = T [u, N](0)`` (moderate ``x``; for tests and modes)."""
    L = float(length)
    k2 = -np.asarray(mass_term) / np.asarray(EA)
    k = np.sqrt(np.asarray(k2, dtype=complex))
    c = np.cos(k * L)
    with np.errstate(invalid="ignore", divide="ignore"):
        sk = np.where(np.abs(k) > 0, np.sin(k * L) / np.where(np.abs(k) > 0, k, 1), L)
    T = np.empty(np.shape(k) + (2, 2), dtype=complex)
    T[..., 0, 0] = c
    T[..., 0, 1] = sk / EA
    T[..., 1, 0] = -EA * k * k * sk
    T[..., 1, 1] = c
    if not np.iscomplexobj(mass_term):
        T = T.real
    return T
