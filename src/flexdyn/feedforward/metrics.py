"""Tracking metrics of a run: RMS and peak error, pre-action time, peak torque, verdicts.

A run is flagged **unusable** when its RMS error exceeds half the motion, or its peak
torque is more than :data:`TORQUE_FACTOR` times the torque of the rigid-body inverse of the
reference (``J max |theta*''|``): numbers such as ZPETC's 170 m RMS error and 55,984 N m
on the paper's link are then printed with the reason, not as a result. A closed-loop run
is **stable** when its loop's sampled spectral radius is below one.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from flexdyn.feedforward.simulation import LoopResult

__all__ = ["TrackingMetrics", "tracking_metrics", "TORQUE_FACTOR"]

#: Peak torque beyond this multiple of the rigid-body inverse's marks a run unusable.
TORQUE_FACTOR = 100.0


@dataclass(frozen=True)
class TrackingMetrics:
    """Metrics of one method on one plant.

    Attributes
    ----------
    method : str
    loop : str or None
        The feedback loop (``None``: open loop).
    rms_error, peak_error : float
        RMS and maximum of ``|y - y*|`` over the whole grid (m), samples.
    pre_action_s : float
        Time before the reference starts from which ``|u| > threshold max|u|`` (s).
    peak_torque : float
        ``max |u|`` (N m).
    final_error : float
        ``|y - y*|`` at the last sample (m): drift or residual vibration.
    spectral_radius : float
        Of the closed loop (``nan`` open loop).
    stable : bool or None
        ``spectral_radius < 1`` (``None`` open loop).
    usable : bool
    warning : str
        Why the run is unusable (empty otherwise).
    """

    method: str
    loop: str | None
    rms_error: float
    peak_error: float
    pre_action_s: float
    peak_torque: float
    final_error: float
    spectral_radius: float = float("nan")
    stable: bool | None = None
    usable: bool = True
    warning: str = ""

    @property
    def feedback(self) -> bool:
        return self.loop is not None

    def to_dict(self) -> dict:
        d = asdict(self)
        d["feedback"] = self.loop
        if not math.isfinite(self.spectral_radius):
            d["spectral_radius"] = None
        return d


def tracking_metrics(*, result: LoopResult, method: str, threshold: float = 1e-3,
                     spectral_radius: float = float("nan"), distance: float | None = None,
                     rigid_torque: float | None = None) -> TrackingMetrics:
    """Compute :class:`TrackingMetrics` of a :class:`LoopResult`.

    ``threshold``: relative torque level defining the start of the pre-action;
    ``distance``, ``rigid_torque``: the motion and the rigid-body inverse's peak torque
    for the usability verdict (module docstring).
    """
    e = result.error
    u = result.u
    peak_u = float(np.max(np.abs(u))) if u.size else 0.0
    pre = 0.0
    if peak_u > 0:
        active = np.nonzero(np.abs(u) > threshold * peak_u)[0]
        if active.size:
            t0 = result.t[active[0]]
            pre = float(max(0.0, -t0))
    with np.errstate(over="ignore", invalid="ignore"):
        rms = float(np.sqrt(np.mean(e ** 2)))
    warn = []
    if not np.all(np.isfinite(e)):
        warn.append("the response is not finite")
    if distance is not None and rms > 0.5 * abs(distance):
        warn.append(f"RMS error {rms:.3g} m exceeds half the motion ({abs(distance):g} m)")
    if rigid_torque and peak_u > TORQUE_FACTOR * rigid_torque:
        warn.append(f"peak torque {peak_u:.4g} N m is {peak_u / rigid_torque:.0f} x the "
                    f"rigid-body inverse's {rigid_torque:.3g} N m")
    closed = result.loop is not None
    return TrackingMetrics(method=method, loop=result.loop, rms_error=rms,
                           peak_error=float(np.max(np.abs(e))), pre_action_s=pre,
                           peak_torque=peak_u, final_error=float(abs(e[-1])),
                           spectral_radius=float(spectral_radius),
                           stable=bool(spectral_radius < 1.0) if closed else None,
                           usable=not warn, warning="; ".join(warn))
