"""Pole placement (Gans 2015, Ch. 8): exact SISO by the companion form, MIMO by ``control.place``.

Single input. With :math:`Q = [b, Ab, …, A^{N-1}b]`, the first row of the companion
transformation is :math:`t_1 = e_N^T Q^{-1}` and :math:`t_{k+1} = t_k A` (Eq. 8.14);
:math:`z = Tx` puts :math:`(A, b)` in companion form with last row
:math:`-[a_0, …, a_{N-1}]` (Eq. 8.20). Feedback :math:`u = -g_z^T z` gives
:math:`g_{z,i} = d_i - a_i` for the desired characteristic polynomial
:math:`s^N + d_{N-1}s^{N-1} + … + d_0 = \\prod (s - s_i)`, and :math:`g^T = g_z^T T`
(Eq. 8.25). This equals Ackermann's formula :math:`g^T = e_N^T Q^{-1}\\varphi(A)`, which is
what is evaluated (Horner's rule in ``A``; no explicit inverse), after diagonal balancing of
``A``. Repeated poles are fine (unlike ``control.place``). The result is verified: the
characteristic polynomial of :math:`A - bg^T` must match the desired one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from flexdyn.control.controllability import as_system_matrices, controllability
from flexdyn.errors import IllConditionedError, InfeasibleError, InputError
from flexdyn.lumped._checks import as_poles

__all__ = ["CompanionForm", "companion_form", "place", "place_siso", "place_with_zero_gain",
           "characteristic_coefficients"]


def characteristic_coefficients(poles) -> np.ndarray:
    """Coefficients ``[d_0, …, d_{N-1}]`` of :math:`\\prod(s - s_i) = s^N + d_{N-1}s^{N-1} + … + d_0`."""
    c = np.poly(np.asarray(poles, dtype=complex))
    return np.real_if_close(c[1:][::-1], tol=1e6).real


@dataclass(frozen=True, eq=False)
class CompanionForm:
    """Companion (phase-variable) form of a single-input pair (Gans Eq. 8.14–8.16).

    Attributes
    ----------
    T : ndarray, shape (n, n)
        ``z = T x``.
    A1, b1 : ndarray
        ``T A T⁻¹`` (companion) and ``T b = e_N``.
    coefficients : ndarray, shape (n,)
        Open-loop ``[a_0, …, a_{N-1}]``: the last row of ``A1`` is ``-coefficients``.
    """

    T: np.ndarray
    A1: np.ndarray
    b1: np.ndarray
    coefficients: np.ndarray


def _check_controllable(A, B, what="pole placement"):
    dec = controllability(A, B)
    if not dec.full:
        raise InputError(
            f"(A, B) is not controllable: the controllability matrix has {dec.describe()}; "
            f"{dec.n - dec.rank} pole(s) cannot be moved", item=what, field="A, B")
    return dec


def companion_form(A, b) -> CompanionForm:
    """Transformation to companion form by the book's recipe (Eq. 8.14).

    Raises
    ------
    InputError
        ``b`` is not a single column, or the pair is not controllable.
    """
    A, B = as_system_matrices(A, b, field_b="b")
    if B.shape[1] != 1:
        raise InputError(f"companion form needs a single input, got {B.shape[1]} columns",
                         field="b")
    _check_controllable(A, B, "companion form")
    n = A.shape[0]
    Q = np.hstack([np.linalg.matrix_power(A, k) @ B for k in range(n)])
    t = np.linalg.solve(Q.T, np.eye(n)[:, -1])
    rows = [t]
    for _ in range(n - 1):
        rows.append(rows[-1] @ A)
    T = np.vstack(rows)
    A1 = np.linalg.solve(T.T, (T @ A).T).T  # T A T^-1
    b1 = T @ B
    return CompanionForm(T=T, A1=A1, b1=b1, coefficients=-A1[-1].copy())


def _balance(A):
    """Diagonal similarity scaling ``A_s = D⁻¹ A D`` (scipy ``matrix_balance``)."""
    _, (scale, _perm) = sla.matrix_balance(A, permute=False, separate=True)
    return scale


def _poly_of_matrix(A, coeffs_desc):
    """Horner evaluation of a polynomial (coefficients highest power first) at matrix A."""
    n = A.shape[0]
    P = np.zeros_like(A)
    for c in coeffs_desc:
        P = P @ A + c * np.eye(n)
    return P


def _ackermann_row(A, B):
    """``w = e_Nᵀ Q⁻¹`` for a single-input pair."""
    n = A.shape[0]
    Q = np.hstack([np.linalg.matrix_power(A, k) @ B for k in range(n)])
    return np.linalg.solve(Q.T, np.eye(n)[:, -1])


def _verify(A, B, g, poles, what):
    Acl = A - B @ g.reshape(1, -1)
    got = np.poly(Acl)[1:]
    want = np.poly(poles)[1:].real
    rho = max(1.0, float(np.max(np.abs(poles))), float(np.max(np.abs(np.linalg.eigvals(A)))))
    n = A.shape[0]
    # compare coefficient of s^(n-k) on the scale rho^k of its natural size
    scale = rho ** np.arange(1, n + 1)
    err = float(np.max(np.abs(got - want) / scale))
    if err > 1e-8:
        raise IllConditionedError(
            f"{what}: the closed-loop characteristic polynomial misses the requested one by "
            f"{err:.2g} (relative)", advice="the pair is nearly uncontrollable or badly "
            "scaled; rescale the states or choose poles closer to the open-loop ones")
    return err


def place_siso(A, b, *, poles) -> np.ndarray:
    """Exact single-input pole placement; returns the gain row ``g`` (``u = -gᵀx``).

    Parameters
    ----------
    A : array_like, shape (n, n)
    b : array_like, shape (n,) or (n, 1)
    poles : array_like of complex, shape (n,)
        Desired closed-loop poles (conjugate pairs; repetitions allowed).

    Returns
    -------
    g : ndarray, shape (n,)

    Raises
    ------
    InputError
        Wrong sizes, poles not in conjugate pairs, or an uncontrollable pair (the
        message names the rank and its tolerance).
    IllConditionedError
        The verified closed-loop polynomial misses the request (nearly uncontrollable).

    Examples
    --------
    Gans Ex. 8.5 (servo, K = 0.868, R = 4, I = 10, poles −1 ± j):

    >>> a = 0.868 / (10 * 4)
    >>> np.round(place_siso([[0, 1], [0, -0.868 * a]], [0, a], poles=[-1 + 1j, -1 - 1j]), 3)
    array([92.166, 91.298])
    """
    A, B = as_system_matrices(A, b, field_b="b")
    if B.shape[1] != 1:
        raise InputError(f"single-input placement needs one column, got {B.shape[1]}",
                         field="b")
    n = A.shape[0]
    p = as_poles(poles, size=n)
    _check_controllable(A, B)
    d = _balance(A)
    As = A / d[:, None] * d[None, :]
    Bs = B / d[:, None]
    w = _ackermann_row(As, Bs)
    gs = w @ _poly_of_matrix(As, np.poly(p).real)
    g = gs / d
    _verify(A, B, g, p, "pole placement")
    return g


def place(A, B, *, poles) -> np.ndarray:
    """Pole placement: exact companion-form method for one input, ``control.place`` otherwise.

    Returns
    -------
    ndarray
        ``g`` of shape (n,) for a single input, ``G`` of shape (m, n) for several
        (``u = -G x``).

    Raises
    ------
    InputError
        Uncontrollable pair (names the rank), or for several inputs a pole repeated more
        times than ``rank(B)`` — python-control 0.10.2's ``place`` (Tits–Yang) cannot
        assign it (a known limitation of that release).
    """
    A, B = as_system_matrices(A, B)
    if B.shape[1] == 1:
        return place_siso(A, B, poles=poles)
    import control

    n = A.shape[0]
    p = as_poles(poles, size=n)
    _check_controllable(A, B)
    rank_b = int(np.linalg.matrix_rank(B))
    scale = max(1.0, float(np.max(np.abs(p))))
    for z in p:
        mult = int(np.sum(np.abs(p - z) <= 1e-9 * scale))
        if mult > rank_b:
            raise InputError(
                f"pole {z:.6g} is repeated {mult} times but rank(B) = {rank_b}: "
                "control.place cannot assign it; perturb the repeated poles slightly",
                field="poles")
    try:
        G = np.asarray(control.place(A, B, p))
    except Exception as exc:  # python-control raises ValueError / ControlArgument
        raise InfeasibleError(f"control.place failed: {exc}",
                              advice="choose distinct poles") from None
    got = np.sort_complex(np.linalg.eigvals(A - B @ G))
    want = np.sort_complex(p)
    if np.max(np.abs(got - want)) > 1e-6 * scale:
        raise IllConditionedError("control.place result misses the requested poles",
                                  advice="choose poles further apart")
    return G


def place_with_zero_gain(A, b, *, poles, zero_index: int) -> tuple[np.ndarray, complex]:
    """Place N−1 poles with gain ``g[zero_index] = 0``; the last pole follows (Strategy C).

    The gains are affine in the free pole ``p``:
    :math:`g(p) = w\\,A\\,q(A) - p\\,w\\,q(A)` with :math:`w = e_N^T Q^{-1}` and
    :math:`q(s) = \\prod_{i<N}(s - s_i)`, so ``g_j(p) = 0`` fixes ``p`` (Gans §8.4.1: with
    ``g_5 = 0`` the fifth pole is :math:`-R/L - \\sum s_i`).

    Returns
    -------
    g : ndarray, shape (n,)
        Gains with ``g[zero_index] == 0`` (to rounding).
    pole : float
        The resulting N-th (real) pole.

    Raises
    ------
    InfeasibleError
        The chosen gain does not depend on the free pole (it cannot be made zero).
    """
    A, B = as_system_matrices(A, b, field_b="b")
    n = A.shape[0]
    if B.shape[1] != 1:
        raise InputError("needs a single input", field="b")
    p = as_poles(poles, size=n - 1)
    if not 0 <= zero_index < n:
        raise InputError(f"must be in 0..{n - 1}", field="zero_index")
    _check_controllable(A, B)
    w = _ackermann_row(A, B)
    qA = _poly_of_matrix(A, np.poly(p).real)
    a_row = w @ A @ qA
    b_row = w @ qA
    j = zero_index
    if abs(b_row[j]) <= 1e-12 * max(np.max(np.abs(b_row)), 1e-300):
        raise InfeasibleError(f"gain {j} does not depend on the last pole; it cannot be "
                              "made zero", advice="choose another gain to drop")
    pole = float(a_row[j] / b_row[j])
    allp = np.concatenate([p, [pole]])
    g = place_siso(A, B, poles=allp)
    g[j] = 0.0 if abs(g[j]) <= 1e-9 * np.max(np.abs(g)) else g[j]
    return g, pole
