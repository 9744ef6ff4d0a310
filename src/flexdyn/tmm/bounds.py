r"""Running rounding-error bounds for batched small matrices.

Certified counts need to know whether the sign of every pivot eliminated by the sweep is
certain. Each quantity is carried as a pair ``(A, E)``: the computed batch ``A`` and an
entrywise bound ``E >= |A_true - A|`` (same shape, real), where ``A_true`` is the exact
value of the model's matrices (the model's own parameters taken as exact). The rules are
first-order running error analysis (Wilkinson; Higham, *Accuracy and Stability of
Numerical Algorithms*, 2nd ed., sections 3.1-3.5) with the usual ``gamma_k = k u / (1 -
k u)`` for the rounding of a length-``k`` inner product, and a factor ``1 / (1 - rho)``
on the perturbation of an inverse (its Neumann series), so that the bounds hold to all
orders whenever ``rho < 1``:

* ``C = A B``: ``E_C = |A| E_B + E_A |B| + E_A E_B + gamma_k |A| |B|``;
* ``C = A + B``: ``E_C = E_A + E_B + u |C|``;
* ``X = P^-1``: with ``F = E_P + gamma_{4m} |P|`` (the inversion's own backward error),
  ``rho = || |X| F ||_inf`` and ``E_X = |X| F |X| / (1 - rho)``; ``rho >= 1`` gives an
  infinite bound (nothing certain);
* a Schur complement ``S = R - C^T P^-1 C`` (:func:`bschur`) is bounded through the
  computed *transmission* ``W = P^-1 C`` rather than through ``|C^T| |P^-1| |C|``:
  ``dS = dR - dC^T W - W^T dC + W^T dP W`` to first order, so
  ``E_S = E_R + E_C^T |W| + |W|^T E_C + (|W|^T F |W| + E_C^T |X| E_C) / (1 - rho)``
  plus the rounding of the computation, ``gamma (|C^T| |X| |C| + |R| + |W^T C|)``.
  Sweeps of stiff members condense blocks whose entries cancel (a free end condenses to
  inertia terms far below the members' stiffness); products of absolute values would
  overstate their errors by orders of magnitude.

The inertia of a symmetric pivot ``P`` with bound ``E`` is certain when, after the
diagonal (Jacobi) scaling ``S = diag(|P_ii|)^-1/2`` -- which leaves the inertia
unchanged -- every eigenvalue of ``S P S`` exceeds ``||S E S||_F + gamma_{4m} ||S P S||_F``
in modulus (Weyl's inequality).

A safety factor :data:`SAFETY` multiplies every rounding term.
"""

from __future__ import annotations

import numpy as np

__all__ = ["U", "SAFETY", "gamma", "bmul", "badd", "binv", "bschur", "inertia_certain",
           "sym"]

#: unit roundoff of IEEE double precision
U = float(np.finfo(float).eps) / 2.0
#: multiplies every rounding term (covers the neglected constants of library kernels)
SAFETY = 2.0


def gamma(k) -> float:
    """``gamma_k`` times :data:`SAFETY`."""
    return SAFETY * k * U / (1.0 - k * U)


def _abs(a):
    return np.abs(a)


def bmul(A, EA, B, EB):
    """``(A @ B, bound)`` (batched, ``(..., p, q) @ (..., q, r)``)."""
    C = A @ B
    aA, aB = _abs(A), _abs(B)
    E = aA @ EB + EA @ aB + EA @ EB + gamma(A.shape[-1] + 1) * (aA @ aB)
    return C, E


def badd(A, EA, B, EB, sign=1.0):
    """``(A + sign B, bound)``."""
    C = A + sign * B
    return C, EA + EB + gamma(1) * _abs(C)


