"""Invariant zeros from the Rosenbrock pencil; zeros on or near the unit circle.

The invariant zeros of ``(A, B, C, D)`` are the finite generalized eigenvalues of the
pencil (Rosenbrock system matrix)::

    [[A, B], [C, D]] - lambda [[I, 0], [0, 0]]

computed with QZ (``scipy.linalg.eig``) after scaling ``B`` and ``C`` to unit norm
(zeros are invariant under input/output scaling). Infinite eigenvalues (``beta ~ 0``)
are the zeros at infinity; their number is the relative degree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["invariant_zeros", "ZeroSplit", "split_zeros", "unit_circle_distance"]


def invariant_zeros(ss, *, infinite_ratio: float = 1e10) -> np.ndarray:
    """Finite invariant zeros of a SISO state-space model (continuous or discrete).

    Parameters
    ----------
    ss : control.StateSpace
    infinite_ratio : float
        Eigenvalues larger than ``infinite_ratio * (1 + max |eig(A)|)`` in modulus (or
        with ``|beta| <= eps |alpha|``) count as infinite.

    Returns
    -------
    ndarray (complex)
        Sorted by real part, then imaginary part; conjugate pairs exact for real models.
    """
    from flexdyn.analysis.modal_model import pencil_zeros

    return pencil_zeros(ss.A, ss.B, ss.C, ss.D, infinite_ratio=infinite_ratio)


def unit_circle_distance(zeros) -> np.ndarray:
    """``| log |zeta| |`` for discrete zeros: 0 on the unit circle."""
    z = np.asarray(zeros, dtype=complex)
    with np.errstate(divide="ignore"):
        return np.abs(np.log(np.abs(z)))


@dataclass(frozen=True)
class ZeroSplit:
    """Zeros of a discrete model split by the unit circle.

    Attributes
    ----------
    stable : ndarray
        ``|zeta| < 1`` beyond the tolerance (go into ``N^s``).
    unstable : ndarray
        ``|zeta| > 1`` beyond the tolerance (go into ``N^u``).
    on_circle : ndarray
        ``| log |zeta| | <= tol``: no stable inverse exists (use the perturbation of eq. 27).
    tol : float
    """

    stable: np.ndarray
    unstable: np.ndarray
    on_circle: np.ndarray
    tol: float

    @property
    def min_unstable_modulus(self) -> float:
        """``min |z_u|`` (inf when there is no unstable zero): sets the pre-action decay."""
        return float(np.min(np.abs(self.unstable))) if self.unstable.size else float("inf")


def split_zeros(zeros, *, tol: float = 1e-6) -> ZeroSplit:
    """Split discrete zeros into stable, unstable and on-(or near-)circle sets.

    Parameters
    ----------
    zeros : array_like (complex)
    tol : float
        A zero with ``| log |zeta| | <= tol`` is treated as lying on the unit circle
        (undamped even-in-s plants give zeros exactly on it; rounding moves them by
        ~1e-12..1e-8).
    """
    z = np.asarray(zeros, dtype=complex)
    d = np.log(np.abs(z)) if z.size else np.zeros(0)
    on = np.abs(d) <= tol
    return ZeroSplit(stable=z[(d < 0) & ~on], unstable=z[(d > 0) & ~on], on_circle=z[on],
                     tol=float(tol))
