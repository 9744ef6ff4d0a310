"""Polynomial Diophantine equations ``a x + b y = c`` via Sylvester matrices.

All polynomials are coefficient arrays in *ascending* powers of ``z``. For coprime
``a`` (degree ``na``) and ``b`` (degree ``nb``) and prescribed degrees of the unknowns,
the coefficients of ``a x + b y`` are ``S [x; y]`` with the Sylvester-type matrix
``S = [T_a | T_b]`` whose columns are shifted copies of ``a`` and ``b``. The system is
solved by LU with partial pivoting (``numpy.linalg.solve``), and the residual
``||a x + b y - c||_inf`` is checked against a rounding-level tolerance relative to
``||a|| ||x|| + ||b|| ||y|| + ||c||``: an ill-conditioned (nearly non-coprime) pair is
reported, not silently returned.

Used for both equations (26) of Macchelli & Melchiorri:
``A N^u + B N^s = D`` and ``B_0 z^k_pre + z P_pre N^u = B``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.polynomial.polynomial as P

from flexdyn.errors import IllConditionedError, InputError

__all__ = ["sylvester_matrix", "solve_diophantine", "solve_truncation", "DiophantineSolution"]

#: Largest accepted 1-norm condition number of a Sylvester matrix (``1e-3 / eps``):
#: beyond it the pair is treated as not coprime. Clustered roots near ``z = 1`` give
#: ``1e8..1e12`` here and still solve to rounding-level residuals.
MAX_CONDITION = 1e-3 / np.finfo(float).eps


def _poly(p, name):
    p = np.atleast_1d(np.asarray(p, dtype=float))
    if p.ndim != 1 or p.size == 0 or not np.all(np.isfinite(p)):
        raise InputError("must be a non-empty finite 1-d coefficient array", field=name)
    return p


def sylvester_matrix(*, a, b, deg_x: int, deg_y: int, rows: int | None = None) -> np.ndarray:
    """Matrix ``S`` with ``coeffs(a x + b y) = S @ concat(x, y)``.

    Parameters
    ----------
    a, b : array_like
        Ascending coefficients.
    deg_x, deg_y : int
        Degrees of the unknowns ``x`` (``deg_x + 1`` coefficients) and ``y``.
    rows : int, optional
        Number of result coefficients (default: enough for both products).

    Returns
    -------
    ndarray (rows, deg_x + deg_y + 2)
    """
    a, b = _poly(a, "a"), _poly(b, "b")
    if rows is None:
        rows = max(a.size + deg_x, b.size + deg_y)
    S = np.zeros((rows, deg_x + deg_y + 2))
    for j in range(deg_x + 1):
        n = min(a.size, rows - j)
        if n > 0:
            S[j:j + n, j] = a[:n]
    for j in range(deg_y + 1):
        n = min(b.size, rows - j)
        if n > 0:
            S[j:j + n, deg_x + 1 + j] = b[:n]
    return S


@dataclass(frozen=True)
class DiophantineSolution:
    """Solution of ``a x + b y = c``.

    Attributes
    ----------
    x, y : ndarray
        Ascending coefficients.
    residual : float
        ``||a x + b y - c||_inf / (||a|| ||x|| + ||b|| ||y|| + ||c||)`` (inf-norms).
    condition : float
        1-norm condition-number estimate of the Sylvester matrix.
    """

    x: np.ndarray
    y: np.ndarray
    residual: float
    condition: float


def solve_diophantine(*, a, b, c, deg_x: int, deg_y: int, tol: float | None = None
                      ) -> DiophantineSolution:
    """Solve ``a x + b y = c`` for ``deg x <= deg_x``, ``deg y <= deg_y``.

    The system must be square: ``deg_x + deg_y + 2`` unknowns and as many result
    coefficients (``deg c`` must not exceed ``deg_x + deg_y + 1``), which holds for the
    minimal-degree solutions of (26).

    Parameters
    ----------
    a, b, c : array_like
        Ascending coefficients.
    deg_x, deg_y : int
    tol : float, optional
        Accepted relative residual (default ``1e3 * eps * (deg_x + deg_y + 2)``).

    Raises
    ------
    IllConditionedError
        If ``a`` and ``b`` are (numerically) not coprime: singular matrix or a residual
        above ``tol``.
    """
    a, b, c = _poly(a, "a"), _poly(b, "b"), _poly(c, "c")
    n = deg_x + deg_y + 2
    if deg_x < 0 or deg_y < 0:
        raise InputError(f"degrees must be >= 0 (got {deg_x}, {deg_y})", field="deg_x")
    c = np.trim_zeros(c, "b") if np.any(c) else np.zeros(1)
    if c.size > n:
        raise InputError(f"deg c = {c.size - 1} exceeds deg_x + deg_y + 1 = {n - 1}", field="c")
    S = sylvester_matrix(a=a, b=b, deg_x=deg_x, deg_y=deg_y, rows=n)
    if max(a.size + deg_x, b.size + deg_y) > n:
        # the products reach above the square block: those rows must vanish identically
        raise InputError("degrees of a x and b y exceed the square system; lower deg_x/deg_y",
                         field="deg_x")
    rhs = np.concatenate([c, np.zeros(n - c.size)])
    try:
        sol = np.linalg.solve(S, rhs)
    except np.linalg.LinAlgError:
        raise IllConditionedError("Sylvester matrix is singular: the polynomials have a "
                                  "common root", advice="remove common zeros/poles") from None
    x, y = sol[:deg_x + 1], sol[deg_x + 1:]
    res_poly = P.polysub(P.polyadd(P.polymul(a, x), P.polymul(b, y)), c)
    scale = (np.max(np.abs(a)) * np.max(np.abs(x)) + np.max(np.abs(b)) * np.max(np.abs(y))
             + np.max(np.abs(c)))
    residual = float(np.max(np.abs(res_poly)) / scale) if scale > 0 else 0.0
    limit = tol if tol is not None else 1e3 * np.finfo(float).eps * n
    cond = float(np.linalg.cond(S, 1))
    if not np.isfinite(cond) or cond > MAX_CONDITION:
        raise IllConditionedError(
            f"Sylvester matrix condition number {cond:.1e} exceeds {MAX_CONDITION:.1e}: the "
            "polynomials have (nearly) a common root", advice="remove common zeros/poles")
    if not np.isfinite(residual) or residual > limit:
        raise IllConditionedError(
            f"Diophantine residual {residual:.2e} exceeds {limit:.1e} (condition {cond:.1e})",
            advice="the polynomials are nearly non-coprime (a zero close to another zero "
                   "or pole); perturb or reduce the model")
    return DiophantineSolution(x=x, y=y, residual=residual, condition=cond)


def solve_truncation(*, a, c, k: int, tol: float | None = None) -> DiophantineSolution:
    """Solve ``x a + y z^k = c`` (``deg x <= k - 1``, ``deg y <= deg a - 1``, ``a(0) != 0``).

    This is the second equation of (26). Its Sylvester matrix is block lower
    triangular, ``[[T, 0], [X, I]]`` with ``T`` the ``k x k`` banded Toeplitz matrix of
    ``a``: forward substitution gives ``x`` (the first ``k`` terms of the power series
    of ``c/a``), then ``y = c_tail - X x``. Cost ``O(k deg a)`` instead of ``O(k^3)``, so
    long pre-actions are affordable; the residual of the identity is checked as in
    :func:`solve_diophantine`.
    """
    from flexdyn.feedforward.filtering import series_coefficients

    a, c = _poly(a, "a"), _poly(c, "c")
    na = a.size - 1
    if k < 1 or na < 1:
        raise InputError(f"need k >= 1 and deg a >= 1 (got {k}, {na})", field="k")
    if c.size > na:
        c = np.trim_zeros(c, "b")
        if c.size > na:
            raise InputError(f"deg c = {c.size - 1} must be below deg a = {na}", field="c")
    if a[0] == 0.0:
        raise IllConditionedError("a(0) = 0: z is a common factor of a and z^k")
    x = series_coefficients(num=c, den=a, count=k)
    ax = P.polymul(a, x)
    full = np.zeros(k + na)
    full[: c.size] = c
    y = (full - np.concatenate([ax, np.zeros(k + na - ax.size)]))[k:]
    zk = np.zeros(k + 1)
    zk[k] = 1.0
    res_poly = P.polysub(P.polyadd(ax, P.polymul(zk, y)), c)
    scale = np.max(np.abs(a)) * np.max(np.abs(x)) + np.max(np.abs(y)) + np.max(np.abs(c))
    residual = float(np.max(np.abs(res_poly)) / scale) if scale > 0 else 0.0
    limit = tol if tol is not None else 1e3 * np.finfo(float).eps * (na + 2)
    if not np.isfinite(residual) or residual > limit:
        raise IllConditionedError(f"truncation residual {residual:.2e} exceeds {limit:.1e}",
                                  advice="an unstable zero too close to the unit circle")
    return DiophantineSolution(x=x, y=y, residual=residual, condition=float("nan"))
