"""Test helper: the motor-driven crane built from its energies."""

import sympy as sp

from flexdyn.lumped.lagrangian import TIME as t
from flexdyn.lumped.lagrangian import derive_equations, dynamicsymbols, motor_torque

G = 9.81


def crane_model(motor, *, M=100.0, m=50.0, l=2.0, r=0.4):
    y, th = dynamicsymbols("y theta")
    e, tau = sp.symbols("e tau")
    T = (M + m) * y.diff(t) ** 2 / 2 + m * l * sp.cos(th) * y.diff(t) * th.diff(t) \
        + m * l**2 * th.diff(t) ** 2 / 2
    wheel = -y.diff(t) / r
    s = derive_equations(T=T, V=-m * G * l * sp.cos(th), work_rate=tau * wheel,
                         coordinates=[y, th], inputs=[e],
                         forces={tau: motor_torque(motor, voltage=e, shaft_rate=wheel)})
    return s.numeric()
