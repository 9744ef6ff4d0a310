"""Frequency and time responses of M–C–K systems (Gans 2015, Ch. 2.2, 4.1, 6.2).

Shapes put the batch axis first: a receptance over ``n_w`` frequencies has shape
``(n_w, n, n)``; an impulse response over ``n_t`` times has shape ``(n_t, n, m)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from flexdyn.errors import IllConditionedError, InputError
from flexdyn.lumped._checks import as_matrix, as_vector
from flexdyn.lumped.mck import MCKSystem
from flexdyn.lumped.modal import ModalResult, modal_analysis

__all__ = ["receptance", "frf", "FRFResult", "Residues", "residues", "impulse_matrix",
           "harmonic_response", "modal_impulse"]


def _freqs(omega) -> np.ndarray:
    w = as_vector(omega, field="omega")
    return w


def receptance(system: MCKSystem, *, omega) -> np.ndarray:
    """Dynamic compliance :math:`H(\\omega) = (K - \\omega^2 M + j\\omega C)^{-1}`.

    Parameters
    ----------
    system : MCKSystem
    omega : array_like, shape (n_w,)
        Circular frequencies [rad/s].

    Returns
    -------
    ndarray of complex, shape (n_w, n, n)
        Displacement per unit force amplitude (Gans Eq. 4.31–4.33 in matrix form).

    Raises
    ------
    IllConditionedError
        A frequency coincides with an undamped natural frequency (singular matrix).
    """
    return _solve_dynamic(system, _freqs(omega), np.eye(system.n))


def _solve_dynamic(system: MCKSystem, w: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Batched solve of ``(K - w² M + j w C) X = rhs`` with a singularity check."""
    ww = w[:, None, None]
    Z = system.K[None] - ww**2 * system.M[None] + 1j * ww * system.C[None]
    R = np.broadcast_to(rhs.astype(complex), (w.size,) + rhs.shape)
    try:
        X = np.linalg.solve(Z, R)
    except np.linalg.LinAlgError:
        X = np.full(R.shape, np.nan + 0j)
    # relative size of the solution against ||Z^-1|| >= ||X|| / ||rhs||: a lower bound of
    # the 1-norm condition number, enough to catch an exactly hit undamped resonance
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        zn = np.abs(Z).sum(axis=1).max(axis=-1)
        xn = np.abs(X).sum(axis=1).max(axis=-1) / max(np.abs(rhs).sum(axis=0).max(), 1e-300)
        cond = zn * xn
    bad = ~np.isfinite(cond) | (cond > 1e14)
    if np.any(bad):
        k = int(np.argmax(bad))
        raise IllConditionedError(
            f"dynamic stiffness is singular at omega = {float(w[k]):.6g} rad/s (an undamped "
            "resonance)", advice="shift the frequency grid or add damping")
    return X


@dataclass(frozen=True, eq=False)
class FRFResult:
    """Frequency response :math:`G(\\omega) = C_{out} H(\\omega) B`.

    Attributes
    ----------
    omega : ndarray, shape (n_w,)
    values : ndarray of complex, shape (n_w, p, m)
    outputs, inputs : tuple of str
        Names of the output and input channels.
    natural_frequencies : ndarray
        Undamped natural frequencies, for marking the plot.
    """

    omega: np.ndarray
    values: np.ndarray
    outputs: tuple[str, ...]
    inputs: tuple[str, ...]
    natural_frequencies: np.ndarray
    name: str = "system"

    def plot(self, *, ax=None, output: int | None = None, input: int | None = None):
        """Bode-magnitude plot (delegates to :func:`flexdyn.plotting.lumped.plot_frf`)."""
        from flexdyn.plotting.lumped import plot_frf

        return plot_frf(self, ax=ax, output=output, input=input)


def frf(system: MCKSystem, *, omega, outputs=None, output_names=None,
        modal: ModalResult | None = None) -> FRFResult:
    """Frequency response from the inputs ``B u`` to displacement outputs ``C_out q``.

    Parameters
    ----------
    omega : array_like, shape (n_w,)
    outputs : array_like, shape (p, n), optional
        Output matrix on the coordinates (identity: every coordinate).
    """
    w = _freqs(omega)
    Cout = np.eye(system.n) if outputs is None else as_matrix(outputs, field="outputs",
                                                               cols=system.n,
                                                               error=InputError)
    G = Cout[None] @ _solve_dynamic(system, w, system.B)
    names_out = tuple(output_names) if output_names else (
        system.dofs if outputs is None else tuple(f"y{i + 1}" for i in range(Cout.shape[0])))
    names_in = tuple(f"u{j + 1}" for j in range(system.n_inputs))
    r = modal if modal is not None else modal_analysis(system)
    return FRFResult(omega=w, values=G, outputs=names_out, inputs=names_in,
                     natural_frequencies=r.omega[np.isfinite(r.omega) & (r.omega > 0)],
                     name=system.name)


