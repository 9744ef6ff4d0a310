"""Sampled-data tracking simulation: feed-forward plus the paper's digital PD.

Loop (paper Fig. 3, with the reference known in advance): at each sample ``k`` the tip
position ``y[k]`` is measured, ``e[k] = y*[k] - y[k]``, and the held torque is

    u[k] = u_ff[k] + kp e[k] + kd (e[k] - e[k-1]) / T

(``kp = 0.55``, ``kd = 0.001`` in the paper). The plant is strictly proper
(``y[k]`` depends on ``u[k-1]`` and earlier), given by its exact discrete impulse
response, so the loop is ``y[k] = sum_{j>=1} g[j] u[k-j]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.errors import InputError
from flexdyn.feedforward.fe_model import DiscreteModalPlant

__all__ = ["LoopResult", "simulate_tracking", "closed_loop_spectral_radius"]


@dataclass(frozen=True, eq=False)
class LoopResult:
    """Sampled signals of one tracking run (all arrays of the same length).

    Attributes
    ----------
    t : ndarray
        Sample times (s); the reference starts at ``t = 0``.
    y, y_ref, u, u_ff : ndarray
        Tip position (m), reference (m), total and feed-forward torque (N m).
    kp, kd : float
    """

    t: np.ndarray
    y: np.ndarray
    y_ref: np.ndarray
    u: np.ndarray
    u_ff: np.ndarray
    kp: float
    kd: float

    @property
    def error(self) -> np.ndarray:
        """Tracking error ``y - y*`` (m)."""
        return self.y - self.y_ref


def simulate_tracking(*, plant: DiscreteModalPlant, y_ref, k_start: int, u_ff=None,
                      kp: float = 0.0, kd: float = 0.0,
                      impulse: np.ndarray | None = None) -> LoopResult:
    """Run the loop from rest on the grid ``k = k_start .. k_start + len(y_ref) - 1``.

    Parameters
    ----------
    plant : DiscreteModalPlant
    y_ref : array_like
        Reference at the samples.
    k_start : int
        Index of the first sample (``t = k dt``).
    u_ff : array_like, optional
        Feed-forward torque (zero if omitted: feedback alone).
    kp, kd : float
        PD gains (N m/m, N m s/m); ``0, 0`` runs open loop.
    impulse : ndarray, optional
        Precomputed ``plant.impulse_response(len(y_ref))``.
    """
    y_ref = np.asarray(y_ref, dtype=float)
    n = y_ref.size
    u_ff = np.zeros(n) if u_ff is None else np.asarray(u_ff, dtype=float)
    if u_ff.shape != y_ref.shape:
        raise InputError(f"u_ff has {u_ff.size} samples, y_ref {n}", item="simulate_tracking")
    g = plant.impulse_response(n) if impulse is None else impulse
    dt = plant.dt
    t = (k_start + np.arange(n)) * dt
    if kp == 0.0 and kd == 0.0:
        y = np.convolve(u_ff, g)[:n]
        return LoopResult(t=t, y=y, y_ref=y_ref, u=u_ff.copy(), u_ff=u_ff, kp=0.0, kd=0.0)
    y = np.zeros(n)
    u = np.zeros(n)
    e_prev = 0.0
    gr = g[1:]
    for k in range(n):
        if k:
            y[k] = gr[:k] @ u[k - 1::-1]
        e = y_ref[k] - y[k]
        u[k] = u_ff[k] + kp * e + kd * (e - e_prev) / dt
        e_prev = e
    return LoopResult(t=t, y=y, y_ref=y_ref, u=u, u_ff=u_ff, kp=float(kp), kd=float(kd))


def closed_loop_spectral_radius(*, plant: DiscreteModalPlant, kp: float, kd: float) -> float:
    """Spectral radius of the sampled loop with the PD (``<= 1``: not unstable).

    State ``[x, e[k-1]]``: ``x+ = (Phi - Gamma (kp + kd/T) C) x - Gamma (kd/T) m``,
    ``m+ = -C x``.
    """
    Phi, Gam, C = plant.matrices()
    dt = plant.dt
    n = Phi.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = Phi - Gam @ C * (kp + kd / dt)
    M[:n, n] = -Gam[:, 0] * kd / dt
    M[n, :n] = -C[0]
    return float(np.max(np.abs(np.linalg.eigvals(M))))
