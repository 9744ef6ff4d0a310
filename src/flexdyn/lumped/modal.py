"""Modal analysis of M–C–K systems (Gans 2015, Ch. 4.1).

Undamped modes solve the generalized symmetric eigenproblem
:math:`K v = \\omega^2 M v` (Gans Eq. 4.10) with mass-normalized modes
:math:`V^T M V = I`, so that :math:`V^T K V = \\Omega^2`. With proportional (Caughey)
damping, :math:`K M^{-1} C = C M^{-1} K`, the same modes diagonalize ``C`` and each mode obeys
:math:`\\ddot u_i + 2\\zeta_i\\omega_i\\dot u_i + \\omega_i^2 u_i = (V^T B u)_i` (Eq. 4.16;
``C = 2ηK`` gives ``ζ_i = η ω_i``, Eq. 4.20). Otherwise the damped eigenvalues come from the
first-order (state-space) form.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg as sla

from flexdyn.errors import InputError
from flexdyn.lumped.mck import MCKSystem

__all__ = ["ModalResult", "modal_analysis", "caughey_residual", "TruncatedModel",
           "modal_truncation"]


def caughey_residual(system: MCKSystem) -> float:
    """Relative size of the commutator :math:`K M^{-1} C - C M^{-1} K`.

    Zero (to rounding) exactly when the damping is classical (Caughey & O'Kelly 1965),
    i.e. the undamped modes diagonalize ``C``. Returns 0 for an undamped system.
    """
    if system.is_undamped:
        return 0.0
    MiC = np.linalg.solve(system.M, system.C)
    MiK = np.linalg.solve(system.M, system.K)
    comm = system.K @ MiC - system.C @ MiK
    scale = np.linalg.norm(system.K) * np.linalg.norm(MiC) + np.linalg.norm(system.C) * \
        np.linalg.norm(MiK)
    if scale == 0.0:
        return 0.0
    return float(np.linalg.norm(comm) / scale)


def _mode_roots(c: float, w2: float) -> tuple[complex, complex]:
    """Roots of s^2 + c s + w2 with the conjugate of positive imaginary part first."""
    disc = c * c - 4.0 * w2
    if disc < 0:
        re, im = -c / 2.0, np.sqrt(-disc) / 2.0
        return complex(re, im), complex(re, -im)
    sq = np.sqrt(disc)
    # numerically stable real roots
    q = -0.5 * (c + np.copysign(sq, c if c != 0 else 1.0))
    r1 = q
    r2 = w2 / q if q != 0 else 0.0
    a, b = sorted((r1, r2), key=abs)
    return complex(a), complex(b)


@dataclass(frozen=True, eq=False)
class ModalResult:
    """Natural frequencies, modes and damping of an :class:`MCKSystem`.

    Attributes
    ----------
    omega_squared : ndarray, shape (n,)
        Eigenvalues of :math:`Kv = \\omega^2 Mv`, ascending (rigid-body ones set to 0).
    omega : ndarray, shape (n,)
        Undamped natural frequencies [rad/s]: 0 for rigid-body modes, NaN for divergent
        modes (negative ω², e.g. a linearized inverted pendulum).
    modes : ndarray, shape (n, n)
        Mass-normalized mode shapes as columns (:math:`V^T M V = I`); the largest entry
        of each column is positive.
    rigid : ndarray of bool, shape (n,)
        Rigid-body modes: :math:`|\\omega^2| \\le` ``rigid_tol`` · max|ω²|.
    proportional : bool
        Damping is classical (Caughey test with tolerance ``proportional_tol``).
    zeta : ndarray, shape (n,)
        Damping ratio of each mode (NaN for rigid-body and divergent modes). With
        non-proportional damping it is taken from the first-order eigenvalues, modes
        being matched in ascending order of damped natural frequency ``|λ|``.
    eigenvalues : ndarray of complex, shape (2n,)
        Eigenvalues of the first-order form, mode by mode (for each mode the root with
        positive imaginary part first).
    modal_damping : ndarray, shape (n, n)
        :math:`V^T C V` (diagonal for proportional damping).
    """

    system: MCKSystem
    omega_squared: np.ndarray
    omega: np.ndarray
    modes: np.ndarray
    rigid: np.ndarray
    proportional: bool
    zeta: np.ndarray
    eigenvalues: np.ndarray
    modal_damping: np.ndarray
    rigid_tol: float
    proportional_tol: float

    @property
    def n(self) -> int:
        """Number of modes."""
        return self.omega.size

    def to_modal(self, q) -> np.ndarray:
        """Modal coordinates :math:`u = V^T M q` of physical coordinates ``q`` (shape (n, ...))."""
        return self.modes.T @ (self.system.M @ np.asarray(q, dtype=float))

    def from_modal(self, u) -> np.ndarray:
        """Physical coordinates :math:`q = V u`."""
        return self.modes @ np.asarray(u)

    def modal_input(self) -> np.ndarray:
        """Modal participation of the inputs, :math:`V^T B` (shape (n, m))."""
        return self.modes.T @ self.system.B

    def to_dict(self) -> dict:
        """The ``flexdyn lumped --json`` document: omega, eigenvalues [[re, im], …], zeta."""
        return {
            "omega": [None if not np.isfinite(w) else float(w) for w in self.omega],
            "eigenvalues": [[float(z.real), float(z.imag)] for z in self.eigenvalues],
            "zeta": [None if not np.isfinite(z) else float(z) for z in self.zeta],
        }

    def plot(self, *, ax=None, modes: Sequence[int] | None = None):
        """Plot mode shapes (delegates to :func:`flexdyn.plotting.lumped.plot_modes`)."""
        from flexdyn.plotting.lumped import plot_modes

        return plot_modes(self, ax=ax, modes=modes)


def modal_analysis(system: MCKSystem, *, rigid_tol: float = 1e-9,
                   proportional_tol: float = 1e-9) -> ModalResult:
    """Undamped modes, damping ratios and first-order eigenvalues.

    Parameters
    ----------
    system : MCKSystem
    rigid_tol : float
        A mode is rigid-body when :math:`|\\omega^2| \\le` ``rigid_tol`` · max|ω²|.
    proportional_tol : float
        Damping is classical when :func:`caughey_residual` ≤ ``proportional_tol``.

    Returns
    -------
    ModalResult

    Notes
    -----
    The eigenproblem :math:`Kv = \\omega^2 Mv` is solved by ``scipy.linalg.eigh`` (symmetric
    definite: backward stable, modes M-orthonormal even for repeated frequencies). For
    proportional damping the modal damping matrix is diagonalized inside clusters of equal
    frequency and each mode's eigenvalues are the roots of
    :math:`s^2 + 2\\zeta_i\\omega_i s + \\omega_i^2`; otherwise the eigenvalues come from the
    pencil ``[[0, I], [-K, -C]] - s [[I, 0], [0, M]]`` (no inversion of M).

    Examples
    --------
    >>> s = MCKSystem.from_chain(masses=[1.0], springs=[4.0], dampers=[0.4])
    >>> r = modal_analysis(s)
    >>> round(float(r.omega[0]), 12), round(float(r.zeta[0]), 12)
    (2.0, 0.1)
    """
    if not (rigid_tol >= 0 and proportional_tol >= 0):
        raise InputError("tolerances must be non-negative", field="rigid_tol")
    M, K, C = system.M, system.K, system.C
    n = system.n
    w2, V = sla.eigh(K, M)
    scale = float(np.max(np.abs(w2))) if n else 0.0
    rigid = np.abs(w2) <= rigid_tol * scale if scale > 0 else np.ones(n, bool)
    w2 = np.where(rigid, 0.0, w2)
    # sign convention: largest entry positive
    idx = np.argmax(np.abs(V), axis=0)
    V = V * np.sign(V[idx, np.arange(n)])
    residual = caughey_residual(system)
    proportional = residual <= proportional_tol
    Cm = V.T @ C @ V
    if proportional and not system.is_undamped:
        # rotate inside clusters of equal frequency so V^T C V is diagonal
        tol_w = 1e-8 * max(scale, 1e-300)
        i = 0
        while i < n:
            j = i + 1
            while j < n and abs(w2[j] - w2[i]) <= tol_w:
                j += 1
            if j - i > 1:
                d, R = np.linalg.eigh(0.5 * (Cm[i:j, i:j] + Cm[i:j, i:j].T))
                V[:, i:j] = V[:, i:j] @ R
            i = j
        Cm = V.T @ C @ V
        off = Cm - np.diag(np.diag(Cm))
        if np.linalg.norm(off) > 1e-7 * max(np.linalg.norm(Cm), 1e-300):
            proportional = False
    with np.errstate(invalid="ignore"):
        omega = np.where(w2 >= 0, np.sqrt(np.maximum(w2, 0.0)), np.nan)
    zeta = np.full(n, np.nan)
    if proportional:
        eig = []
        cdiag = np.diag(Cm) if not system.is_undamped else np.zeros(n)
        for i in range(n):
            eig.extend(_mode_roots(float(cdiag[i]), float(w2[i])))
            if omega[i] > 0:
                zeta[i] = cdiag[i] / (2.0 * omega[i])
        eigenvalues = np.array(eig, dtype=complex) + 0.0  # no negative zeros
    else:
        eigenvalues, zeta = _nonproportional(system, omega)
    return ModalResult(system=system, omega_squared=w2, omega=omega, modes=V, rigid=rigid,
                       proportional=bool(proportional), zeta=zeta, eigenvalues=eigenvalues,
                       modal_damping=Cm, rigid_tol=rigid_tol,
                       proportional_tol=proportional_tol)


def _nonproportional(system: MCKSystem, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = system.n
    Z, I = np.zeros((n, n)), np.eye(n)
    A = np.block([[Z, I], [-system.K, -system.C]])
    Bm = np.block([[I, Z], [Z, system.M]])
    lam = sla.eig(A, Bm, right=False)
    scale = max(float(np.max(np.abs(lam))), 1e-300)
    tol = 1e-9 * scale
    lam = np.where(np.abs(lam.imag) <= tol, lam.real + 0j, lam)
    lam = np.where(np.abs(lam) <= tol, 0j, lam)
    modes: list[tuple[float, float, complex, complex]] = []
    for z in lam[lam.imag > 0]:
        wn = abs(z)
        modes.append((wn, -z.real / wn, z, np.conj(z)))
    real = sorted(lam[lam.imag == 0].real, key=abs)
    for a, b in zip(real[0::2], real[1::2]):
        prod = a * b
        if prod > 0:
            wn = np.sqrt(prod)
            modes.append((wn, -(a + b) / (2 * wn), complex(a), complex(b)))
        else:  # a rigid-body (or divergent) pair
            modes.append((0.0 if prod == 0 else np.nan, np.nan, complex(a), complex(b)))
    modes.sort(key=lambda m: (-np.inf if np.isnan(m[0]) else m[0]))
    eig = np.array([z for m in modes for z in (m[2], m[3])], dtype=complex) + 0.0
    zeta = np.array([m[1] for m in modes], dtype=float)
    # align with undamped ordering (rigid/divergent modes first as in omega ordering)
    order_undamped = np.argsort(np.where(np.isnan(omega), -np.inf, omega), kind="stable")
    z_out = np.full(n, np.nan)
    z_out[order_undamped] = zeta
    return eig, z_out


@dataclass(frozen=True, eq=False)
class TruncatedModel:
    """A modal model keeping ``k`` modes: :math:`q \\approx V_k u`.

    Attributes
    ----------
    system : MCKSystem
        The reduced system in modal coordinates (``M = I``, ``K = diag(ω²)``,
        ``C = V_kᵀ C V_k``, ``B = V_kᵀ B``).
    basis : ndarray, shape (n, k)
        The kept mass-normalized modes.
    kept : tuple of int
        Indices of the kept modes (ascending frequency order of :func:`modal_analysis`).
    """

    system: MCKSystem
    basis: np.ndarray
    kept: tuple[int, ...]

    def expand(self, u) -> np.ndarray:
        """Physical coordinates from modal ones: :math:`q = V_k u`."""
        return self.basis @ np.asarray(u)


def modal_truncation(system: MCKSystem, *, modes: int | Sequence[int],
                     modal: ModalResult | None = None) -> TruncatedModel:
    """Keep the first ``modes`` modes (or the listed mode indices).

    The reduced model is exact for the kept modes; with non-proportional damping the
    modal damping matrix keeps its coupling terms between kept modes.
    """
    r = modal if modal is not None else modal_analysis(system)
    if isinstance(modes, (int, np.integer)):
        if not 1 <= modes <= system.n:
            raise InputError(f"must be between 1 and {system.n}", field="modes")
        kept = tuple(range(int(modes)))
    else:
        kept = tuple(int(i) for i in modes)
        if not kept or any(i < 0 or i >= system.n for i in kept) or len(set(kept)) != len(kept):
            raise InputError(f"must be distinct mode indices in 0..{system.n - 1}",
                             field="modes")
    Vk = r.modes[:, kept]
    reduced = MCKSystem(M=np.eye(len(kept)), K=np.diag(r.omega_squared[list(kept)]),
                        C=Vk.T @ system.C @ Vk, B=Vk.T @ system.B,
                        name=f"{system.name} ({len(kept)} modes)",
                        dofs=tuple(f"mode{i + 1}" for i in kept))
    return TruncatedModel(system=reduced, basis=Vk, kept=kept)
