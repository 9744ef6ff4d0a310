"""Permanent-magnet DC motor model (Gans 2015, §3.5.1).

Armature circuit :math:`e - K\\omega = L\\,di/dt + R i` (Eq. 3.29), torque :math:`\\tau = K i`.
In the low-inductance limit :math:`\\tau = K(e - K\\omega)/R` (Eq. 3.30). The methods accept
floats, numpy arrays or sympy expressions (they are plain arithmetic), so the same motor
feeds :func:`flexdyn.lumped.lagrangian.derive_equations` as a generalized force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flexdyn.errors import InputError

__all__ = ["DCMotor", "RPM"]

RPM = 2.0 * math.pi / 60.0
"""One revolution per minute in rad/s."""


def _positive(value, field: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError("expected a number", item="DC motor", field=field) from None
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"must be a positive finite number, got {value!r}", item="DC motor",
                         field=field)
    return v


@dataclass(frozen=True)
class DCMotor:
    """A DC motor with motor constant ``K`` [N·m/A = V·s], resistance ``R`` [Ω], inductance ``L`` [H].

    ``L = None`` (or 0) selects the low-inductance model, in which the current follows the
    voltage instantly.

    Examples
    --------
    The Rotomag 180 V, 1500 rpm, 1500 W, 11 A motor of Gans §3.5.1:

    >>> m = DCMotor.from_nameplate(voltage=180, speed=1500 * RPM, power=1500, current=11)
    >>> round(m.K, 3), round(m.R, 2), round(m.no_load_speed(180))
    (0.868, 3.97, 207)
    """

    K: float
    R: float
    L: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "K", _positive(self.K, "K"))
        object.__setattr__(self, "R", _positive(self.R, "R"))
        if self.L is not None:
            L = float(self.L)
            if not math.isfinite(L) or L < 0:
                raise InputError(f"must be >= 0, got {self.L!r}", item="DC motor", field="L")
            object.__setattr__(self, "L", L if L > 0 else None)

    @classmethod
    def from_nameplate(cls, *, voltage: float, speed: float, power: float, current: float,
                       L: float | None = None) -> "DCMotor":
        """From rated voltage, speed [rad/s], power [W] and current [A] (Gans §3.5.1).

        Back emf :math:`e_b = P/i`, :math:`K = e_b/\\omega`, and from
        :math:`\\tau = P/\\omega = K(e - e_b)/R`: :math:`R = K(e - e_b)/\\tau = (e - e_b)/i`.
        """
        e = _positive(voltage, "voltage")
        w = _positive(speed, "speed")
        P = _positive(power, "power")
        i = _positive(current, "current")
        eb = P / i
        if eb >= e:
            raise InputError(f"back emf P/i = {eb:.4g} V must be below the voltage {e:.4g} V",
                             item="DC motor nameplate", field="power")
        K = eb / w
        tau = P / w
        return cls(K=K, R=K * (e - eb) / tau, L=L)

    @classmethod
    def from_no_load_and_stall(cls, *, voltage: float, no_load_speed: float,
                               stall_torque: float, L: float | None = None) -> "DCMotor":
        """From no-load speed ω_M [rad/s] and stall torque τ_M [N·m] at ``voltage``.

        :math:`K = e/\\omega_M`, :math:`R = K e/\\tau_M = e^2/(\\omega_M\\tau_M)` (Gans §3.5.1).
        """
        e = _positive(voltage, "voltage")
        wM = _positive(no_load_speed, "no_load_speed")
        tM = _positive(stall_torque, "stall_torque")
        K = e / wM
        return cls(K=K, R=K * e / tM, L=L)

    @property
    def has_inductance(self) -> bool:
        """True when the current is a state (``L > 0``)."""
        return self.L is not None

    def torque(self, voltage, speed):
        """Low-inductance torque :math:`K(e - K\\omega)/R` (Eq. 3.30)."""
        return self.K * (voltage - self.K * speed) / self.R

    def torque_from_current(self, current):
        """Torque :math:`K i`."""
        return self.K * current

    def current_rate(self, current, voltage, speed):
        """:math:`di/dt = (e - R i - K\\omega)/L` (Eq. 3.29); needs ``L > 0``."""
        if self.L is None:
            raise InputError("the low-inductance motor has no current equation", item="DC motor",
                             field="L")
        return (voltage - self.R * current - self.K * speed) / self.L

    def no_load_speed(self, voltage: float) -> float:
        """Speed at zero torque, :math:`e/K`."""
        return voltage / self.K

    def stall_torque(self, voltage: float) -> float:
        """Torque at zero speed, :math:`K e/R`."""
        return self.K * voltage / self.R
