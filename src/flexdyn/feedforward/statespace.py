"""SISO models as python-control ``StateSpace`` objects, and the few operations needed here.

``x' = A x + B u`` (continuous, ``dt = 0``) or ``x[k+1] = A x[k] + B u[k]`` (discrete,
sampling time ``dt``), ``y = C x + D u``; shapes ``(n, n)``, ``(n, 1)``, ``(1, n)``,
``(1, 1)``. flexdyn stays in state space and in pole/zero form (python-control's
``ss2tf`` is noisy without slycot); python-control is imported only when a model is
built, so importing the numerical modules stays fast.
"""

from __future__ import annotations

import numpy as np

from flexdyn.errors import InputError

__all__ = ["ss", "evaluate", "markov", "with_feedthrough", "feedthrough", "simulate",
           "is_discrete", "order"]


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
    return a


def ss(A, B, C, D, dt=None):
    """A validated SISO ``control.StateSpace`` (``dt=None``: continuous time)."""
    import control

    A = _matrix(A, "A", (None, None))
    n = A.shape[0]
    if A.shape != (n, n):
        raise InputError(f"must be square (got {A.shape})", item="StateSpace", field="A")
    B = _matrix(np.reshape(B, (n, 1)) if np.size(B) == n else B, "B", (n, 1))
    C = _matrix(np.reshape(C, (1, n)) if np.size(C) == n else C, "C", (1, n))
    D = _matrix(D, "D", (1, 1))
    if dt is not None and not (np.isfinite(dt) and dt > 0):
        raise InputError(f"must be a positive sampling time or None (got {dt!r})",
                         item="StateSpace", field="dt")
    return control.ss(A, B, C, D, 0 if dt is None else float(dt))


def is_discrete(sys) -> bool:
    return bool(sys.dt)


def order(sys) -> int:
    return int(sys.nstates)


def feedthrough(sys) -> float:
    return float(np.asarray(sys.D)[0, 0])


def evaluate(sys, x) -> np.ndarray:
    """``C (x I - A)^-1 B + D`` at complex points ``x`` (``s`` or ``z``), batched, shape kept."""
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    x = np.asarray(x, dtype=complex)
    flat = x.ravel()
    n = A.shape[0]
    out = np.empty(flat.shape, dtype=complex)
    eye = np.eye(n)
    chunk = max(1, 4_000_000 // max(n * n, 1))
    for start in range(0, flat.size, chunk):
        xs = flat[start:start + chunk]
        M = xs[:, None, None] * eye[None] - A[None]
        sol = np.linalg.solve(M, np.broadcast_to(B, (xs.size, n, 1)))
        out[start:start + chunk] = (C[None] @ sol)[:, 0, 0] + D[0, 0]
    return out.reshape(x.shape)


def markov(sys, count: int) -> np.ndarray:
    """Markov parameters ``C A^(k-1) B``, ``k = 1..count``."""
    A, B, C = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C))
    out = np.empty(count)
    v = B[:, 0].copy()
    for k in range(count):
        out[k] = float(C[0] @ v)
        v = A @ v
    return out


def with_feedthrough(sys, D: float):
    """The same model with feedthrough ``D`` (e.g. the output perturbation of eq. 27)."""
    return ss(sys.A, sys.B, sys.C, [[float(D)]], sys.dt if sys.dt else None)


def simulate(sys, u, *, x0=None) -> np.ndarray:
    """Output of a *discrete* model for the input sequence ``u`` (from rest unless ``x0``)."""
    if not sys.dt:
        raise InputError("simulate() needs a discrete model; discretize first",
                         item="StateSpace", field="dt")
    A, b, c = np.asarray(sys.A), np.asarray(sys.B)[:, 0], np.asarray(sys.C)[0]
    d = feedthrough(sys)
    u = np.asarray(u, dtype=float)
    x = np.zeros(A.shape[0]) if x0 is None else np.array(x0, dtype=float)
    y = np.empty(u.size)
    for k, uk in enumerate(u):
        y[k] = c @ x + d * uk
        x = A @ x + b * uk
    return y
