"""Tracking controls (Gans 2015, Ch. 10).

Reference dynamics (§10.2.1): the reference obeys :math:`\\dot x_r = A_r x_r` and
:math:`u = -g^T e - g_r^T x_r` with :math:`e = x - x_r` gives
:math:`\\dot e = (A - bg^T)e + (A - A_r - bg_r^T)x_r` (Eq. 10.11). The constant error is
:math:`e_c = E x_r`, :math:`E = -(A - bg^T)^{-1}(A - A_r - bg_r^T)` (Eq. 10.14), and the
output error :math:`c^TE` vanishes for

.. math:: g_r^T = \\frac{c^T(A - bg^T)^{-1}(A - A_r)}{c^T(A - bg^T)^{-1}b}  \\qquad (10.17)

(for m inputs and m outputs the scalar becomes the m×m matrix :math:`C(A-BG)^{-1}B`).

Reference input (§10.1, Eq. 10.4–10.7): find :math:`u_r` with
:math:`\\dot x_r = Ax_r + bu_r`; then :math:`u = u_r - g^T(x - x_r)`. The quintic
:math:`y_r = d(10\\tau^3 - 15\\tau^4 + 6\\tau^5)`, :math:`\\tau = t/t_f` (Eq. 10.29, 11.35)
starts and stops with zero velocity and acceleration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.control.controllability import as_system_matrices
from flexdyn.errors import InputError
from flexdyn.lumped._checks import as_matrix

__all__ = ["ReferenceDynamicsDesign", "reference_dynamics", "reference_input",
           "QuinticReference"]


@dataclass(frozen=True, eq=False)
class ReferenceDynamicsDesign:
    """Gains and error matrix of a reference-dynamics tracking design.

    Attributes
    ----------
    G : ndarray, shape (m, n)
        Error-feedback gain (``u = -G e - G_r x_r``).
    G_r : ndarray, shape (m, n)
        Reference gain of Eq. 10.17.
    E : ndarray, shape (n, n)
        Constant-error matrix of Eq. 10.14 (``C E = 0``).
    A_r : ndarray, shape (n, n)
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    G: np.ndarray
    G_r: np.ndarray
    E: np.ndarray
    A_r: np.ndarray

    @property
    def g(self) -> np.ndarray:
        """Single-input gain row (``G[0]``)."""
        return self.G[0]

    @property
    def g_r(self) -> np.ndarray:
        """Single-input reference gain row (``G_r[0]``)."""
        return self.G_r[0]

    def input(self, x, x_r) -> np.ndarray:
        """Control :math:`u = -G(x - x_r) - G_r x_r` (Eq. 10.18)."""
        x, x_r = np.asarray(x), np.asarray(x_r)
        return -self.G @ (x - x_r) - self.G_r @ x_r

    def closed_loop(self) -> tuple[np.ndarray, np.ndarray]:
        """Matrices of :math:`\\dot x = (A - BG)x + B(G - G_r)x_r` (Eq. 10.19)."""
        return self.A - self.B @ self.G, self.B @ (self.G - self.G_r)


def reference_dynamics(A, B, *, C, G, A_r) -> ReferenceDynamicsDesign:
    """Reference gain ``G_r`` (Eq. 10.17) and error matrix ``E`` (Eq. 10.14).

    Parameters
    ----------
    A : (n, n); B : (n,) or (n, m); C : (n,) or (m, n); G : (n,) or (m, n); A_r : (n, n)

    Raises
    ------
    InputError
        ``A − BG`` singular (a closed-loop pole at 0), or ``C(A − BG)⁻¹B`` singular (the
        output has no static response to the input), or mismatched sizes.
    """
    A, Bm = as_system_matrices(A, B)
    n, m = Bm.shape
    Cm = np.asarray(C, dtype=float).reshape(-1, n)
    if Cm.shape[0] != m:
        raise InputError(f"needs as many outputs as inputs ({m}), got {Cm.shape[0]}",
                         field="c")
    Gm = as_matrix(np.asarray(G, dtype=float).reshape(m, n), field="g", error=InputError)
    Ar = as_matrix(A_r, field="A_r", rows=n, cols=n, error=InputError)
    Acl = A - Bm @ Gm
    if np.linalg.cond(Acl) > 1e12:
        raise InputError("A - b g^T is singular: a closed-loop pole at zero", field="g")
    W = np.linalg.solve(Acl.T, Cm.T).T  # C (A - BG)^-1
    S = W @ Bm
    if np.linalg.cond(S) > 1e12:
        raise InputError("c^T (A - b g^T)^-1 b is zero: the output cannot be steered "
                         "statically by the input", field="c")
    Gr = np.linalg.solve(S, W @ (A - Ar))
    E = -np.linalg.solve(Acl, A - Ar - Bm @ Gr)
    return ReferenceDynamicsDesign(A=A, B=Bm, C=Cm, G=Gm, G_r=Gr, E=E, A_r=Ar)


