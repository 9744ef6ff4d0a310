"""Continuous-time stable inversion (Devasia, Chen & Paden, IEEE TAC 41(7), 1996).

For a linear SISO model with hyperbolic zero dynamics (no zero on the imaginary axis)
the bounded, non-causal input that makes the output follow ``y_d`` exactly is the
bilateral inverse ``U = Y_d / G``. With the partial fractions of the inverse

    1/G(s) = sum_{i=0}^{r} q_i s^i + sum_j rho_j / (s - z_j)

(``r`` the relative degree, ``z_j`` the simple zeros, ``rho_j = 1/G'(z_j)``), the input is

    u(t) = sum_i q_i y_d^(i)(t) + sum_j rho_j x_j(t),      x_j' = z_j x_j + y_d

with ``x_j`` integrated forward from rest for ``Re z_j < 0`` (causal) and backward from
the final rest, ``x_j = -y_f / z_j``, for ``Re z_j > 0`` (anti-causal pre-action). This is
DCP's forward/backward integration of the stable and unstable zero dynamics, in the
zero coordinates. The polynomial part comes from the Markov parameters
``g_k = C A^(k-1) B`` (``g_0 = D``) by inverting the series ``G = sum g_k s^-k``;
``G'(s) = -C (sI - A)^-2 B``.

The input is returned as the average over each hold interval (so that a zero-order
hold reproduces it to second order): ``int u dt`` is exact through
``int x_j = (x_j(b) - x_j(a) - int y_d)/z_j`` and ``int y_d^(i) = [y_d^(i-1)]``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import lfilter

from flexdyn.errors import InfeasibleError, InputError
from flexdyn.feedforward.reference import RestToRest
from flexdyn.feedforward import statespace as SS
from flexdyn.feedforward.zeros import invariant_zeros

__all__ = ["stable_inversion_continuous", "inverse_partial_fractions", "choose_epsilon_continuous"]


def inverse_partial_fractions(*, ss, zeros=None, axis_tol: float = 1e-9):
    """``(q, z, rho)``: polynomial part (ascending) and poles/residues of ``1/G(s)``.

    Raises
    ------
    InfeasibleError
        A zero on the imaginary axis (``|Re z| <= axis_tol |z|``) or a repeated zero.
    """
    z = np.asarray(invariant_zeros(ss) if zeros is None else zeros, dtype=complex)
    on_axis = np.abs(z.real) <= axis_tol * np.maximum(np.abs(z), 1e-300)
    if np.any(on_axis):
        raise InfeasibleError(
            f"{int(on_axis.sum())} zero(s) on the imaginary axis ("
            + ", ".join(f"{v.real:.4g}{v.imag:+.6g}j" for v in z[on_axis][:4])
            + "): the zero dynamics are not hyperbolic, no bounded stable inverse",
            status="zero-on-imaginary-axis", advice="perturb the output, y + eps u (eq. 27)")
    if z.size > 1:
        gaps = np.abs(z[:, None] - z[None, :])
        gaps[np.diag_indices(z.size)] = np.inf
        if np.min(gaps) <= 1e-8 * (1.0 + np.max(np.abs(z))):
            raise InfeasibleError("repeated zeros: the partial fractions need simple zeros",
                                  status="repeated-zero")
    r = SS.order(ss) - z.size
    g = np.concatenate([[SS.feedthrough(ss)], SS.markov(ss, 2 * r + 2)])
    if g[r] == 0.0:
        raise InfeasibleError("leading Markov parameter vanishes", status="degenerate")
    # 1/G = s^r / (g_r (1 + sum_{k>=1} (g_{r+k}/g_r) s^-k)) = s^r sum_k e_k s^-k
    e = np.zeros(r + 1)
    e[0] = 1.0 / g[r]
    for k in range(1, r + 1):
        e[k] = -sum(g[r + j] * e[k - j] for j in range(1, k + 1)) / g[r]
    q = e[::-1]                       # ascending: q_i multiplies s^i, q_r = e_0
    n = SS.order(ss)
    A, B, C = (np.asarray(m, dtype=float) for m in (ss.A, ss.B, ss.C))
    rho = np.empty(z.size, dtype=complex)
    for j, zj in enumerate(z):
        Minv_B = np.linalg.solve(zj * np.eye(n) - A, B[:, 0].astype(complex))
        Minv2_B = np.linalg.solve(zj * np.eye(n) - A, Minv_B)
        rho[j] = 1.0 / (-(C[0] @ Minv2_B))
    return q, z, rho


def _gauss(n=8):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def stable_inversion_continuous(*, ss, reference: RestToRest, dt: float,
                                k_start: int, k_stop: int, zeros=None,
                                axis_tol: float = 1e-9) -> np.ndarray:
    """Interval averages of the DCP stable-inversion input on ``t_k = k dt``.

    Parameters
    ----------
    ss : control.StateSpace
        Continuous model (torque to tip).
    reference : RestToRest
        ``y_d``; must be ``C^r`` for the relative degree ``r`` of ``ss``.
    dt : float
        Hold interval (s).
    k_start, k_stop : int
        Sample range (``k_start <= 0``): returns ``u_k`` for ``k_start <= k < k_stop``, the
        average of ``u`` over ``[k dt, (k+1) dt]``.
    zeros : array_like, optional
        Zeros of ``ss`` when known exactly.

    Returns
    -------
    ndarray (k_stop - k_start,)
    """
    if SS.is_discrete(ss):
        raise InputError("needs a continuous model", item="dcp", field="dt")
    q, z, rho = inverse_partial_fractions(ss=ss, zeros=zeros, axis_tol=axis_tol)
    r = q.size - 1
    if reference.continuity < r:
        raise InputError(f"reference is C^{reference.continuity} but the relative degree is "
                         f"{r}", item="reference", field="smoothness")
    ks = np.arange(k_start, k_stop + 1)
    t = ks * dt
    if t[-1] < reference.duration:
        raise InputError("the grid must extend past the end of the motion", item="dcp",
                         field="k_stop")
    xg, wg = _gauss(8)
    # int of y over each interval and the polynomial part
    n_int = ks.size - 1
    yi = dt * (reference.evaluate(t[:-1, None] + dt * xg[None, :]) @ wg)
    total = q[0] * yi
    for i in range(1, r + 1):
        d = reference.evaluate(t, derivative=i - 1)
        total += q[i] * np.diff(d)
    y_f = reference.distance
    for zj, rj in zip(z, rho):
        m = max(1, int(math.ceil(abs(zj) * dt / 0.5)))
        h = dt / m
        a = (t[0] + h * np.arange(n_int * m))[:, None]          # sub-step starts
        yq = reference.evaluate(a + h * xg[None, :])             # (n_sub, 8)
        if zj.real < 0:
            # x(a + h) = e^{z h} x(a) + int_0^h e^{z (h - s)} y(a + s) ds, from rest
            inc = h * (yq * np.exp(zj * h * (1.0 - xg))[None, :]) @ wg
            x = lfilter([1.0], [1.0, -np.exp(zj * h)], inc)
            xs = np.concatenate([[0.0], x[m - 1::m]])
        else:
            # x(a) = e^{-z h} x(a + h) - int_0^h e^{-z s} y(a + s) ds, from x(end) = -y_f/z
            inc = -h * (yq * np.exp(-zj * h * xg)[None, :]) @ wg
            c = np.exp(-zj * h)
            x_end = -y_f / zj
            x, _ = lfilter([1.0], [1.0, -c], inc[::-1], zi=np.array([c * x_end]))
            x = x[::-1]
            xs = np.concatenate([x[::m], [x_end]])
        total = total + (rj * (np.diff(xs) - yi) / zj).real
    return total / dt


def choose_epsilon_continuous(*, ss, axis_tol: float = 1e-9,
                              growth: float = 4.0) -> float:
    """Smallest ``|eps|`` such that ``G + eps`` (output ``y + eps u``, the continuous
    analogue of eq. 27) has no zero within ``axis_tol`` of the imaginary axis and no
    zero larger than ``growth`` times the largest zero of ``G``.

    Candidates ``+/- g 1.05^j`` around ``g = |D|`` (or ``1e-6 |G(j w)|`` for ``D = 0``).
    Returns 0 when no zero is on the axis.
    """
    z = invariant_zeros(ss)
    if z.size == 0 or not np.any(np.abs(z.real) <= axis_tol * np.abs(z)):
        return 0.0
    zmax = float(np.max(np.abs(z)))
    g = abs(SS.feedthrough(ss))
    if g == 0.0:
        g = 1e-6 * float(np.abs(SS.evaluate(ss, np.array([1j * zmax])))[0])
    for mag in g * 1.05 ** np.arange(-200, 200):
        for sign in (1.0, -1.0):
            eps = sign * mag
            zz = invariant_zeros(SS.with_feedthrough(ss, SS.feedthrough(ss) + eps))
            if zz.size == z.size and np.all(np.abs(zz.real) > 1e-6 * np.abs(zz)) \
                    and np.max(np.abs(zz)) <= growth * zmax:
                return float(eps)
    raise InfeasibleError("no output perturbation moves the zeros off the imaginary axis",
                          status="zero-on-imaginary-axis")
