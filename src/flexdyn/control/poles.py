"""Pole patterns (Gans 2015, Eq. 7.16)."""

from __future__ import annotations

import numpy as np

from flexdyn.errors import InputError

__all__ = ["butterworth_poles"]


def butterworth_poles(order: int, *, radius: float = 1.0) -> np.ndarray:
    """Butterworth poles :math:`s_i = \\rho\\exp[j(\\pi/2 + i\\pi/(N+1))]`, i = 1…N (Eq. 7.16).

    Complex poles are exact conjugates and, for odd ``N``, the middle pole is exactly
    ``-ρ``. Ordered as in the book (upper half-plane first for i < (N+1)/2).

    Examples
    --------
    >>> np.round(butterworth_poles(3, radius=1.0), 6)
    array([-0.707107+0.707107j, -1.      +0.j      , -0.707107-0.707107j])
    """
    try:
        N = int(order)
    except (TypeError, ValueError):
        raise InputError("expected a positive integer", field="order") from None
    if N != order or N < 1:
        raise InputError(f"expected a positive integer, got {order!r}", field="order")
    rho = float(radius)
    if not np.isfinite(rho) or rho <= 0:
        raise InputError(f"must be positive, got {radius!r}", field="radius")
    i = np.arange(1, N + 1)
    p = rho * np.exp(1j * (np.pi / 2 + i * np.pi / (N + 1)))
    # enforce exact symmetry: p[N-1-i] = conj(p[i]); real middle pole
    for a in range(N // 2):
        p[N - 1 - a] = np.conj(p[a])
    if N % 2:
        p[N // 2] = -rho
    return p
