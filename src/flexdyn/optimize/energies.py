"""Element energies of a mode shape: the one place that knows them (Rayleigh form).

For an undamped chain the mode ``u`` of a natural frequency ``omega`` makes the
chain's dynamic stiffness singular, ``D(omega^2, p) u = 0``, with ``D`` real symmetric.
First-order perturbation of ``u^T D u = 0`` gives the energy (Rayleigh) form of the
sensitivity

    d(omega^2)/dp = - (u^T dD/dp u) / (u^T dD/d(omega^2) u),

and ``1/2 u^T D u = L = U - omega^2 T*`` is the Lagrangian of the shape: strain
energy minus ``omega^2`` times the reference kinetic energy, summed over elements
(Rayleigh, *Theory of Sound* Sec. 88; Wittrick & Williams 1971 for the exact member
form). With the shape held fixed (its kinematic quantities: deflection ``w``, slope
``psi``, curvature ``kappa = M/EI``, shear strain ``gamma = V/kGA``), ``dL/dp`` is the
derivative of each element's energy coefficients only:

* Euler-Bernoulli / Timoshenko member: ``U = 1/2 int(EI kappa^2 + kGA gamma^2) dx``,
  ``T* = 1/2 int(rhoA w^2 + rhoI psi^2) dx`` (composite Boole quadrature);
* point mass ``1/2 (m w^2 + J psi^2)``; rigid body ``1/2 (m (w_a + c psi_a)^2 + J_cg
  psi_a^2)``; ground spring ``1/2 (k w^2 + k_rot psi^2)``; hinge ``1/2 k_rot (psi_b -
  psi_a)^2``; controlled joint with a static controller ``1/2 Z(i omega) psi^2`` (to
  ground) or ``(psi_b - psi_a)^2`` (elbow), ``Z`` its rotational impedance (motor
  inertia and shaft included, so ``dL/d(omega^2)`` carries them).

The energies are computed here from the mode shape's documented fields (``w, psi, M,
V`` along ``x`` with ``element``) and the elements' constructor fields. Core v2 will
give elements an ``energies()`` method; this module is the single place to re-point.
Chains whose state is not planar bending, parallel elements, and variables that move a
station (a length) are not covered: :class:`NotCovered` is raised and the caller uses
the implicit differentiation of the characteristic function instead.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["NotCovered", "ShapeEnergy", "quadrature_points"]


class NotCovered(Exception):
    """The energy form does not cover this chain or change (use the contour form)."""


_BOOLE = np.array([7.0, 32.0, 12.0, 32.0, 7.0]) * (2.0 / 45.0)


def _boole(n_intervals, h):
    w = np.zeros(n_intervals + 1)
    for g in range(0, n_intervals, 4):
        w[g:g + 5] += _BOOLE * h
    return w


def quadrature_points(chain, omega: float) -> int:
    """Points per member for the mode shape: intervals a multiple of 4, wave phase per
    interval at most 0.05 (Boole's rule then errs by about 1e-11 relative)."""
    from flexdyn.model.elements import Member

    lam = 0.0
    for el in chain.elements:
        if isinstance(el, Member):
            ph = el.length * (el.mass_per_length * omega**2 / el.EI) ** 0.25
            kga = getattr(el, "kGA", math.inf)
            if math.isfinite(kga):
                ph = max(ph, el.length * omega * math.sqrt(el.mass_per_length / kga))
            lam = max(lam, ph)
    q = max(8, int(math.ceil(lam / 0.2)))
    return 4 * min(q, 1000) + 1


def _z_at(el, omega):
    """Rotational impedance ``Z(i omega)`` of a controlled joint (real when undamped)."""
    N, D = el.impedance_polys()
    s = 1j * omega
    z = np.polyval(N, s) / np.polyval(D, s)
    return float(np.real(z))


class ShapeEnergy:
    """Energy coefficients of one mode shape of ``chain`` (planar bending).

    ``lagrangian(other, omega2)`` is ``L = U - omega2 T*`` of this (fixed) shape with the
    energy coefficients of ``other``, a chain with the same elements and stations but
    other field values.
    """

    def __init__(self, chain, shape):
        from flexdyn.model import elements as E
        from flexdyn.model.joints import Joint

        if chain.state != "planar_bending":
            raise NotCovered("the energy form covers planar bending chains only")
        self.chain = chain
        self.omega = float(shape.omega)
        el_idx = np.asarray(shape.element)
        self.parts = []
        for k, el in enumerate(chain.elements, start=1):
            idx = np.flatnonzero(el_idx == k)
            if idx.size == 0:
                raise NotCovered(f"element {k} has no points in the mode shape")
            prev = idx[0] - 1
            if isinstance(el, (E.Beam, E.TimoshenkoBeam)):
                pts = np.concatenate([[prev], idx])
                n = pts.size - 1
                if n % 4:
                    raise NotCovered("member points are not a multiple of 4 intervals")
                wts = _boole(n, el.length / n)
                kap = shape.M[pts] / el.EI
                kga = getattr(el, "kGA", math.inf)
                gam = shape.V[pts] / kga if math.isfinite(kga) else None
                self.parts.append(("member", wts, kap, gam, shape.w[pts], shape.psi[pts]))
            elif isinstance(el, E.PointMass):
                j = idx[-1]
                self.parts.append(("mass", shape.w[j], shape.psi[j]))
            elif isinstance(el, E.RigidBody):
                self.parts.append(("rigid", shape.w[prev], shape.psi[prev]))
            elif isinstance(el, E.GroundSpring):
                j = idx[-1]
                self.parts.append(("spring", shape.w[j], shape.psi[j]))
            elif isinstance(el, (E.Hinge, Joint)):
                j = idx[-1]
                jump = shape.psi[j] - shape.psi[prev]
                ground = isinstance(el, Joint) and el.to == "ground"
                self.parts.append(("rot", shape.psi[j] if ground else jump))
            elif isinstance(el, (E.Pin, E.Support)):
                self.parts.append(("none",))
            else:
                raise NotCovered(f"no energy form for element type {el.type_name!r}")
        self.T_ref = self._kinetic(chain)

    def _check_same(self, other):
        from flexdyn.model.elements import Member, RigidBody

        if len(other.elements) != len(self.chain.elements):
            raise NotCovered("the change alters the chain's elements")
        for a, b in zip(self.chain.elements, other.elements):
            if type(a) is not type(b):
                raise NotCovered("the change alters an element's type")
            if isinstance(a, (Member, RigidBody)) and a.length != b.length:
                raise NotCovered("the change moves a station (a length): the shape is not "
                                 "admissible for the changed chain")

    def _kinetic(self, chain):
        T = 0.0
        for el, part in zip(chain.elements, self.parts):
            kind = part[0]
            if kind == "member":
                _, wts, _, _, w, psi = part
                rhoI = getattr(el, "rotary_inertia_per_length", 0.0)
                T += 0.5 * float(np.sum(wts * (el.mass_per_length * w**2 + rhoI * psi**2)))
            elif kind == "mass":
                T += 0.5 * (el.mass * part[1] ** 2 + el.inertia * part[2] ** 2)
            elif kind == "rigid":
                wa, pa = part[1], part[2]
                T += 0.5 * (el.mass * (wa + el.cg * pa) ** 2 + el.inertia_cg * pa**2)
        return T

    def _strain(self, chain, omega2):
        U = 0.0
        omega = math.sqrt(max(omega2, 0.0))
        for el, part in zip(chain.elements, self.parts):
            kind = part[0]
            if kind == "member":
                _, wts, kap, gam, _, _ = part
                f = el.EI * kap**2
                if gam is not None:
                    f = f + el.kGA * gam**2
                U += 0.5 * float(np.sum(wts * f))
            elif kind == "spring":
                U += 0.5 * (el.k * part[1] ** 2 + el.k_rot * part[2] ** 2)
            elif kind == "rot":
                k = el.k_rot if el.type_name == "hinge" else _z_at(el, omega)
                U += 0.5 * k * part[1] ** 2
        return U

    def lagrangian(self, other, omega2: float) -> float:
        """``L = U - omega2 T*`` of the fixed shape with ``other``'s coefficients."""
        self._check_same(other)
        return self._strain(other, omega2) - omega2 * self._kinetic(other)

    def rayleigh_omega(self) -> float:
        """``sqrt(U / T*)`` of the shape (for a frequency-independent chain): a check."""
        return math.sqrt(self._strain(self.chain, self.omega**2) / self.T_ref)

    def d_lagrangian_d_omega2(self) -> float:
        """``dL/d(omega^2)`` at the shape's frequency (``-T*`` plus joint terms)."""
        w2 = self.omega**2
        h = 1e-6 * w2
        return (self.lagrangian(self.chain, w2 + h) - self.lagrangian(self.chain, w2 - h)) / (2 * h)