@dataclass(frozen=True, eq=False)
class Residues:
    """Pole–residue form of the receptance, :math:`H(s) = \\sum_k R_k / (s - \\lambda_k)`.

    Attributes
    ----------
    eigenvalues : ndarray of complex, shape (2n,)
    residues : ndarray of complex, shape (2n, n, n)
    """

    eigenvalues: np.ndarray
    residues: np.ndarray

    def evaluate(self, s) -> np.ndarray:
        """Receptance at complex frequencies ``s`` (shape (n_s,)) → (n_s, n, n)."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        return np.einsum("sk,kij->sij", 1.0 / (s[:, None] - self.eigenvalues[None, :]),
                         self.residues)


def residues(system: MCKSystem, *, max_condition: float = 1e10) -> Residues:
    """Residues of the receptance from the complex modes of the first-order form.

    The first-order matrix ``A = [[0, I], [-M⁻¹K, -M⁻¹C]]`` is diagonalized,
    ``A = Φ Λ Φ⁻¹``, and :math:`R_k = \\Phi_{q,k}\\, (\\Phi^{-1})_{k,\\dot q} M^{-1}`.

    Raises
    ------
    IllConditionedError
        The eigenvector matrix is (nearly) defective, e.g. undamped rigid-body modes
        (a double eigenvalue 0 with a single eigenvector) or a critically damped mode;
        ``cond(Φ)`` above ``max_condition``.
    """
    A, _ = system.first_order()
    lam, Phi = sla.eig(A)
    cond = np.linalg.cond(Phi)
    if not np.isfinite(cond) or cond > max_condition:
        raise IllConditionedError(
            f"the first-order eigenvector matrix is nearly defective (condition {cond:.3g})",
            advice="rigid-body or critically damped modes have no pole-residue form; use "
                   "receptance() or modal sums instead")
    n = system.n
    Psi = np.linalg.inv(Phi)
    Minv = np.linalg.inv(system.M)
    R = Phi[:n, :].T[:, :, None] * (Psi[:, n:] @ Minv)[:, None, :]
    order = np.lexsort((-lam.imag, np.abs(lam)))
    return Residues(eigenvalues=lam[order], residues=R[order])


def modal_impulse(roots: tuple[complex, complex], *, t) -> np.ndarray:
    """Unit-impulse response of :math:`(D - \\lambda_1)(D - \\lambda_2)u = \\delta(t)`.

    :math:`h = (e^{\\lambda_1 t} - e^{\\lambda_2 t})/(\\lambda_1 - \\lambda_2)`, evaluated as
    :math:`e^{\\lambda_1 t}\\,\\mathrm{expm1}(\\delta t)/\\delta` (δ = λ₂ − λ₁) so that equal roots
    give :math:`t e^{\\lambda t}` without cancellation. For an underdamped mode this is
    Gans Eq. 2.24a, :math:`e^{-\\zeta\\omega_n t}\\sin(\\omega_d t)/\\omega_d`.
    """
    t = np.asarray(t, dtype=float)
    l1, l2 = complex(roots[0]), complex(roots[1])
    d = l2 - l1
    if d == 0:
        h = t * np.exp(l1 * t)
    else:
        dt = d * t
        small = np.abs(dt) < 1e-8
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.where(small, t * (1 + dt / 2), np.expm1(dt) / d)
        h = np.exp(l1 * t) * ratio
    return h.real


def impulse_matrix(system: MCKSystem, *, t, modal: ModalResult | None = None) -> np.ndarray:
    """Displacements of every dof after a unit impulse in each input, :math:`u_j = \\delta(t)`
    (the whole matrix on a time grid; one channel of a chain with an error estimate is
    :func:`flexdyn.analysis.impulse.impulse_response`).

    Parameters
    ----------
    t : array_like, shape (n_t,)
        Times ≥ 0.

    Returns
    -------
    ndarray, shape (n_t, n, m)

    Notes
    -----
    Proportional damping: the modal sum :math:`\\sum_i v_i (v_i^T B) h_i(t)` with
    :func:`modal_impulse` (exact). Otherwise the first-order transition matrix
    :math:`e^{A t}[0; M^{-1}B]` (``scipy.linalg.expm``; one exponential per distinct
    step when the grid is uniform).
    """
    t = as_vector(t, field="t")
    if np.any(t < 0):
        raise InputError("times must be non-negative", field="t")
    r = modal if modal is not None else modal_analysis(system)
    if r.proportional:
        P = r.modal_input()  # (n, m)
        out = np.zeros((t.size, system.n, system.n_inputs))
        for i in range(system.n):
            h = modal_impulse((r.eigenvalues[2 * i], r.eigenvalues[2 * i + 1]), t=t)
            out += h[:, None, None] * (r.modes[:, i][:, None] * P[i][None, :])[None]
        return out
    A, Bx = system.first_order()
    x0 = Bx
    out = np.empty((t.size, system.n, system.n_inputs))
    steps = np.diff(t)
    uniform = t.size > 1 and np.allclose(steps, steps[0], rtol=1e-9, atol=0)
    if uniform:
        Phi = sla.expm(A * steps[0])
        x = sla.expm(A * t[0]) @ x0
        for k in range(t.size):
            out[k] = x[: system.n]
            x = Phi @ x
    else:
        for k, tk in enumerate(t):
            out[k] = (sla.expm(A * tk) @ x0)[: system.n]
    return out


def harmonic_response(system: MCKSystem, *, omega, force) -> np.ndarray:
    """Steady-state complex amplitudes ``Q`` for the input :math:`u = F e^{j\\omega t}`.

    Parameters
    ----------
    omega : array_like, shape (n_w,)
    force : array_like, shape (m,)
        Input amplitudes (complex allowed for phase).

    Returns
    -------
    ndarray of complex, shape (n_w, n): :math:`q(t) = \\mathrm{Re}(Q e^{j\\omega t})`.
    """
    F = np.atleast_1d(np.asarray(force, dtype=complex)).ravel()
    if F.size != system.n_inputs:
        raise InputError(f"must have {system.n_inputs} entries (one per input), got {F.size}",
                         field="force")
    return _solve_dynamic(system, _freqs(omega), (system.B @ F)[:, None])[:, :, 0]
