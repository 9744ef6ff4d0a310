"""The book's plants S1–S4, derived from their energies with :mod:`flexdyn.lumped.lagrangian`.

Parameters follow Gans (2015) as corrected in docs/sources.md (SI units). Derivations are cached per parameter set.

- S1 servo: inertia ``I`` on a DC motor, ``x = [θ, θ̇]`` (Gans Eq. 6.57).
- S2 magnetic suspension: ball ``z < 0`` under the magnet, force :math:`C_n i^2/z^n`,
  coil :math:`L\\,di/dt = -Ri + e` (Eq. 3.36–3.37), ``x = [z, ż, i]``.
- S3/S4 overhead crane or inverted pendulum on a cart driven by a wheel motor
  (:math:`v = -\\omega r`, Eq. 3.33), ``x = [y, θ, ẏ, θ̇(, i)]`` (Eq. 6.39, 6.44).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from flexdyn.lumped.lagrangian import TIME as t
from flexdyn.lumped.lagrangian import NumericModel, derive_equations, dynamicsymbols, motor_torque
from flexdyn.lumped.motor import DCMotor

__all__ = ["G", "servo", "maglev", "crane", "ROTOMAG", "TABLE_3_1", "TABLE_8_1", "TABLE_8_3",
           "TABLE_8_2", "TABLE_11_1"]

G = 9.81
"""Gravity used throughout the book [m/s²]."""

#: Rotomag 180 V, 1500 rpm, 1500 W, 11 A motor (Gans §3.5.1), K and R as rounded in the book
ROTOMAG = {"K": 0.868, "R": 4.0, "L": 0.01}
#: overhead crane, Table 3.1 / 6.1 (r = 0.3)
TABLE_3_1 = {"M": 100.0, "m": 50.0, "l": 2.0, "r": 0.3}
#: overhead crane, Table 8.1 (and §9.3, §10.3: r = 0.4)
TABLE_8_1 = {"M": 100.0, "m": 50.0, "l": 2.0, "r": 0.4}
#: inverted pendulum, Table 8.3 with r = 0.3 (docs/sources.md: printed 0.4)
TABLE_8_3 = {"M": 20.0, "m": 2.0, "l": 1.0, "r": 0.3}
#: magnetic suspension, Table 8.2 (n = 2)
TABLE_8_2 = {"m": 1.0, "n": 2, "Cn": 1.0, "R": 1.0, "L": 0.01, "z0": -0.5}
#: magnetic suspension, Table 11.1 and Ex. 3.16 (n = 4)
TABLE_11_1 = {"m": 1.0, "n": 4, "Cn": 1.0, "R": 1.0, "L": 0.01, "z0": -0.5}


@lru_cache(maxsize=None)
def servo(*, I: float = 10.0, K: float = 0.868, R: float = 4.0) -> NumericModel:
    """S1: :math:`I\\ddot\\theta = K(e - K\\dot\\theta)/R` (Eq. 3.32), input ``e``."""
    th = dynamicsymbols("theta")
    e, tau = sp.symbols("e tau")
    motor = DCMotor(K=K, R=R)
    s = derive_equations(T=I * th.diff(t) ** 2 / 2, work_rate=tau * th.diff(t),
                         forces={tau: motor_torque(motor, voltage=e, shaft_rate=th.diff(t))},
                         coordinates=[th], inputs=[e], name="servo")
    return s.numeric()


@lru_cache(maxsize=None)
def maglev(*, m: float = 1.0, n: int = 2, Cn: float = 1.0, R: float = 1.0,
           L: float = 0.01) -> NumericModel:
    """S2: :math:`m\\ddot z = C_n i^2/z^n - mg`, :math:`L\\,di/dt = e - Ri`."""
    z, i = dynamicsymbols("z i")
    e, Fm = sp.symbols("e F_m")
    s = derive_equations(T=m * z.diff(t) ** 2 / 2, V=m * G * z, work_rate=Fm * z.diff(t),
                         forces={Fm: Cn * i**2 / z**n}, coordinates=[z], inputs=[e],
                         extra_states={i: (e - R * i) / L}, name="magnetic suspension")
    return s.numeric()


@lru_cache(maxsize=None)
def crane(*, M: float, m: float, l: float, r: float, K: float = 0.868, R: float = 4.0,
          L: float | None = None, inverted: bool = False) -> NumericModel:
    """S3 (``L=None``) or S4 crane; ``inverted=True`` is the inverted pendulum on a cart.

    Cart mass ``M``, point bob ``m`` on a massless rod ``l`` (θ from the downward
    vertical; from the upward vertical when inverted), wheel (effective) radius ``r``.
    """
    y, th = dynamicsymbols("y theta")
    e, tau = sp.symbols("e tau")
    g = -G if inverted else G
    T = (M + m) * y.diff(t) ** 2 / 2 + m * l * sp.cos(th) * y.diff(t) * th.diff(t) \
        + m * l**2 * th.diff(t) ** 2 / 2
    V = -m * g * l * sp.cos(th)
    wheel = -y.diff(t) / r
    motor = DCMotor(K=K, R=R, L=L)
    extra = {}
    if motor.has_inductance:
        i = dynamicsymbols("i")
        torque = motor_torque(motor, voltage=e, shaft_rate=wheel, current=i)
        extra = {i: motor.current_rate(i, e, wheel)}
    else:
        torque = motor_torque(motor, voltage=e, shaft_rate=wheel)
    name = "inverted pendulum on a cart" if inverted else "overhead crane"
    s = derive_equations(T=T, V=V, work_rate=tau * wheel, coordinates=[y, th], inputs=[e],
                         forces={tau: torque}, extra_states=extra, name=name)
    return s.numeric()


def maglev_equilibrium(model: NumericModel, z0: float):
    """Equilibrium of S2 at position ``z0`` (< 0): current and voltage (Eq. 3.39)."""
    return model.equilibrium(fixed={"z": z0}, unknowns=["e"], guess={"i": 1.0, "e": 1.0})


def eig_sorted(A) -> np.ndarray:
    """Eigenvalues sorted by real part, then imaginary part."""
    lam = np.linalg.eigvals(np.asarray(A, dtype=float))
    tiny = 1e-12 * max(1.0, np.abs(lam).max())
    lam = np.where(np.abs(lam.imag) < tiny, lam.real + 0j, lam)
    lam = np.where(np.abs(lam.real) < tiny, 1j * lam.imag, lam) + 0.0
    return lam[np.lexsort((lam.imag, lam.real))]
