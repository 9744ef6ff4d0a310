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

Each element supplies its own energies of a fixed shape
(:meth:`~flexdyn.model.elements.Element.shape_kinematics` from the mode shape's documented
fields ``w, psi, M, V`` along ``x`` with ``element``, and
:meth:`~flexdyn.model.elements.Element.shape_energies` with its coefficients); an element
without them raises, and this module reports :class:`NotCovered`.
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
    """Composite Boole weights on ``n_intervals`` (a multiple of 4) of width ``h``."""
    if n_intervals % 4:
        raise NotCovered("member points are not a multiple of 4 intervals")
    w = np.zeros(n_intervals + 1)
    for g in range(0, n_intervals, 4):
        w[g:g + 5] += _BOOLE * h
    return w


def quadrature_points(chain, omega: float) -> int:
    """Points per member for the mode shape: intervals a multiple of 4, wave phase per
    interval at most 0.05 (Boole's rule then errs by about 1e-11 relative)."""
    lam = 0.0
    for el in chain.elements:
        if el.distributed:
            ph = el.length * (el.mass_per_length * omega**2 / el.EI) ** 0.25
            kga = getattr(el, "kGA", math.inf)
            if math.isfinite(kga):
                ph = max(ph, el.length * omega * math.sqrt(el.mass_per_length / kga))
            lam = max(lam, ph)
    q = max(8, int(math.ceil(lam / 0.2)))
    return 4 * min(q, 1000) + 1


class ShapeEnergy:
    """Energy coefficients of one mode shape of ``chain`` (planar bending).

    ``lagrangian(other, omega2)`` is ``L = U - omega2 T*`` of this (fixed) shape with the
    energy coefficients of ``other``, a chain with the same elements and stations but
    other field values.
    """

    def __init__(self, chain, shape):
        from flexdyn.errors import ModelError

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
            try:
                self.parts.append(el.shape_kinematics(shape, idx, idx[0] - 1, weights=_boole))
            except ModelError as exc:
                raise NotCovered(str(exc)) from None
        self.T_ref = self._energies(chain, self.omega**2)[1]

    def _check_same(self, other):
        if len(other.elements) != len(self.chain.elements):
            raise NotCovered("the change alters the chain's elements")
        for a, b in zip(self.chain.elements, other.elements):
            if type(a) is not type(b):
                raise NotCovered("the change alters an element's type")
            if a.length != b.length:
                raise NotCovered("the change moves a station (a length): the shape is not "
                                 "admissible for the changed chain")

    def _energies(self, chain, omega2):
        """``(U, T*)`` of the fixed shape with ``chain``'s coefficients (each element's
        own :meth:`~flexdyn.model.elements.Element.shape_energies`)."""
        omega = math.sqrt(max(omega2, 0.0))
        U = T = 0.0
        for el, kin in zip(chain.elements, self.parts):
            u, t = el.shape_energies(kin, omega)
            U += u
            T += t
        return U, T

    def lagrangian(self, other, omega2: float) -> float:
        """``L = U - omega2 T*`` of the fixed shape with ``other``'s coefficients."""
        self._check_same(other)
        U, T = self._energies(other, omega2)
        return U - omega2 * T

    def rayleigh_omega(self) -> float:
        """``sqrt(U / T*)`` of the shape (for a frequency-independent chain): a check."""
        return math.sqrt(self._energies(self.chain, self.omega**2)[0] / self.T_ref)

    def d_lagrangian_d_omega2(self) -> float:
        """``dL/d(omega^2)`` at the shape's frequency (``-T*`` plus joint terms)."""
        w2 = self.omega**2
        h = 1e-6 * w2
        return (self.lagrangian(self.chain, w2 + h) - self.lagrangian(self.chain, w2 - h)) / (2 * h)