def binv(P, EP):
    """``(P^-1, bound)`` for a batch of small square matrices; ``inf`` where unsafe."""
    m = P.shape[-1]
    with np.errstate(all="ignore"):
        try:
            X = np.linalg.inv(P)
        except np.linalg.LinAlgError:
            X = np.full(P.shape, np.nan, dtype=P.dtype)
            for i in np.ndindex(P.shape[:-2]):
                try:
                    X[i] = np.linalg.inv(P[i])
                except np.linalg.LinAlgError:
                    pass
        aX = _abs(X)
        F = EP + gamma(4 * m) * _abs(P)
        rho = np.max(np.sum(aX @ F, axis=-1), axis=-1)
        bad = ~(rho < 1.0) | ~np.all(np.isfinite(X), axis=(-1, -2))
        E = aX @ F @ aX / np.where(bad, 1.0, 1.0 - rho)[..., None, None]
    E = np.where(bad[..., None, None], np.inf, E)
    return X, E


def bschur(R, ER, C, EC, P, EP):
    """``(S, E_S, X, E_X)``: the Schur complement ``S = R - C^T X C``, ``X = P^-1`` and
    their bounds (see module docstring); ``C`` is ``(..., m, r)``, ``P`` ``(..., m, m)``."""
    m = P.shape[-1]
    X, EX = binv(P, EP)
    W = X @ C
    Ct = np.swapaxes(C, -1, -2)
    Y = Ct @ W
    S = R - Y
    aW, aX, aC = np.abs(W), np.abs(X), np.abs(C)
    ECt = np.swapaxes(EC, -1, -2)
    F = EP + gamma(4 * m) * np.abs(P)
    with np.errstate(all="ignore"):
        rho = np.max(np.sum(aX @ F, axis=-1), axis=-1)
        bad = ~(rho < 1.0)
        inv1 = 1.0 / np.where(bad, 1.0, 1.0 - rho)
    aWt = np.swapaxes(aW, -1, -2)
    ES = ER + ECt @ aW + aWt @ EC + (aWt @ F @ aW + ECt @ aX @ EC) * inv1[..., None, None] + \
        gamma(2 * m + 2) * (np.swapaxes(aC, -1, -2) @ aX @ aC + np.abs(R) + np.abs(Y))
    ES = np.where(bad[..., None, None], np.inf, ES)
    return S, ES, X, EX


def sym(A):
    """Symmetric part of a batch (the sweep's matrices are symmetric on the real path)."""
    return 0.5 * (A + np.swapaxes(A, -1, -2))


def inertia_certain(P, EP, *, ratio=False):
    """``(negatives, certain)`` for a batch of real symmetric matrices with bounds ``EP``.

    ``negatives`` counts the negative eigenvalues of ``P``; ``certain`` says that every
    matrix within the bound has the same count (see module docstring). With ``ratio``
    also return the margin divided by the smallest scaled eigenvalue's modulus (above
    one where the count is not certain; it says how far to move to make it certain).
    """
    m = P.shape[-1]
    n = P.shape[:-2]
    if m == 0:
        z = (np.zeros(n, dtype=np.int64), np.ones(n, dtype=bool))
        return z + (np.zeros(n),) if ratio else z
    diag = np.abs(np.diagonal(P, axis1=-2, axis2=-1))
    with np.errstate(all="ignore"):
        s = np.where(diag > 0, 1.0 / np.sqrt(np.where(diag > 0, diag, 1.0)), 1.0)
        Ps = P * s[..., :, None] * s[..., None, :]
        Es = EP * s[..., :, None] * s[..., None, :]
        Ps = sym(Ps)
        if m == 1:
            lam = Ps[..., 0, :]
        else:
            lam = np.linalg.eigvalsh(np.where(np.isfinite(Ps), Ps, 0.0))
        margin = np.sqrt(np.sum(Es * Es, axis=(-1, -2))) + \
            gamma(4 * m) * np.sqrt(np.sum(Ps * Ps, axis=(-1, -2)))
        neg = np.sum(lam < 0, axis=-1).astype(np.int64)
        certain = np.all(np.abs(lam) > margin[..., None], axis=-1) & \
            np.all(np.isfinite(Ps), axis=(-1, -2)) & np.isfinite(margin)
        if ratio:
            r = margin / np.min(np.abs(lam), axis=-1)
            r = np.where(np.isfinite(r), r, np.inf)
    if ratio:
        return neg, certain, r
    return neg, certain
