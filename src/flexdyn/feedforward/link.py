"""The rotating Timoshenko link of Macchelli & Melchiorri: parameters and rigid mode.

A uniform beam ``0 <= z <= L`` pinned at the hub ``z = 0`` (``w(0) = 0``), driven by a
hub torque ``u = tau_q`` (a couple acting on the cross-section rotation ``psi(0)``),
free at the tip. The output is the absolute tip position ``y = w~(L)`` (rigid rotation
plus elastic deflection). Sign conventions follow the paper (``M = -EI psi'``,
``Q = kGA (w' - psi)``); in :mod:`flexdyn.tmm` terms the torque is the couple input
``"0:M"`` of ``Chain([TimoshenkoBeam], left="pinned", right="free")`` and ``y`` is the
output ``"right:w"``.

Rigid mode (paper eqs. 16-17)::

    J_theta = int_0^L (rho I + rho A z^2) dz = rhoI L + rhoA L^3 / 3,   J_theta theta'' = u
    theta   = int_0^L (rhoI psi~ + rhoA z w~) dz / J_theta
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexdyn.errors import ModelError

__all__ = ["RotatingLink", "rigid_angle"]


def _positive(value, name):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or value <= 0:
        raise ModelError(f"must be a positive finite number (got {value!r})", item="link",
                         field=name)
    return float(value)


@dataclass(frozen=True, kw_only=True)
class RotatingLink:
    """A uniform pinned-free Timoshenko link driven by a hub torque.

    Parameters
    ----------
    length : float
        ``L`` (m).
    EI : float
        Bending stiffness (N m^2).
    kGA : float
        Shear stiffness ``k G A`` (N).
    mass_per_length : float
        ``rho A`` (kg/m).
    rotary_inertia_per_length : float
        ``rho I`` (kg m).
    name : str
        Used in reports.
    """

    length: float
    EI: float
    kGA: float
    mass_per_length: float
    rotary_inertia_per_length: float
    name: str = "link"

    def __post_init__(self):
        for f in ("length", "EI", "kGA", "mass_per_length", "rotary_inertia_per_length"):
            object.__setattr__(self, f, _positive(getattr(self, f), f))

    @classmethod
    def from_section(cls, *, length: float, E: float, G: float, density: float, width: float,
                     height: float, shear_coefficient: float | None = None,
                     name: str = "link") -> "RotatingLink":
        """Solid rectangular link (``height`` in the plane of motion).

        ``shear_coefficient`` defaults to Cowper's ``10(1 + nu)/(12 + 11 nu)`` with
        ``nu = E/(2G) - 1`` (0.851 for ``E/G = 8/3``); the paper uses ``k = 0.85``.
        """
        for f, v in (("E", E), ("G", G), ("density", density), ("width", width),
                     ("height", height)):
            _positive(v, f)
        area = width * height
        inertia = width * height**3 / 12.0
        if shear_coefficient is None:
            nu = E / (2.0 * G) - 1.0
            shear_coefficient = 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)
        k = _positive(shear_coefficient, "shear_coefficient")
        return cls(length=length, EI=E * inertia, kGA=k * G * area,
                   mass_per_length=density * area, rotary_inertia_per_length=density * inertia,
                   name=name)

    # ---------------------------------------------------------------- derived
    @property
    def r0_squared(self) -> float:
        """Squared radius of gyration ``r0^2 = I/A = rhoI/rhoA`` (m^2)."""
        return self.rotary_inertia_per_length / self.mass_per_length

    @property
    def J_theta(self) -> float:
        """Hub inertia of the rigid link, eq. (16): ``rhoI L + rhoA L^3/3`` (kg m^2)."""
        L = self.length
        return self.rotary_inertia_per_length * L + self.mass_per_length * L**3 / 3.0

    @property
    def cutoff_omega(self) -> float:
        """``sqrt(kGA/rhoI)`` (rad/s): above it the frequency equation switches to (21)."""
        return math.sqrt(self.kGA / self.rotary_inertia_per_length)

    @property
    def b_per_omega(self) -> float:
        """``b / omega = L^2 sqrt(rhoA/EI)`` (Huang's frequency parameter, Table 1)."""
        return self.length**2 * math.sqrt(self.mass_per_length / self.EI)

    @property
    def huang_r2(self) -> float:
        """``r^2 = I/(A L^2)`` (Table 1)."""
        return self.r0_squared / self.length**2

    @property
    def huang_s2(self) -> float:
        """``s^2 = EI/(kAG L^2)`` (Table 1)."""
        return self.EI / (self.kGA * self.length**2)

    def chain(self):
        """The same link as a transfer-matrix chain (torque = ``"0:M"``, tip = ``"right:w"``)."""
        from flexdyn.model import Chain, TimoshenkoBeam

        beam = TimoshenkoBeam(length=self.length, EI=self.EI, kGA=self.kGA,
                              mass_per_length=self.mass_per_length,
                              rotary_inertia_per_length=self.rotary_inertia_per_length)
        return Chain([beam], left="pinned", right="free", name=self.name)

    def parameters(self) -> dict:
        """Plain dictionary of the physical parameters and derived quantities."""
        return {"length": self.length, "EI": self.EI, "kGA": self.kGA,
                "mass_per_length": self.mass_per_length,
                "rotary_inertia_per_length": self.rotary_inertia_per_length,
                "J_theta": self.J_theta, "cutoff_omega": self.cutoff_omega}


def rigid_angle(*, link: RotatingLink, z, w, psi, weights) -> np.ndarray:
    """Weighted-average rotation ``theta`` of a configuration, eq. (17).

    Parameters
    ----------
    link : RotatingLink
    z, weights : ndarray (n,)
        Quadrature nodes on ``[0, L]`` and weights.
    w, psi : ndarray (..., n)
        Absolute deflection ``w~`` and section rotation ``psi~`` at the nodes.

    Returns
    -------
    ndarray (...)
        ``int (rhoI psi~ + rhoA z w~) dz / J_theta``.
    """
    integrand = link.rotary_inertia_per_length * np.asarray(psi) + \
        link.mass_per_length * np.asarray(z) * np.asarray(w)
    return integrand @ np.asarray(weights) / link.J_theta
