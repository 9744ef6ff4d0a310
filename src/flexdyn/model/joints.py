"""Feedback-controlled rotary joints (Book 1976, element table: "controlled rotary joint").

The joint torque is minus the controller transfer function times the joint angle
(collocated): ``tau = -C(s) theta``. Seen from the structure, a joint is a rotational
impedance ``Z(s)``:

* rigid shaft:     ``Z = n^2 (J_m s^2 + C(s))``  (motor inertia ``J_m`` behind a gear
  of ratio ``n``: joint angle = motor angle / n);
* flexible shaft ``k_s`` between gear and link: the motor branch and the shaft in
  series, ``Z = n^2 Z_m k_s / (n^2 Z_m + k_s)``, ``Z_m = J_m s^2 + C(s)``.

``to: ground`` (base joint): a moment jump ``Z(s) psi`` at the station (a rotational
"spring" of impedance ``Z`` to ground). ``to: link`` (elbow joint): the slope jumps by
``M / Z(s)`` (a hinge of impedance ``Z``).

``Z = N_Z(s) / D_Z(s)`` is rational; the zeros of ``D_Z`` are poles of the chain's
dynamic stiffness, which the complex-eigenvalue search removes by multiplying the
characteristic function by ``D_Z`` (:mod:`flexdyn.tmm.program`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import ClassVar

import numpy as np

from flexdyn.errors import ModelError
from flexdyn.model.elements import Element, _check
from flexdyn.tmm import ops as O
from flexdyn.tmm.kinds import kind_of

__all__ = ["Controller", "Joint", "rigid_inertia_outboard", "rigid_pd_joint"]


def _poly(c, name):
    if isinstance(c, (int, float)):
        c = [c]
    try:
        arr = np.array([float(x) for x in c])
    except (TypeError, ValueError):
        raise ModelError(f"must be a list of numbers (got {c!r})", field=name) from None
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ModelError(f"must be a non-empty list of finite numbers (got {c!r})", field=name)
    nz = np.flatnonzero(arr != 0)
    if nz.size == 0:
        return np.zeros(1)
    return arr[nz[0]:]


@dataclass(frozen=True, kw_only=True)
class Controller:
    """A proper controller transfer function ``C(s) = num(s) / den(s)``.

    Coefficients in descending powers of ``s`` (numpy / python-control order).

    Parameters
    ----------
    num, den : sequence of float
    allow_unstable : bool
        Accept denominator roots with positive real part (an unstable controller).
    ideal_derivative : bool
        Accept a numerator of higher degree (the ideal PD/PID of :meth:`pid`); transfer
        functions given as ``num``/``den`` must be proper.
    """

    num: tuple
    den: tuple = (1.0,)
    allow_unstable: bool = False
    ideal_derivative: bool = False
    name: str = "C"

    def __post_init__(self):
        num = _poly(self.num, "controller.num")
        den = _poly(self.den, "controller.den")
        if not np.any(den):
            raise ModelError("the denominator is zero", field="controller.den")
        if num.size > den.size and not (self.ideal_derivative and num.size <= den.size + 1):
            raise ModelError(f"improper transfer function: numerator degree {num.size - 1} "
                             f"exceeds denominator degree {den.size - 1}", field="controller.num")
        object.__setattr__(self, "num", tuple(num))
        object.__setattr__(self, "den", tuple(den))
        if not self.allow_unstable and den.size > 1:
            r = np.roots(den)
            bad = r[r.real > 1e-12 * max(1.0, np.max(np.abs(r)))]
            if bad.size:
                raise ModelError(f"unstable denominator: pole(s) {', '.join(f'{z:.4g}' for z in bad)} "
                                 "in the right half plane (set allow_unstable: true to accept)",
                                 field="controller.den")

    @classmethod
    def pid(cls, *, kp: float, kd: float = 0.0, ki: float = 0.0) -> "Controller":
        """``C = kp + kd s + ki / s``."""
        for name, v in (("kp", kp), ("kd", kd), ("ki", ki)):
            _check(v, f"controller.{name}", nonneg=True)
        if ki:
            return cls(num=(kd, kp, ki), den=(1.0, 0.0), name="PID", ideal_derivative=True)
        return cls(num=(kd, kp) if kd else (kp,), den=(1.0,), name="PD" if kd else "P",
                   ideal_derivative=True)

    @property
    def static(self) -> bool:
        """True for a pure gain (no dynamics): the joint is then an undamped spring."""
        return len(self.num) == 1 and len(self.den) == 1

    def __call__(self, s):
        s = np.asarray(s)
        return np.polyval(self.num, s) / np.polyval(self.den, s)

    def poles(self) -> np.ndarray:
        return np.roots(self.den) if len(self.den) > 1 else np.zeros(0, complex)


@dataclass(frozen=True, kw_only=True)
class Joint(Element):
    """Controlled rotary joint: base (``to="ground"``) or elbow (``to="link"``)."""

    type_name: ClassVar[str] = "joint"
    controller: Controller
    to: str = "ground"
    motor_inertia: float = 0.0
    gear_ratio: float = 1.0
    shaft_stiffness: float = math.inf
    axis: str | None = None
    design: dict | None = field(default=None, compare=False)

    def __post_init__(self):
        if self.to not in ("ground", "link"):
            raise ModelError(f"must be 'ground' or 'link' (got {self.to!r})", field="to")
        _check(self.motor_inertia, "motor_inertia", nonneg=True)
        _check(self.gear_ratio, "gear_ratio", positive=True)
        if not (isinstance(self.shaft_stiffness, (int, float)) and self.shaft_stiffness > 0):
            raise ModelError(f"must be > 0 (got {self.shaft_stiffness!r})",
                             field="shaft_stiffness")
        if not isinstance(self.controller, Controller):
            raise ModelError("must be a Controller", field="controller")

    @property
    def damped(self) -> bool:
        return not self.controller.static

    @property
    def rotation_role(self):
        return "elbow" if self.to == "link" else None

    @cached_property
    def _polys(self):
        return self._impedance_polys()

    def impedance_polys(self):
        """``(N_Z, D_Z)``: the rotational impedance ``Z = N_Z / D_Z`` as polynomials in s."""
        return self._polys

    def _impedance_polys(self):
        num = np.array(self.controller.num)
        den = np.array(self.controller.den)
        n2 = self.gear_ratio**2
        zm_num = np.polyadd(self.motor_inertia * np.polymul([1.0, 0.0, 0.0], den), num)
        if math.isinf(self.shaft_stiffness):
            return n2 * zm_num, den
        ks = self.shaft_stiffness
        return n2 * ks * zm_num, np.polyadd(n2 * zm_num, ks * den)

    def ops(self, kind):
        K = kind_of(kind)
        i = K.rotation_dof(self.axis)
        N, D = (tuple(float(v) for v in p) for p in self.impedance_polys())
        if self.to == "ground":
            return (O.PointImpedance(dof=i, num=N, den=D),)
        return (O.Release(dof=i, num=N, den=D),)

    def shape_kinematics(self, shape, idx, prev, *, weights):
        """The joint's rotation: the slope (to ground) or the slope jump (elbow)."""
        j = idx[-1]
        return shape.psi[j] if self.to == "ground" else shape.psi[j] - shape.psi[prev]

    def shape_energies(self, kin, omega):
        """``U = 1/2 Z(i omega) theta^2`` with ``Z`` the rotational impedance (controller,
        motor inertia behind the gear, shaft; real when the joint is undamped): the
        motor's inertia sits in ``Z``, so ``dL/d(omega^2)`` carries it."""
        N, D = self.impedance_polys()
        s = 1j * omega
        z = float(np.real(np.polyval(N, s) / np.polyval(D, s)))
        return 0.5 * z * kin**2, 0.0

    def undamped(self):
        """The joint with the static gain of its controller (``C(0)``; a huge gain for an
        integrator), motor, gear and shaft kept."""
        num, den = self.controller.num, self.controller.den
        d0 = float(np.polyval(den, 0.0))
        kp = float(np.polyval(num, 0.0) / d0) if d0 != 0 else 1e12
        return replace(self, controller=Controller.pid(kp=max(kp, 0.0)))

    @property
    def reflected_inertia(self) -> float:
        """Motor inertia seen at the joint, ``n^2 J_m``."""
        return self.gear_ratio**2 * self.motor_inertia


