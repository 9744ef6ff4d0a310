"""SISO input–output feedback linearization (Gans 2015, §11.1; Slotine & Li 1991, §6.2–6.4).

For :math:`\\dot x = f(x) + b(x)u`, :math:`y = h(x)` the output is differentiated until the
input appears: with Lie derivatives :math:`L_f h = \\nabla h\\cdot f`, the relative degree
``r`` is the smallest integer with :math:`L_b L_f^{r-1}h \\not\\equiv 0`. The coordinates
:math:`z = [h, L_f h, …, L_f^{r-1}h]` obey :math:`\\dot z_i = z_{i+1}`,
:math:`\\dot z_r = L_f^r h + L_b L_f^{r-1}h\\,u` (the book's pseudo-companion form,
Eq. 11.5), and

.. math:: u = \\frac{v - L_f^r h}{L_b L_f^{r-1} h}, \\qquad
          v = y_r^{(r)} - \\sum_{i=0}^{r-1} a_i\\,(z_{i+1} - y_r^{(i)})  \\qquad (11.7)

makes the output error obey :math:`e^{(r)} + a_{r-1}e^{(r-1)} + … + a_0 e = 0` with
the chosen poles — exactly, without linearization. When ``r < N`` the remaining
``N − r`` (zero) dynamics are not controlled; :attr:`FeedbackLinearization.internal_order`
reports them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import sympy as sp

from flexdyn.control.placement import characteristic_coefficients
from flexdyn.errors import IllConditionedError, InputError
from flexdyn.lumped._checks import as_poles

__all__ = ["FeedbackLinearization", "feedback_linearization", "lie_derivative"]


def lie_derivative(phi, *, f: sp.Matrix, states: Sequence[sp.Symbol]):
    """:math:`L_f\\varphi = \\nabla\\varphi\\cdot f`."""
    return sum((sp.diff(phi, s) * f[i] for i, s in enumerate(states)), sp.Integer(0))


@dataclass(frozen=True, eq=False)
class FeedbackLinearization:
    """A feedback-linearizing controller; call it as ``u = law(t, x)``.

    Attributes
    ----------
    relative_degree : int
    internal_order : int
        ``N − r``: order of the uncontrolled zero dynamics.
    transform : list of sympy expressions
        :math:`z = \\Phi(x)`.
    coefficients : ndarray
        ``[a_0, …, a_{r-1}]`` of the error dynamics.
    """

    states: tuple
    transform: list
    alpha: Any
    beta: Any
    relative_degree: int
    internal_order: int
    coefficients: np.ndarray
    reference: Callable | None
    _z: Callable
    _alpha: Callable
    _beta: Callable

    def z(self, x) -> np.ndarray:
        """Linearizing coordinates ``z = Φ(x)``."""
        return np.asarray(self._z(*np.asarray(x, float)), dtype=float).ravel()

    def closed_loop_matrix(self) -> np.ndarray:
        """Companion matrix of the exact error dynamics (eigenvalues = the poles)."""
        r = self.relative_degree
        A = np.zeros((r, r))
        A[:-1, 1:] = np.eye(r - 1)
        A[-1] = -self.coefficients
        return A

    def __call__(self, t: float, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        z = self.z(x)
        r = self.relative_degree
        if self.reference is not None:
            yr = np.array([float(self.reference(t, k)) for k in range(r + 1)])
        else:
            yr = np.zeros(r + 1)
        v = yr[r] - self.coefficients @ (z - yr[:r])
        beta = float(self._beta(*x))
        if not np.isfinite(beta) or abs(beta) < 1e-12:
            raise IllConditionedError(f"feedback linearization is singular at t = {t:.6g} "
                                      f"(L_b L_f^(r-1) h = {beta:.3g})",
                                      advice="the state left the region where the input "
                                             "reaches the output")
        return np.array([(v - float(self._alpha(*x))) / beta])


def feedback_linearization(*, f, b, h, states: Sequence[sp.Symbol], poles,
                           params: Mapping | None = None,
                           reference: Callable | None = None) -> FeedbackLinearization:
    """Design an input–output linearizing controller.

    Parameters
    ----------
    f, b : sequence of sympy expressions, length N
        Drift and input vector fields in the plain symbols ``states``.
    h : sympy expression
        Output.
    states : sequence of sympy Symbols
    poles : array_like, length r
        Poles of the output-error dynamics (r = relative degree).
    params : mapping, optional
        Numeric values for the remaining symbols.
    reference : callable ``(t, k) -> k-th derivative of y_r``, optional
        E.g. a :class:`~flexdyn.control.tracking.QuinticReference` (regulation to
        ``y = 0`` by default).

    Raises
    ------
    InputError
        The input never reaches the output (no relative degree ≤ N), wrong pole count,
        free symbols without values.
    """
    xs = list(states)
    N = len(xs)
    fv = sp.Matrix([sp.sympify(e) for e in f])
    bv = sp.Matrix([sp.sympify(e) for e in b])
    if fv.shape[0] != N or bv.shape[0] != N:
        raise InputError(f"f and b need {N} entries (one per state)", field="f")
    subs = {sp.Symbol(str(k)) if not isinstance(k, sp.Symbol) else k: v
            for k, v in dict(params or {}).items()}
    fv, bv = fv.subs(subs), bv.subs(subs)
    h = sp.sympify(h).subs(subs)
    free = (fv.free_symbols | bv.free_symbols | h.free_symbols) - set(xs)
    if free:
        raise InputError(f"no value for symbol(s) {', '.join(sorted(map(str, free)))}",
                         field="params")
    transform = [h]
    r = None
    for k in range(1, N + 1):
        Lb = sp.simplify(lie_derivative(transform[-1], f=bv, states=xs))
        if Lb != 0:
            r = k
            break
        transform.append(sp.simplify(lie_derivative(transform[-1], f=fv, states=xs)))
    if r is None:
        raise InputError("the input does not reach the output within N derivatives "
                         "(no relative degree): choose another output", field="h")
    transform = transform[:r]
    alpha = sp.simplify(lie_derivative(transform[-1], f=fv, states=xs))
    beta = Lb
    p = as_poles(poles, size=r)
    coeffs = characteristic_coefficients(p)
    zf = sp.lambdify(xs, sp.Matrix(transform), modules="numpy", cse=True)
    af = sp.lambdify(xs, alpha, modules="numpy", cse=True)
    bf = sp.lambdify(xs, beta, modules="numpy", cse=True)
    return FeedbackLinearization(states=tuple(xs), transform=transform, alpha=alpha, beta=beta,
                                 relative_degree=r, internal_order=N - r,
                                 coefficients=np.asarray(coeffs, dtype=float),
                                 reference=reference, _z=zf, _alpha=af, _beta=bf)
