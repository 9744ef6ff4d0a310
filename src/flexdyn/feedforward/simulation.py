"""Sampled-data tracking simulation: feed-forward plus an optional digital feedback loop.

At each sample ``k`` the plant outputs ``y[k]`` are measured (tip position, hub angle,
...), the loop (:mod:`flexdyn.feedforward.feedback`) computes ``du[k]`` from the measured
deviations ``y_m[k] - r[k]`` and the held torque is ``u[k] = u_ff[k] + du[k]``. The plant is
given by its exact discrete pulse response (``y[k]`` depends on ``u[k-1]`` and earlier):
``y[k] = sum_{j>=1} g[j] u[k-j]``. The paper's loop (Fig. 3) is the ``tip_pd`` loop.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexdyn.errors import InputError

__all__ = ["LoopResult", "simulate_tracking"]


@dataclass(frozen=True, eq=False)
class LoopResult:
    """Sampled signals of one tracking run (all arrays of the same length).

    Attributes
    ----------
    t : ndarray
        Sample times (s); the reference starts at ``t = 0``.
    y, y_ref, u, u_ff : ndarray
        Tip position (m), reference (m), total and feed-forward torque (N m).
    loop : str or None
        Name of the feedback loop (``None``: open loop).
    measured : dict
        Other measured outputs (e.g. ``hub``) by name.
    """

    t: np.ndarray
    y: np.ndarray
    y_ref: np.ndarray
    u: np.ndarray
    u_ff: np.ndarray
    loop: str | None = None
    measured: dict = field(default_factory=dict)

    @property
    def error(self) -> np.ndarray:
        """Tracking error ``y - y*`` (m)."""
        return self.y - self.y_ref

    @property
    def closed(self) -> bool:
        return self.loop is not None


def _convolve_outputs(u, g):
    n = u.size
    return np.column_stack([np.convolve(u, g[:, i])[:n] for i in range(g.shape[1])])


def simulate_tracking(*, pulse, outputs: dict, y_ref, k_start: int, dt: float, u_ff=None,
                      loop=None, references: dict | None = None) -> LoopResult:
    """Run the loop from rest on the grid ``k = k_start .. k_start + len(y_ref) - 1``.

    Parameters
    ----------
    pulse : ndarray (n, p)
        The plant's pulse response (:meth:`DiscreteModalPlant.pulse_response`), at least
        as long as ``y_ref``.
    outputs : dict
        ``name -> column of pulse``; must contain ``tip``.
    y_ref : array_like
        Tip reference at the samples.
    k_start : int
        Index of the first sample (``t = k dt``).
    dt : float
        Sampling time (s).
    u_ff : array_like, optional
        Feed-forward torque (zero if omitted: feedback alone).
    loop : Loop, optional
        Feedback loop (open loop if omitted).
    references : dict, optional
        ``name -> reference`` of each measured output other than ``tip`` (default zero).
    """
    y_ref = np.asarray(y_ref, dtype=float)
    n = y_ref.size
    u_ff = np.zeros(n) if u_ff is None else np.asarray(u_ff, dtype=float)
    if u_ff.shape != y_ref.shape:
        raise InputError(f"u_ff has {u_ff.size} samples, y_ref {n}", item="simulate_tracking")
    g = np.asarray(pulse, dtype=float)[:n]
    t = (k_start + np.arange(n)) * dt
    names = list(outputs)
    cols = [outputs[m] for m in names]
    if loop is None:
        Y = _convolve_outputs(u_ff, g[:, cols])
        return LoopResult(t=t, y=Y[:, names.index("tip")], y_ref=y_ref, u=u_ff.copy(),
                          u_ff=u_ff, loop=None,
                          measured={m: Y[:, i] for i, m in enumerate(names) if m != "tip"})
    refs = {"tip": y_ref, **(references or {})}
    R = np.column_stack([refs.get(m, np.zeros(n)) for m in loop.measured])
    mi = [names.index(m) for m in loop.measured]
    Y = np.zeros((n, len(names)))
    u = np.zeros(n)
    z = np.zeros(loop.Ac.shape[0])
    gr = g[1:, cols]                                    # (n - 1, p)
    Cc, Dc = loop.Cc[0], loop.Dc[0]
    with np.errstate(over="ignore", invalid="ignore"):     # an unstable loop diverges
        for k in range(n):
            if k:
                Y[k] = u[k - 1::-1] @ gr[:k]
            dy = Y[k, mi] - R[k]
            u[k] = u_ff[k] + Cc @ z + Dc @ dy
            z = loop.Ac @ z + loop.Bc @ dy
    return LoopResult(t=t, y=Y[:, names.index("tip")], y_ref=y_ref, u=u, u_ff=u_ff,
                      loop=loop.name,
                      measured={m: Y[:, i] for i, m in enumerate(names) if m != "tip"})
