"""Full-order observers and the combined controller–observer system (Gans 2015, Ch. 9).

Observer (Eq. 9.2, 9.4): :math:`\\dot{\\hat x} = (A - kc^T)\\hat x + bu + ky`; its gain comes
from pole placement on the dual pair :math:`(A^T, c)` (Eq. 9.6b). With :math:`u = -g^T\\hat x`
the closed loop in :math:`[x;\\ \\hat x]` is (Eq. 9.15)

.. math::
    \\begin{bmatrix} A & -bg^T \\\\ kc^T & A - kc^T - bg^T \\end{bmatrix}.

The similarity :math:`[x;\\ e] = [x;\\ x - \\hat x]` makes it block triangular,
:math:`\\begin{bmatrix} A - bg^T & bg^T \\\\ 0 & A - kc^T \\end{bmatrix}`, so its eigenvalues are
those of the two blocks (the separation principle). When gain and observer poles
coincide the 2N matrix is defective and ``eig`` of the full matrix returns each repeated
eigenvalue with an error of order :math:`\\sqrt{\\epsilon}` (the Ch. 9 note in
docs/sources.md); :meth:`CombinedSystem.eigenvalues` therefore works block by block and
reports clusters of (numerically) repeated eigenvalues by their mean, which is well
conditioned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.control.controllability import observability
from flexdyn.control.placement import place
from flexdyn.errors import InputError
from flexdyn.lumped._checks import as_matrix

__all__ = ["observer_gain", "CombinedSystem", "combined_system", "clustered_eigenvalues"]


def observer_gain(A, C, *, poles) -> np.ndarray:
    """Observer gain ``k`` placing the poles of :math:`A - kc^T` (duality, Eq. 9.6b–9.10).

    Parameters
    ----------
    A : array_like, shape (n, n)
    C : array_like, shape (n,) or (p, n)
        Measured output(s).
    poles : array_like, shape (n,)

    Returns
    -------
    ndarray
        ``k`` of shape (n,) for one output, ``K`` of shape (n, p) otherwise.

    Raises
    ------
    InputError
        Unobservable pair (the message names the rank of the observability matrix).
    """
    A = as_matrix(A, field="A", square=True, error=InputError)
    Cm = np.asarray(C, dtype=float)
    single = Cm.ndim == 1
    Cm = Cm.reshape(1, -1) if single else Cm
    Cm = as_matrix(Cm, field="c", cols=A.shape[0], error=InputError)
    dec = observability(A, Cm)
    if not dec.full:
        raise InputError(f"(A, c) is not observable: the observability matrix has "
                         f"{dec.describe()}", item="observer", field="A, c")
    K = place(A.T, Cm.T, poles=poles)
    return np.asarray(K) if single or Cm.shape[0] == 1 else np.asarray(K).T


def clustered_eigenvalues(M, *, cluster_tol: float = 1e-6) -> np.ndarray:
    """Eigenvalues of ``M`` with numerically repeated ones replaced by their cluster mean.

    Eigenvalues closer than ``cluster_tol · max(1, ‖M‖₂)`` (single linkage) form a cluster;
    the mean of a cluster (= trace of the invariant subspace / size) is insensitive to the
    defectiveness that spreads its members by :math:`\\epsilon^{1/m}`. Imaginary parts
    below the same tolerance are dropped. Sorted by real part, then imaginary part.
    """
    M = np.asarray(M, dtype=float)
    lam = np.linalg.eigvals(M)
    delta = cluster_tol * max(1.0, float(np.linalg.norm(M, 2)))
    n = lam.size
    parent = list(range(n))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(n):
        for j in range(i + 1, n):
            if abs(lam[i] - lam[j]) <= delta:
                parent[find(i)] = find(j)
    out = lam.copy()
    for root in set(find(i) for i in range(n)):
        members = [i for i in range(n) if find(i) == root]
        out[members] = np.mean(lam[members])
    out = np.where(np.abs(out.imag) <= delta, out.real + 0j, out)
    return out[np.lexsort((out.imag, out.real))]


@dataclass(frozen=True, eq=False)
class CombinedSystem:
    """Plant with observer-based state feedback :math:`u = -g^T\\hat x` (Eq. 9.15).

    Attributes
    ----------
    A, B, C : ndarray
        Plant (``B`` n×m, ``C`` p×n).
    G : ndarray, shape (m, n)
        State-feedback gain.
    K : ndarray, shape (n, p)
        Observer gain.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    G: np.ndarray
    K: np.ndarray

    @property
    def matrix(self) -> np.ndarray:
        """The 2N×2N matrix of Eq. 9.15 in the coordinates ``[x; x̂]``."""
        A, B, C, G, K = self.A, self.B, self.C, self.G, self.K
        return np.block([[A, -B @ G], [K @ C, A - K @ C - B @ G]])

    @property
    def triangular(self) -> np.ndarray:
        """The same system in ``[x; x - x̂]``: ``[[A - BG, BG], [0, A - KC]]``."""
        A, B, C, G, K = self.A, self.B, self.C, self.G, self.K
        n = A.shape[0]
        return np.block([[A - B @ G, B @ G], [np.zeros((n, n)), A - K @ C]])

    def eigenvalues(self, *, cluster_tol: float = 1e-6) -> np.ndarray:
        """Robust eigenvalues: those of ``A − BG`` and ``A − KC`` (clustered), merged."""
        n = self.A.shape[0]
        T = self.triangular
        lam = np.concatenate([clustered_eigenvalues(T[:n, :n], cluster_tol=cluster_tol),
                              clustered_eigenvalues(T[n:, n:], cluster_tol=cluster_tol)])
        return lam[np.lexsort((lam.imag, lam.real))]

    def naive_eigenvalues(self) -> np.ndarray:
        """``numpy.linalg.eigvals`` of the full 2N matrix (inaccurate when defective)."""
        lam = np.linalg.eigvals(self.matrix)
        return lam[np.lexsort((lam.imag, lam.real))]

    def is_stable(self) -> bool:
        """All robust eigenvalues in the open left half-plane."""
        return bool(np.all(self.eigenvalues().real < 0))


def combined_system(A, B, *, C, G, K) -> CombinedSystem:
    """Build a :class:`CombinedSystem`, accepting vectors for single input/output."""
    A = as_matrix(A, field="A", square=True, error=InputError)
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, -1)
    m = B.shape[1]
    C = np.asarray(C, dtype=float).reshape(-1, n)
    p = C.shape[0]
    G = as_matrix(np.asarray(G, dtype=float).reshape(m, n), field="g", rows=m, cols=n,
                  error=InputError)
    K = as_matrix(np.asarray(K, dtype=float).reshape(n, p), field="k", rows=n, cols=p,
                  error=InputError)
    return CombinedSystem(A=A, B=B, C=C, G=G, K=K)
