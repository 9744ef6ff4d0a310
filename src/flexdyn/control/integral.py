"""Integral augmentation (Gans 2015, §8.4.2, Eq. 8.27–8.29).

A new state :math:`x_0` with :math:`\\dot x_0 = c_I^T x - r` (the integral of the output
error) is put FIRST, as in the book: :math:`\\tilde x = [x_0;\\ x]`,
:math:`\\tilde A = [[0, c_I^T], [0, A]]`, :math:`\\tilde B = [[0], [B]]`. A constant
disturbance then leaves an offset in :math:`x_0`, not in the output.
"""

from __future__ import annotations

import numpy as np

from flexdyn.control.controllability import as_system_matrices
from flexdyn.errors import InputError

__all__ = ["augment_integral"]


def augment_integral(A, B, *, c_int) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(A_aug, B_aug)`` with the integral of ``c_int · x`` as the first state.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m) or (n,)
    c_int : array_like, shape (n,)
        Output whose integral is fed back (e.g. ``[1, 0, 0]`` for the position).
    """
    A, B = as_system_matrices(A, B)
    n, m = B.shape
    c = np.asarray(c_int, dtype=float).ravel()
    if c.size != n or not np.all(np.isfinite(c)):
        raise InputError(f"must have {n} finite entries", field="c_int")
    Aa = np.zeros((n + 1, n + 1))
    Aa[0, 1:] = c
    Aa[1:, 1:] = A
    Ba = np.vstack([np.zeros((1, m)), B])
    return Aa, Ba
