r"""One-dimensional fields of uniform members: bending (Euler-Bernoulli or Timoshenko) and
rods (extension or torsion).

A straight uniform member is the direct sum of its fields in local axes (bending in the
x-z plane, bending in the x-y plane, extension, torsion); each field is one of the two
classes below behind the same interface, and :class:`flexdyn.tmm.ops.Uniform` places
them at their DOFs. Every method is batched over the Laplace values (batch axis first).

Interface (``k`` = displacements per end: 2 for bending ``[w, psi]``, 1 for a rod):

* ``stiffness(lap, L, count=, bound=)`` -- dynamic stiffness ``(n, 2k, 2k)`` over
  ``[u_a; u_b]`` (forces ``[-f_a; f_b]`` applied on the field's ends), with the
  clamped-clamped count ``J0`` and rounding-error bounds on request;
* ``transfer(lap, L, bound=)`` -- exact transfer matrix ``(n, 2k, 2k)`` in ``[u; f]``
  order, for short members (phase below one);
* ``phase(lap, L)`` -- largest wave phase over the batch (``lambda = L (|m| / |EI|)^1/4``
  for bending, and the shear and rotary phases of Timoshenko fields; ``|x|`` for rods);
* ``clamped_bound(lap)`` -- a length below which a piece provably has no
  clamped-clamped natural frequency below any ``|s|`` of the batch (``J0 = 0``);
* ``undamped()`` -- the same field without damping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from flexdyn.tmm.eb import eb_clamped_count, eb_dynamic_stiffness, eb_log_det_tuf
from flexdyn.tmm.rod import rod_clamped_count, rod_dynamic_stiffness, rod_log_det_tuf, \
    rod_transfer
from flexdyn.tmm.uniform import piece_ok, timoshenko_dynamic_stiffness, \
    timoshenko_log_det_tuf, timoshenko_transfer

__all__ = ["BendingField", "RodField"]


def _amax(a):
    return float(np.max(np.abs(a))) if np.size(a) else 0.0


def _s2max(lap):
    """``max |s|^2`` of a batch (a scalar for a batch of one, without numpy's
    reductions)."""
    s2 = lap.s2
    return abs(complex(s2[0])) if s2.shape == (1,) else _amax(s2)


class _Damping:
    """Kelvin-Voigt ``eta`` (every modulus times ``1 + eta s``) and viscous ``c`` per length
    (mass term ``rho s^2 + c s``), shared by the fields."""

    @property
    def damped(self) -> bool:
        return self.eta != 0.0 or self.c != 0.0

    def undamped(self):
        return replace(self, eta=0.0, c=0.0)

    @classmethod
    def group_bound(cls, fields, lengths, s2abs):
        """True if consecutive fields of ``lengths`` may be grouped at ``|s|^2 <= s2abs``:
        :meth:`run_ok` on their worst constants (:meth:`worst_of`) and total length."""
        c = fields[0].constants()
        for f in fields[1:]:
            c = cls.worst_of(c, f.constants())
        return cls.run_ok(c, float(sum(lengths)), s2abs)

    def _factor(self, lap):
        return (1.0 + self.eta * lap.s) if self.eta else 1.0

    def _mass(self, lap, rho):
        mass = rho * lap.s2
        return mass + self.c * lap.s if self.c else mass


@dataclass(frozen=True)
class BendingField(_Damping):
    """Bending: ``w' = psi + V/kGA, psi' = M/EI, V' = m w, M' = rhoI s^2 psi - V`` with
    ``m = rhoA s^2 + c s`` and Kelvin-Voigt ``EI, kGA -> (1 + eta s) EI, kGA``.

    Euler-Bernoulli when ``kGA`` is infinite and ``rhoI`` zero (exponent-scaled closed
    form, :mod:`flexdyn.tmm.eb`), Timoshenko otherwise (exact doubling,
    :mod:`flexdyn.tmm.uniform`).
    """

    EI: float
    rhoA: float
    kGA: float = math.inf
    rhoI: float = 0.0
    eta: float = 0.0
    c: float = 0.0

    size = 2

    @property
    def timoshenko(self) -> bool:
        return math.isfinite(self.kGA) or self.rhoI > 0

    def terms(self, lap):
        """``(EI, kGA, m, rhoI s^2)`` on the batch (complex when damped)."""
        f, mass = self._factor(lap), self._mass(lap, self.rhoA)
        kGA = self.kGA * f if math.isfinite(self.kGA) else math.inf
        return self.EI * f, kGA, mass, self.rhoI * lap.s2

    def stiffness(self, lap, L, *, count=False, bound=False):
        """``D`` (and ``J0``; and ``E``, ``certain``) -- see module docstring."""
        EI, kGA, mass, rot = self.terms(lap)
        if not self.timoshenko:
            out = eb_dynamic_stiffness(EI=EI, mass_term=mass, length=L, bound=bound)
            D, E = out if bound else (out, None)
            res = [D]
            if count:
                J, ok = eb_clamped_count(EI=self.EI, rhoA=self.rhoA, length=L,
                                         omega=np.sqrt(-lap.s2), certain=True)
                res.append(J)
            if bound:
                res.append(E)
                if count:
                    res.append(ok)
            return tuple(res) if len(res) > 1 else D
        return timoshenko_dynamic_stiffness(EI=EI, kGA=kGA, mass_term=mass, rhoI_s2=rot,
                                            length=L, count=count, bound=bound)

    def log_det_tuf(self, lap, L):
        """``(phase, log|.|)`` of ``det T_uf`` (the field's clamped-clamped function up to
        a factor without zeros: the reciprocal of its poles)."""
        EI, kGA, mass, rot = self.terms(lap)
        if not self.timoshenko:
            return eb_log_det_tuf(EI=EI, mass_term=mass, length=L)
        return timoshenko_log_det_tuf(EI=EI, kGA=kGA, mass_term=mass, rhoI_s2=rot, length=L)

    def transfer(self, lap, L, *, bound=False):
        EI, kGA, mass, rot = self.terms(lap)
        return timoshenko_transfer(EI=EI, kGA=kGA, mass_term=mass,
                                   rhoI_s2=np.broadcast_to(rot, np.shape(mass)), length=L,
                                   bound=bound)

    def phase(self, lap, L):
        if not self.damped:         # (the form's decisions ask this often: scalars)
            return self.phase_of(self.constants(), L, _s2max(lap))
        EI, kGA, mass, rot = self.terms(lap)
        m = _amax(mass)
        EIm = float(np.min(np.abs(EI))) if np.ndim(EI) else abs(EI)
        lam = L * (m / EIm) ** 0.25
        if self.timoshenko:
            kGAm = float(np.min(np.abs(kGA))) if np.ndim(kGA) else abs(kGA)
            if math.isfinite(kGAm):
                lam = max(lam, L * math.sqrt(m / kGAm))
            lam = max(lam, L * math.sqrt(_amax(rot) / EIm))
        return lam

    def clamped_bound(self, lap):
        """Longest piece with provably no clamped-clamped frequency below the batch's |s|."""
        m = _amax(self.rhoA * lap.s2)
        if m == 0:
            return math.inf
        if not self.timoshenko:
            # first clamped-clamped root lambda = 4.730...; keep a margin
            return 4.5 * (self.EI / m) ** 0.25
        # largest h with piece_ok(count) (monotone in h): bisection on a log scale
        lo, hi = 0.0, 1.0
        while piece_ok(EI=self.EI, kGA=self.kGA, rhoA=self.rhoA, rhoI=self.rhoI,
                       mass_abs_max=m, length=hi, count=True):
            lo, hi = hi, 2.0 * hi
            if hi > 1e300:
                return math.inf
        for _ in range(60):
            h = 0.5 * (lo + hi)
            if piece_ok(EI=self.EI, kGA=self.kGA, rhoA=self.rhoA, rhoI=self.rhoI,
                        mass_abs_max=m, length=h, count=True):
                lo = h
            else:
                hi = h
            if lo > 0 and hi - lo < 1e-3 * hi:
                break
        return lo

    def constants(self):
        """``(EI, rhoA, kGA, rhoI)``: what the form's decisions use (:meth:`phase_of`,
        :meth:`run_ok`), as numbers."""
        return (self.EI, self.rhoA, self.kGA, self.rhoI)

    @staticmethod
    def phase_of(c, L, s2):
        """Phase of an undamped piece of length ``L`` with :meth:`constants` ``c`` at
        ``|s|^2 = s2``: ``L (rhoA s2 / EI)^(1/4)``, for Timoshenko the larger of that and
        the shear and rotary phases."""
        EI, rhoA, kGA, rhoI = c
        m, EIm = abs(rhoA) * s2, abs(EI)
        lam = L * (m / EIm) ** 0.25
        if math.isfinite(kGA) or rhoI > 0:
            if math.isfinite(kGA):
                lam = max(lam, L * math.sqrt(m / abs(kGA)))
            lam = max(lam, L * math.sqrt(abs(rhoI) * s2 / EIm))
        return lam

    @staticmethod
    def worst_of(a, b):
        """The constants :meth:`run_ok` uses for a run of fields with constants ``a`` and
        ``b`` (smallest stiffnesses, largest inertias): ``group_bound(fields, lengths)``
        equals ``run_ok(worst of their constants, sum of lengths)``."""
        return (min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3]))

    @staticmethod
    def run_ok(c, length, s2abs):
        """No clamped-clamped frequency below ``sqrt(s2abs)`` and total phase at most one,
        for a run with worst constants ``c`` and total ``length``.

        Rayleigh: the run's lowest clamped-clamped eigenvalue is above that of a uniform
        member with the smallest stiffnesses and the largest inertias of the run, bounded
        below as in :mod:`flexdyn.tmm.uniform`.
        """
        EI, rhoA, kGA, rhoI = c
        m = rhoA * s2abs
        if length * (m / EI) ** 0.25 > 1.0:
            return False
        if math.isfinite(kGA) and m * length**2 / kGA > 1.0:
            return False
        bound = (math.pi / length) ** 2 * min(
            kGA / (2 * rhoA) if math.isfinite(kGA) else math.inf,
            EI / (2 * rhoA * (length / math.pi) ** 2 + rhoI))
        return s2abs < 0.5 * bound

    def scale(self, L):
        """A characteristic angular frequency ``(pi/L)^2 sqrt(EI/rhoA)`` (rad/s) over a
        length ``L`` (the chain's)."""
        return (math.pi / L) ** 2 * math.sqrt(self.EI / self.rhoA)


