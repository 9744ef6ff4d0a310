"""Controllability and observability with an explicit rank decision (Gans 2015, §8.2, §9.2).

The book's test is the rank of :math:`Q = [B, AB, …, A^{N-1}B]` (Eq. 8.13) and of
:math:`N = [c^T; c^TA; …]` (Eq. 9.8). Krylov matrices are badly scaled (the 5-D crane's
``Q`` has condition number ~1e15, so an SVD rank test at ``n·eps·σ_max`` wrongly reports
rank 3), so the decision here uses the orthogonal controllability staircase (Van Dooren
1981; SLICOT AB01OD): at each step the new input directions are found by an SVD and
singular values ≤ ``tol`` are treated as zero. The rank returned equals the rank of ``Q``
(the dimension of the controllable subspace) and the report states the tolerance and
the margin on each side of it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.lumped._checks import as_matrix
from flexdyn.errors import InputError

__all__ = ["RankDecision", "controllability", "observability", "controllability_matrix",
           "observability_matrix", "as_system_matrices"]


def as_system_matrices(A, B, *, field_b: str = "B") -> tuple[np.ndarray, np.ndarray]:
    """Validate ``A`` (n×n) and ``B`` (n×m; a vector is a single input column)."""
    A = as_matrix(A, field="A", square=True, error=InputError)
    n = A.shape[0]
    Bv = np.asarray(B, dtype=float) if not isinstance(B, np.ndarray) else B.astype(float)
    if Bv.ndim == 1:
        Bv = Bv.reshape(-1, 1)
    Bm = as_matrix(Bv, field=field_b, rows=n, error=InputError)
    return A, Bm


@dataclass(frozen=True)
class RankDecision:
    """Outcome of a rank test.

    Attributes
    ----------
    rank : int
        Dimension of the controllable (observable) subspace = rank of ``Q`` (``N``).
    n : int
        State dimension.
    tol : float
        Singular values ≤ ``tol`` were treated as zero.
    smallest_kept : float
        Smallest singular value accepted as nonzero (inf if none).
    largest_dropped : float
        Largest singular value treated as zero (0 if none).
    method : str
    """

    rank: int
    n: int
    tol: float
    smallest_kept: float
    largest_dropped: float
    method: str = "orthogonal staircase (Van Dooren 1981)"

    @property
    def full(self) -> bool:
        """True when ``rank == n``."""
        return self.rank == self.n

    def __bool__(self) -> bool:
        return self.full

    def describe(self) -> str:
        """One-line statement of the decision and its tolerance."""
        return (f"rank {self.rank} of {self.n} ({self.method}, singular values <= "
                f"{self.tol:.3g} treated as zero; smallest kept {self.smallest_kept:.3g}, "
                f"largest dropped {self.largest_dropped:.3g})")


def controllability_matrix(A, B) -> np.ndarray:
    """:math:`Q = [B, AB, …, A^{N-1}B]` (Eq. 8.13), via ``control.ctrb``."""
    import control

    A, B = as_system_matrices(A, B)
    return np.asarray(control.ctrb(A, B))


def observability_matrix(A, C) -> np.ndarray:
    """:math:`N = [C; CA; …; CA^{N-1}]` (Eq. 9.8), via ``control.obsv``."""
    import control

    A, Ct = as_system_matrices(A, np.asarray(C, dtype=float).reshape(-1, np.shape(A)[0]).T,
                               field_b="C")
    return np.asarray(control.obsv(A, Ct.T))


def controllability(A, B, *, tol: float | None = None) -> RankDecision:
    """Rank of the controllability matrix by the orthogonal staircase.

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m) or (n,)
    tol : float, optional
        Absolute threshold on singular values; default
        ``n · max(n, m) · eps · ‖[A, B]‖_F``.

    Returns
    -------
    RankDecision
    """
    A, B = as_system_matrices(A, B)
    n, m = B.shape
    scale = float(np.linalg.norm(np.hstack([A, B])))
    if tol is None:
        tol = n * max(n, m) * np.finfo(float).eps * max(scale, np.finfo(float).tiny)
    if tol < 0:
        raise InputError("must be non-negative", field="tol")
    At = A.copy()
    block = B.copy()
    k = 0
    kept, dropped = np.inf, 0.0
    while k < n:
        U, s, _ = np.linalg.svd(block, full_matrices=True)
        r = int(np.sum(s > tol))
        if r:
            kept = min(kept, float(s[r - 1]))
        if r < s.size:
            dropped = max(dropped, float(s[r]))
        if r == 0:
            break
        # rotate the not-yet-controlled coordinates k: so the new directions come first
        Qk = np.eye(n)
        Qk[k:, k:] = U
        At = Qk.T @ At @ Qk
        k += r
        if k == n:
            break
        block = At[k:, k - r:k]
    return RankDecision(rank=k, n=n, tol=float(tol), smallest_kept=kept,
                        largest_dropped=dropped)


def observability(A, C, *, tol: float | None = None) -> RankDecision:
    """Rank of the observability matrix, by duality: ``controllability(Aᵀ, Cᵀ)`` (Eq. 9.7)."""
    A = as_matrix(A, field="A", square=True, error=InputError)
    Cm = np.asarray(C, dtype=float)
    if Cm.ndim == 1:
        Cm = Cm.reshape(1, -1)
    Cm = as_matrix(Cm, field="C", cols=A.shape[0], error=InputError)
    return controllability(A.T, Cm.T, tol=tol)
