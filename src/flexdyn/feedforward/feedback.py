"""Digital feedback loops for the tracking study, each with its closed-loop stability.

Every loop is a discrete controller on the deviations ``dy = y_m - r`` of the measured
outputs from their references (``r``: the reference itself for the tip, the design
model's prediction under the feed-forward for the others), and adds ``du`` to the
feed-forward torque::

    z[k+1] = A_c z[k] + B_c dy[k],     u[k] = u_ff[k] + C_c z[k] + D_c dy[k]

* ``tip_pd`` -- the paper's PD on the tip error ``e = y* - y``:
  ``u = u_ff + kp e + kd (e[k] - e[k-1]) / T`` (``kp = 0.55``, ``kd = 0.001`` in the paper;
  non-collocated: the sampled loop can be unstable, and is for the paper's link);
* ``hub_pd`` -- the same law on the hub angle (collocated: torque and angle at the same
  place, the loop is passive and stable for this plant class when the gains are moderate
  against the sampling rate). Default gains from a rigid-body design: ``kp = J w_c^2``,
  ``kd = 2 zeta w_c J`` with ``J = 1 / R_2`` of the hub channel, ``zeta = 0.7`` and
  ``w_c = min(0.3 omega_1, 0.1 pi / T)``;
* ``lqr`` -- state feedback on the design modal model with a Kalman predictor
  (python-control ``dlqr`` and ``dlqe``) measuring the tip and the hub; weights from the
  maneuver: tip ``(0.01 d)^-2``, hub ``(0.01 d / L_r)^-2``, torque ``u_r^-2``.

The closed-loop spectral radius is computed on the simulation plant (FE prototype or the
exact arm's modal model), with the plant sampled before the new torque is applied
(:mod:`flexdyn.feedforward.plant`): :func:`spectral_radius`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flexdyn.errors import InputError

__all__ = ["Loop", "LOOP_KINDS", "pd_loop", "lqr_loop", "spectral_radius"]

LOOP_KINDS = ("hub_pd", "tip_pd", "lqr")


@dataclass(frozen=True, eq=False)
class Loop:
    """A digital feedback loop (module docstring).

    Attributes
    ----------
    kind : str
    measured : tuple of str
        Plant outputs it measures, e.g. ``("tip",)``.
    Ac, Bc, Cc, Dc : ndarray
    gains : dict
        ``kp``, ``kd`` (PD) or the norms of ``K``, ``L`` (LQR), for reports.
    note : str
    """

    kind: str
    measured: tuple
    Ac: np.ndarray
    Bc: np.ndarray
    Cc: np.ndarray
    Dc: np.ndarray
    gains: dict = field(default_factory=dict)
    note: str = ""

    @property
    def name(self) -> str:
        return self.kind

    def describe(self) -> str:
        if self.kind in ("tip_pd", "hub_pd"):
            return (f"{self.kind} (kp = {self.gains['kp']:.6g}, kd = {self.gains['kd']:.6g})"
                    + (f"; {self.note}" if self.note else ""))
        return f"{self.kind}: {self.note}"


def pd_loop(*, kind: str, kp: float, kd: float, dt: float, note: str = "") -> Loop:
    """PD on ``e = r - y_m`` (``tip_pd``: tip; ``hub_pd``: hub angle)."""
    if kind not in ("tip_pd", "hub_pd"):
        raise InputError(f"not a PD loop kind: {kind!r}", item="feedback", field="kind")
    for name, v in (("kp", kp), ("kd", kd)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                or v < 0:
            raise InputError(f"must be a number >= 0 (got {v!r})", item="feedback", field=name)
    return Loop(kind=kind, measured=("tip",) if kind == "tip_pd" else ("hub",),
                Ac=np.zeros((1, 1)), Bc=np.ones((1, 1)), Cc=np.array([[kd / dt]]),
                Dc=np.array([[-(kp + kd / dt)]]), gains={"kp": float(kp), "kd": float(kd)},
                note=note)


def lqr_loop(*, Ad, Bd, Cd, Dd, dt: float, q_tip: float, q_hub: float, r_u: float,
             note: str = "") -> Loop:
    """LQR + Kalman predictor on a discrete design model measuring ``(tip, hub)``.

    ``x[k+1] = Ad x + Bd u``, ``y_m[k] = Cd x[k] + Dd u[k-1]`` (the design model is
    augmented with ``u[k-1]`` when ``Dd != 0``).
    """
    import control

    Ad, Bd, Cd, Dd = (np.atleast_2d(np.asarray(a, float)) for a in (Ad, Bd, Cd, Dd))
    n = Ad.shape[0]
    if np.any(Dd):
        A = np.block([[Ad, np.zeros((n, 1))], [np.zeros((1, n)), np.zeros((1, 1))]])
        B = np.vstack([Bd, np.ones((1, 1))])
        C = np.hstack([Cd, Dd])
    else:
        A, B, C = Ad, Bd, Cd
    m = A.shape[0]
    # scale states (x = S xs) so that B and the weighted C are of order one: the Riccati
    # solvers need it for modal models whose states differ by many orders of magnitude
    sw = np.sqrt(np.array([q_tip, q_hub]))
    Sd = np.maximum(np.abs(B[:, 0]) / np.sqrt(r_u) ** -1, 1e-300)
    Sd = 1.0 / np.maximum(np.max(np.abs(C * sw[:, None]), axis=0), 1e-12 * np.max(
        np.abs(C * sw[:, None])))
    As, Bs, Cs = A * (1 / Sd)[:, None] * Sd[None, :], B / Sd[:, None], C * Sd[None, :]
    W = np.diag([q_tip, q_hub])
    Q = Cs.T @ W @ Cs
    Q = 0.5 * (Q + Q.T) + 1e-9 * np.max(np.abs(np.diag(Q))) * np.eye(m)
    Ks, _, _ = control.dlqr(As, Bs, Q, np.array([[r_u]]))
    # Kalman predictor: torque disturbance of 10 % of the scale, sensors 10 % of theirs
    QN = np.array([[0.01 / r_u]])
    RN = np.diag([1e-2 / q_tip, 1e-2 / q_hub])
    Ls, _, _ = control.dlqe(As, Bs, Cs, QN, RN)
    K = np.asarray(Ks) / Sd[None, :]
    L = Sd[:, None] * np.asarray(Ls)
    Ac = A - B @ K - L @ C
    return Loop(kind="lqr", measured=("tip", "hub"), Ac=Ac, Bc=L, Cc=-K,
                Dc=np.zeros((1, 2)), gains={"K_norm": float(np.linalg.norm(K)),
                                            "L_norm": float(np.linalg.norm(L)),
                                            "states": int(m)}, note=note)


def spectral_radius(*, plant, loop: Loop, outputs: dict) -> float:
    """Largest ``|z|`` of the sampled closed loop of ``plant`` and ``loop``.

    ``outputs`` maps the loop's measured names to the plant's output rows. State
    ``[x, u[k-1], z]``: ``y_m = C x + d u[k-1]``, ``u = C_c z + D_c y_m``,
    ``x+ = Phi x + Gamma u``, ``z+ = A_c z + B_c y_m``.
    """
    Phi, Gam, C, d = plant.matrices()
    rows = [outputs[m] for m in loop.measured]
    Cm, dm = C[rows], d[rows][:, None]
    n, nc = Phi.shape[0], loop.Ac.shape[0]
    # u = Dc Cm x + Dc dm up + Cc z
    ux = loop.Dc @ Cm
    uu = loop.Dc @ dm
    uz = loop.Cc
    M = np.zeros((n + 1 + nc, n + 1 + nc))
    M[:n, :n] = Phi + Gam @ ux
    M[:n, n:n + 1] = Gam @ uu
    M[:n, n + 1:] = Gam @ uz
    M[n, :n], M[n, n], M[n, n + 1:] = ux[0], uu[0, 0], uz[0]
    M[n + 1:, :n] = loop.Bc @ Cm
    M[n + 1:, n:n + 1] = loop.Bc @ dm
    M[n + 1:, n + 1:] = loop.Ac
    return float(np.max(np.abs(np.linalg.eigvals(M))))