def rigid_inertia_outboard(elements, index, *, kind="planar_bending") -> float:
    """Moment of inertia (kg m^2) about the joint at ``elements[index]`` of everything to
    its right moving as one rigid body, plus the joint's reflected motor inertia
    ``n^2 J_m``.

    The outboard elements are turned rigidly about the joint's axis with unit angle and
    their reference kinetic energy ``T*`` is taken from their own dynamic stiffness
    (:meth:`flexdyn.tmm.ops.Op.energies` at zero frequency): ``J = 2 T*``. So members
    give ``int rhoA d^2 + rhoI``, point masses ``m d^2 + J``, rigid bodies
    ``m d_cg^2 + J_cg``, and anything else what its own terms say.
    """
    from flexdyn.tmm.program import rigid_rotation_inertia

    joint = elements[index]
    K = kind_of(kind)
    ops = [op for el in elements[index + 1:] for op in el.ops(K)]
    return joint.reflected_inertia + rigid_rotation_inertia(ops, K, K.rotation_dof(joint.axis))


def rigid_pd_joint(elements, index, *, frequency_hz, damping_ratio) -> Joint:
    """The joint with PD gains that give the equivalent rigid inertia eigenvalues of
    magnitude ``2 pi frequency_hz`` and damping ratio ``damping_ratio`` (Book 1976, design
    study): ``J s^2 + kd s + kp = 0`` with ``kp = J w^2``, ``kd = 2 zeta w J``."""
    joint = elements[index]
    J = rigid_inertia_outboard(elements, index)
    w = 2.0 * math.pi * frequency_hz
    kp, kd = J * w * w, 2.0 * damping_ratio * w * J
    n2 = joint.gear_ratio**2
    ctrl = Controller.pid(kp=kp / n2, kd=kd / n2)
    design = {"rigid_pd": {"frequency_hz": frequency_hz, "damping_ratio": damping_ratio},
              "rigid_inertia": J, "kp": kp / n2, "kd": kd / n2}
    return replace(joint, controller=ctrl, design=design)