def reference_input(A, B, *, x_r, xdot_r, rtol: float = 1e-8) -> np.ndarray:
    """Open-loop input :math:`u_r` with :math:`\\dot x_r = Ax_r + Bu_r` (Eq. 10.5, 10.30).

    Parameters
    ----------
    x_r, xdot_r : array_like, shape (n_t, n) or (n,)
        Samples of the reference state and its derivative.

    Returns
    -------
    ndarray, shape (n_t, m)

    Raises
    ------
    InputError
        The reference is not reachable: :math:`\\dot x_r - Ax_r` has a component outside
        the range of ``B`` larger than ``rtol`` times its size (names the state and time
        sample).
    """
    A, Bm = as_system_matrices(A, B)
    n = A.shape[0]
    X = np.atleast_2d(np.asarray(x_r, dtype=float))
    Xd = np.atleast_2d(np.asarray(xdot_r, dtype=float))
    if X.shape[-1] != n or Xd.shape != X.shape:
        raise InputError(f"x_r and xdot_r must both have shape (n_t, {n})", field="x_r")
    R = Xd - X @ A.T  # rows: B u_r
    U, *_ = np.linalg.lstsq(Bm, R.T, rcond=None)
    miss = R.T - Bm @ U
    scale = np.abs(Xd).max() + np.abs(X @ A.T).max() + 1e-300
    bad = np.abs(miss) > rtol * scale
    if np.any(bad):
        i, k = np.argwhere(bad)[0]
        raise InputError(f"reference state is not consistent with the dynamics: component "
                         f"{i} of xdot_r - A x_r at sample {k} is not reachable through B "
                         f"(residual {miss[i, k]:.3g})", field="x_r")
    return U.T


@dataclass(frozen=True)
class QuinticReference:
    """Point-to-point quintic :math:`y = y_0 + d(10\\tau^3 - 15\\tau^4 + 6\\tau^5)` (Eq. 10.29).

    Held at ``start`` before ``t = 0`` and at ``stop`` after ``duration``.

    Examples
    --------
    >>> q = QuinticReference(start=0.0, stop=10.0, duration=10.0)
    >>> float(q(5.0)), float(q(5.0, derivative=1)), float(q(10.0, derivative=2))
    (5.0, 1.875, 0.0)
    """

    start: float
    stop: float
    duration: float

    def __post_init__(self):
        if not (np.isfinite(self.duration) and self.duration > 0):
            raise InputError(f"must be positive, got {self.duration!r}", field="duration")

    _P = (np.array([0, 0, 0, 10, -15, 6], dtype=float),)

    def __call__(self, t, derivative: int = 0):
        """Value (or ``derivative``-th time derivative, 0…5) at times ``t``."""
        if derivative not in range(6):
            raise InputError("must be 0..5", field="derivative")
        t = np.asarray(t, dtype=float)
        tf = self.duration
        tau = np.clip(t / tf, 0.0, 1.0)
        coeffs = np.polynomial.polynomial.polyder(self._P[0], derivative) if derivative else \
            self._P[0]
        val = np.polynomial.polynomial.polyval(tau, coeffs) * (self.stop - self.start) / \
            tf**derivative
        if derivative == 0:
            return self.start + val
        inside = (t > 0) & (t < tf)
        return np.where(inside, val, 0.0)
