"""PID gains by pole placement (Gans 2015, §7.1.2).

Plant :math:`\\ddot y + a_1\\dot y + a_2 y = b_0 u` (Eq. 7.8a) with
:math:`u = -g_P y - g_D\\dot y - g_I\\int y`; with :math:`z = \\int y` the closed loop is
:math:`\\dddot z + (a_1 + b_0g_D)\\ddot z + (a_2 + b_0g_P)\\dot z + b_0g_I z = 0` (Eq. 7.11).
Matching :math:`\\prod(s - s_i)` gives the gains; for the double integrator with BW3
poles of radius ω_r: :math:`g_D = (1+\\sqrt2)\\omega_r`, :math:`g_P = (1+\\sqrt2)\\omega_r^2`,
:math:`g_I = \\omega_r^3`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.control.placement import characteristic_coefficients
from flexdyn.errors import InputError
from flexdyn.lumped._checks import as_poles

__all__ = ["PIDGains", "pid_by_pole_placement"]


@dataclass(frozen=True)
class PIDGains:
    """Proportional, integral and derivative gains (``u = -P y - I ∫y - D ẏ``)."""

    P: float
    I: float
    D: float

    def closed_loop_matrix(self, *, a1: float = 0.0, a2: float = 0.0, b0: float = 1.0):
        """State matrix of ``[∫y, y, ẏ]`` under the PID law (for checking the poles)."""
        return np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0],
                         [-b0 * self.I, -(a2 + b0 * self.P), -(a1 + b0 * self.D)]])


def pid_by_pole_placement(*, poles, a1: float = 0.0, a2: float = 0.0,
                          b0: float = 1.0) -> PIDGains:
    """PID gains placing the three closed-loop poles (Eq. 7.11 and the line after).

    Examples
    --------
    >>> from flexdyn.control.poles import butterworth_poles
    >>> g = pid_by_pole_placement(poles=butterworth_poles(3, radius=2.0))
    >>> round(g.D, 12), round(g.P, 12), round(g.I, 12)
    (4.828427124746, 9.656854249492, 8.0)
    """
    p = as_poles(poles, size=3)
    if b0 == 0 or not np.isfinite(b0):
        raise InputError("input gain must be nonzero", field="b0")
    d0, d1, d2 = characteristic_coefficients(p)
    return PIDGains(P=float((d1 - a2) / b0), I=float(d0 / b0), D=float((d2 - a1) / b0))
