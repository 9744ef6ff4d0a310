"""A small immutable SISO state-space model (continuous or discrete).

``x' = A x + B u`` (continuous, ``dt is None``) or ``x[k+1] = A x[k] + B u[k]``
(discrete, sampling time ``dt``), ``y = C x + D u``. Shapes: ``A (n, n)``,
``B (n, 1)``, ``C (1, n)``, ``D (1, 1)``. Kept deliberately tiny: python-control is
not imported by numerical modules (import cost) and its ``ss2tf`` is noisy without
slycot, so flexdyn stays in state space and in pole/zero form.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.errors import InputError

__all__ = ["StateSpace"]


def _matrix(value, name, shape):
    a = np.array(value, dtype=float, copy=True)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    if a.ndim != 2:
        raise InputError(f"must be a 2-d array (got {a.ndim} dimensions)", item="StateSpace",
                         field=name)
    for axis, want in enumerate(shape):
        if want is not None and a.shape[axis] != want:
            raise InputError(f"has shape {a.shape}, expected {shape} (SISO, n states)",
                             item="StateSpace", field=name)
    if not np.all(np.isfinite(a)):
        raise InputError("contains NaN or infinity", item="StateSpace", field=name)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class StateSpace:
    """SISO state-space model.

    Parameters
    ----------
    A, B, C, D : array_like
        ``(n, n)``, ``(n, 1)``, ``(1, n)``, ``(1, 1)``.
    dt : float or None
        Sampling time (s) of a discrete model; ``None`` for continuous time.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float | None = None

    def __post_init__(self):
        A = _matrix(self.A, "A", (None, None))
        n = A.shape[0]
        if A.shape != (n, n):
            raise InputError(f"must be square (got {A.shape})", item="StateSpace", field="A")
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "B", _matrix(np.reshape(self.B, (n, 1)) if np.size(self.B) == n
                                              else self.B, "B", (n, 1)))
        object.__setattr__(self, "C", _matrix(np.reshape(self.C, (1, n)) if np.size(self.C) == n
                                              else self.C, "C", (1, n)))
        object.__setattr__(self, "D", _matrix(self.D, "D", (1, 1)))
        if self.dt is not None and not (np.isfinite(self.dt) and self.dt > 0):
            raise InputError(f"must be a positive sampling time or None (got {self.dt!r})",
                             item="StateSpace", field="dt")

    @property
    def order(self) -> int:
        """Number of states ``n``."""
        return self.A.shape[0]

    @property
    def discrete(self) -> bool:
        return self.dt is not None

    @property
    def feedthrough(self) -> float:
        return float(self.D[0, 0])

    def evaluate(self, x) -> np.ndarray:
        """Transfer function ``C (x I - A)^-1 B + D`` at complex points ``x`` (``s`` or ``z``).

        Batched over ``x`` (shape preserved); solves one complex system per point.
        """
        x = np.asarray(x, dtype=complex)
        flat = x.ravel()
        n = self.order
        out = np.empty(flat.shape, dtype=complex)
        eye = np.eye(n)
        chunk = max(1, 4_000_000 // max(n * n, 1))
        for start in range(0, flat.size, chunk):
            xs = flat[start:start + chunk]
            M = xs[:, None, None] * eye[None] - self.A[None]
            rhs = np.broadcast_to(self.B, (xs.size, n, 1))
            sol = np.linalg.solve(M, rhs)
            out[start:start + chunk] = (self.C[None] @ sol)[:, 0, 0] + self.D[0, 0]
        return out.reshape(x.shape)

    def markov(self, count: int) -> np.ndarray:
        """Markov parameters ``C A^(k-1) B``, ``k = 1..count``."""
        out = np.empty(count)
        v = self.B[:, 0].copy()
        for k in range(count):
            out[k] = float(self.C[0] @ v)
            v = self.A @ v
        return out

    def with_feedthrough(self, D: float) -> "StateSpace":
        """The same model with feedthrough ``D`` (e.g. the output perturbation of eq. 27)."""
        return StateSpace(self.A, self.B, self.C, np.array([[float(D)]]), self.dt)

    def simulate(self, u, *, x0=None) -> np.ndarray:
        """Output of a *discrete* model for the input sequence ``u`` (from rest unless ``x0``)."""
        if self.dt is None:
            raise InputError("simulate() needs a discrete model; discretize first",
                             item="StateSpace", field="dt")
        u = np.asarray(u, dtype=float)
        x = np.zeros(self.order) if x0 is None else np.array(x0, dtype=float)
        y = np.empty(u.size)
        A, b, c, d = self.A, self.B[:, 0], self.C[0], self.D[0, 0]
        for k, uk in enumerate(u):
            y[k] = c @ x + d * uk
            x = A @ x + b * uk
        return y
