"""Linear mass–damping–stiffness systems :math:`M\\ddot q + C\\dot q + K q = B u`.

The model object only holds and validates the matrices; analyses are functions in
:mod:`flexdyn.lumped.modal` and :mod:`flexdyn.lumped.response` (Gans 2015, Ch. 3.6 and
Ch. 4: Eq. 3.46 ``M0 q'' + C0 q' + K0 q = Q0``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from flexdyn.errors import ModelError
from flexdyn.lumped._checks import as_matrix, as_vector

__all__ = ["MCKSystem", "chain_matrices"]

_ENDS = ("fixed-free", "fixed-fixed", "free-free", "free-fixed")


def _freeze(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class MCKSystem:
    """A linear second-order system :math:`M\\ddot q + C\\dot q + Kq = Bu`.

    Parameters
    ----------
    M, C, K : array_like, shape (n, n)
        Mass, damping and stiffness matrices. ``M`` must be symmetric positive definite,
        ``K`` and ``C`` symmetric (a linearized unstable equilibrium may have an
        indefinite ``K``).
    B : array_like, shape (n, m), optional
        Input (force) distribution; identity (a force at every coordinate) by default.
    name : str
        Label used in reports.
    dofs : sequence of str, optional
        Names of the generalized coordinates (``q1 … qn`` by default).
    source : str, optional
        File the model came from (used in error messages).

    Raises
    ------
    ModelError
        Non-square or mismatched matrices, NaN/inf, a mass matrix that is not
        symmetric positive definite, an asymmetric ``K`` or ``C``.

    Examples
    --------
    >>> s = MCKSystem.from_chain(masses=[1, 1], springs=[1, 1])
    >>> s.K.tolist()
    [[2.0, -1.0], [-1.0, 1.0]]
    """

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray | None = None
    B: np.ndarray | None = None
    name: str = "system"
    dofs: tuple[str, ...] = field(default=())
    source: str | None = None

    def __post_init__(self):
        src = self.source
        M = as_matrix(self.M, field="M", square=True, source=src)
        n = M.shape[0]
        K = as_matrix(self.K, field="K", rows=n, cols=n, source=src)
        C = np.zeros((n, n)) if self.C is None else as_matrix(self.C, field="C", rows=n,
                                                               cols=n, source=src)
        B = np.eye(n) if self.B is None else as_matrix(self.B, field="B", rows=n, source=src)
        for name, mat in (("M", M), ("K", K), ("C", C)):
            scale = max(np.max(np.abs(mat)), np.finfo(float).tiny)
            asym = np.max(np.abs(mat - mat.T))
            if asym > 1e-10 * scale:
                raise ModelError(f"must be symmetric (largest |A - A^T| = {asym:.3g})",
                                 source=src, field=name)
        try:
            np.linalg.cholesky(0.5 * (M + M.T))
        except np.linalg.LinAlgError:
            raise ModelError("must be positive definite (every coordinate needs inertia)",
                             source=src, field="M") from None
        dofs = tuple(self.dofs) if self.dofs else tuple(f"q{i + 1}" for i in range(n))
        if len(dofs) != n:
            raise ModelError(f"must name {n} coordinates, got {len(dofs)}", source=src,
                             field="dofs")
        object.__setattr__(self, "M", _freeze(0.5 * (M + M.T)))
        object.__setattr__(self, "K", _freeze(0.5 * (K + K.T)))
        object.__setattr__(self, "C", _freeze(0.5 * (C + C.T)))
        object.__setattr__(self, "B", _freeze(B))
        object.__setattr__(self, "dofs", dofs)

    # ------------------------------------------------------------------ properties
    @property
    def n(self) -> int:
        """Number of degrees of freedom."""
        return self.M.shape[0]

    @property
    def n_inputs(self) -> int:
        """Number of inputs (columns of ``B``)."""
        return self.B.shape[1]

    @property
    def is_undamped(self) -> bool:
        """True when ``C`` is exactly zero."""
        return not np.any(self.C)

    def first_order(self) -> tuple[np.ndarray, np.ndarray]:
        """State matrices of :math:`\\dot x = A x + B_x u` with :math:`x = [q;\\ \\dot q]`.

        Returns
        -------
        A : ndarray, shape (2n, 2n)
            ``[[0, I], [-M^-1 K, -M^-1 C]]`` (Gans Ch. 6.1).
        Bx : ndarray, shape (2n, m)
            ``[[0], [M^-1 B]]``.
        """
        n = self.n
        Minv_K = np.linalg.solve(self.M, self.K)
        Minv_C = np.linalg.solve(self.M, self.C)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv_K, -Minv_C]])
        Bx = np.vstack([np.zeros((n, self.n_inputs)), np.linalg.solve(self.M, self.B)])
        return A, Bx

    def with_damping(self, C) -> "MCKSystem":
        """Return a copy with damping matrix ``C``."""
        return MCKSystem(M=self.M, K=self.K, C=C, B=self.B, name=self.name, dofs=self.dofs,
                         source=self.source)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_matrices(cls, *, M, K, C=None, B=None, name: str = "system",
                      dofs: Sequence[str] = (), source: str | None = None) -> "MCKSystem":
        """Build from matrices (keyword-only alternate constructor)."""
        return cls(M=M, K=K, C=C, B=B, name=name, dofs=tuple(dofs), source=source)

    @classmethod
    def from_chain(cls, *, masses, springs, dampers=None, ends: str = "fixed-free", B=None,
                   name: str = "chain", source: str | None = None) -> "MCKSystem":
        """A chain of masses joined by springs (and dampers) in series.

        Parameters
        ----------
        masses : sequence of float, length n
        springs : sequence of float
            Stiffnesses in order from the left end: ``n`` values for ``fixed-free`` or
            ``free-fixed`` (the first / last one attaches to the ground), ``n + 1`` for
            ``fixed-fixed``, ``n - 1`` for ``free-free``.
        dampers : sequence of float, optional
            Dashpots in parallel with the springs (same layout); zero by default.
        ends : {"fixed-free", "fixed-fixed", "free-free", "free-fixed"}

        Examples
        --------
        The ten-storey building of Gans Ex. 4.2 is ``from_chain(masses=[m]*10, springs=[k]*10)``.
        """
        m = as_vector(masses, field="masses", error=ModelError, source=source)
        M, K, C = chain_matrices(masses=m, springs=springs, dampers=dampers, ends=ends,
                                 source=source)
        return cls(M=M, K=K, C=C, B=B, name=name, source=source)


def chain_matrices(*, masses, springs, dampers=None, ends: str = "fixed-free",
                   source: str | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, stiffness and damping matrices of a series chain (see :meth:`MCKSystem.from_chain`)."""
    if ends not in _ENDS:
        raise ModelError(f"unknown end conditions '{ends}', expected one of {', '.join(_ENDS)}",
                         source=source, item="chain", field="ends")
    m = as_vector(masses, field="masses", error=ModelError, source=source, item="chain")
    n = m.size
    if n == 0:
        raise ModelError("needs at least one mass", source=source, item="chain", field="masses")
    if np.any(m <= 0):
        raise ModelError("every mass must be positive", source=source, item="chain",
                         field="masses")
    left_fixed = ends.startswith("fixed")
    right_fixed = ends.endswith("-fixed")
    expected = n - 1 + int(left_fixed) + int(right_fixed)

    def elements(values, fld):
        v = as_vector(values, field=fld, error=ModelError, source=source, item="chain")
        if v.size != expected:
            raise ModelError(f"a {ends} chain of {n} masses needs {expected} values, got "
                             f"{v.size}", source=source, item="chain", field=fld)
        if np.any(v < 0):
            raise ModelError("values must be non-negative", source=source, item="chain",
                             field=fld)
        return v

    k = elements(springs, "springs")
    c = np.zeros(expected) if dampers is None else elements(dampers, "dampers")

    def assemble(vals):
        A = np.zeros((n, n))
        # element j connects node a to node b (ground = None)
        nodes = list(range(n))
        left = [None] + nodes if left_fixed else nodes
        pairs = list(zip(left[:-1], left[1:]))
        if right_fixed:
            pairs.append((n - 1, None))
        for val, (a, b) in zip(vals, pairs):
            for i in (a, b):
                if i is not None:
                    A[i, i] += val
            if a is not None and b is not None:
                A[a, b] -= val
                A[b, a] -= val
        return A

    return np.diag(m), assemble(k), assemble(c)