@dataclass(frozen=True)
class RodField(_Damping):
    """Extension or torsion: ``u' = N/EA``, ``N' = (rho s^2 + c s) u`` (``EA -> (1 + eta s) EA``).

    ``rho`` is the mass per length (extension) or the polar inertia per length (torsion).
    """

    EA: float
    rho: float
    eta: float = 0.0
    c: float = 0.0

    size = 1

    def terms(self, lap):
        return self.EA * self._factor(lap), self._mass(lap, self.rho)

    def stiffness(self, lap, L, *, count=False, bound=False):
        EA, mass = self.terms(lap)
        out = rod_dynamic_stiffness(EA=EA, mass_term=mass, length=L, bound=bound)
        D, E = out if bound else (out, None)
        res = [D]
        if count:
            J, ok = rod_clamped_count(EA=self.EA, rho=self.rho, length=L,
                                      omega=np.sqrt(-lap.s2), certain=True)
            res.append(J)
        if bound:
            res.append(E)
            if count:
                res.append(ok)
        return tuple(res) if len(res) > 1 else D

    def log_det_tuf(self, lap, L):
        EA, mass = self.terms(lap)
        return rod_log_det_tuf(EA=EA, mass_term=mass, length=L)

    def transfer(self, lap, L, *, bound=False):
        EA, mass = self.terms(lap)
        return rod_transfer(EA=EA, mass_term=mass, length=L, bound=bound)

    def phase(self, lap, L):
        if not self.damped:
            return self.phase_of(self.constants(), L, _s2max(lap))
        EA, mass = self.terms(lap)
        EAm = float(np.min(np.abs(EA))) if np.ndim(EA) else abs(EA)
        return L * math.sqrt(_amax(mass) / EAm)

    def clamped_bound(self, lap):
        m = _amax(self.rho * lap.s2)
        return math.inf if m == 0 else 3.0 * math.sqrt(self.EA / m)

    def constants(self):
        """``(EA, rho)`` (see :meth:`BendingField.constants`)."""
        return (self.EA, self.rho)

    @staticmethod
    def phase_of(c, L, s2):
        """``L sqrt(rho s2 / EA)`` (see :meth:`BendingField.phase_of`)."""
        return L * math.sqrt(abs(c[1]) * s2 / abs(c[0]))

    @staticmethod
    def worst_of(a, b):
        """See :meth:`BendingField.worst_of`."""
        return (min(a[0], b[0]), max(a[1], b[1]))

    @staticmethod
    def run_ok(c, length, s2abs):
        """Phase at most one (then also below the first clamped-clamped root ``pi``), on the
        worst constants ``c`` and total ``length``."""
        EA, rho = c
        return length * math.sqrt(rho * s2abs / EA) <= 1.0

    def scale(self, L):
        return (math.pi / L) * math.sqrt(self.EA / self.rho)
