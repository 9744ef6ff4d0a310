"""A batch of values of the Laplace variable."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Laplace"]


@dataclass(frozen=True, eq=False)
class Laplace:
    """Values of the Laplace variable ``s`` at which element matrices are evaluated.

    Attributes
    ----------
    s : ndarray, shape (n,)
        Complex values of ``s``.
    s2 : ndarray, shape (n,)
        ``s**2``; a *real* float array when :attr:`real` is true.
    real : bool
        True when ``s = i*omega`` with real ``omega`` and the model is undamped:
        elements then return real symmetric matrices (``s2 = -omega**2``).
    """

    s: np.ndarray
    s2: np.ndarray
    real: bool

    @classmethod
    def from_omega(cls, omega) -> "Laplace":
        """Real path: ``s = i*omega`` (undamped analysis), ``s2 = -omega**2``."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        with np.errstate(over="ignore"):       # beyond 1e154 rad/s: inf, refused downstream
            s2 = -(omega**2)
        return cls(s=1j * omega, s2=s2, real=True)

    @classmethod
    def from_s(cls, s) -> "Laplace":
        """Complex path for arbitrary complex ``s``."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        return cls(s=s, s2=s * s, real=False)

    @property
    def n(self) -> int:
        """Number of values."""
        return self.s.shape[0]

    @property
    def dtype(self):
        """``float`` on the real path, ``complex`` otherwise."""
        return np.float64 if self.real else np.complex128

    def take(self, index) -> "Laplace":
        """Sub-batch."""
        return Laplace(s=self.s[index], s2=self.s2[index], real=self.real)
