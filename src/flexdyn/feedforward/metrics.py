"""Tracking metrics of a run: RMS and peak error, pre-action time, peak torque."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from flexdyn.feedforward.simulation import LoopResult

__all__ = ["TrackingMetrics", "tracking_metrics"]


@dataclass(frozen=True)
class TrackingMetrics:
    """Metrics of one method on one plant.

    Attributes
    ----------
    method : str
    feedback : bool
        Whether the PD loop was closed.
    rms_error, peak_error : float
        RMS and maximum of ``|y - y*|`` over the whole grid (m), samples.
    pre_action_s : float
        Time before the reference starts from which ``|u| > threshold max|u|`` (s).
    peak_torque : float
        ``max |u|`` (N m).
    final_error : float
        ``|y - y*|`` at the last sample (m): drift or residual vibration.
    """

    method: str
    feedback: bool
    rms_error: float
    peak_error: float
    pre_action_s: float
    peak_torque: float
    final_error: float

    def to_dict(self) -> dict:
        return asdict(self)


def tracking_metrics(*, result: LoopResult, method: str, threshold: float = 1e-3
                     ) -> TrackingMetrics:
    """Compute :class:`TrackingMetrics` of a :class:`LoopResult`.

    ``threshold``: relative torque level defining the start of the pre-action.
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
    return TrackingMetrics(method=method, feedback=bool(result.kp or result.kd),
                           rms_error=float(np.sqrt(np.mean(e**2))),
                           peak_error=float(np.max(np.abs(e))), pre_action_s=pre,
                           peak_torque=peak_u, final_error=float(abs(e[-1])))
