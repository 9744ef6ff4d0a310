"""Physical elements of a planar bending chain, one class each.

Every element implements the same tiny interface (checked by a test):

* ``sweep(state, lap)`` -- act on a :class:`flexdyn.tmm.sweep.SweepState` through its
  primitives (the chain assembler never branches on element type);
* ``transfer(lap)`` -- the exact 4x4 transfer matrix ``z_right = T z_left`` for the
  state ``[w, psi, M, V]`` (releases -- pins and supports -- have none and raise);
* ``mirrored()`` -- the same element seen from the other end (x -> -x);
* ``refine(pieces)`` -- split a distributed member into equal pieces (others: itself);
* ``length`` (0 for point elements) and ``damped``.

Sign conventions: see :mod:`flexdyn.tmm`. Units SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import ClassVar

import numpy as np

from flexdyn.errors import ModelError
from flexdyn.model.sections import Material, Section, section_properties
from flexdyn.tmm.eb import eb_clamped_count, eb_dynamic_stiffness
from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.uniform import timoshenko_dynamic_stiffness, timoshenko_transfer

__all__ = ["Element", "Member", "Beam", "TimoshenkoBeam", "PointMass", "RigidBody",
           "GroundSpring", "Hinge", "Pin", "Support", "Angle"]


def _check(value, name, *, positive=False, nonneg=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ModelError(f"must be a number (got {value!r})", field=name)
    if not math.isfinite(value):
        raise ModelError(f"must be finite (got {value!r})", field=name)
    if positive and value <= 0:
        raise ModelError(f"must be > 0 (got {value!r})", field=name)
    if nonneg and value < 0:
        raise ModelError(f"must be >= 0 (got {value!r})", field=name)


def _check_member(m):
    """Checks shared by the beam classes (positive length, stiffness, mass; damping >= 0;
    optional frame and spatial properties positive when given)."""
    _check(m.length, "length", positive=True)
    _check(m.EI, "EI", positive=True)
    _check(m.mass_per_length, "mass_per_length", positive=True)
    _check(m.kelvin_voigt, "kelvin_voigt", nonneg=True)
    _check(m.damping_per_length, "damping_per_length", nonneg=True)
    _check_optional(m, ("EA", "GJ", "EI_z", "rotary_inertia_per_length_z",
                        "polar_inertia_per_length"))


def _check_optional(obj, names):
    for name in names:
        v = getattr(obj, name, None)
        if v is not None:
            _check(v, name, positive=True)


def _point_transfer(P, kind=None):
    """Transfer matrix of a point element with dynamic stiffness P (n, d, d).

    ``f+ = f- + P u``; state order ``[w, psi, M, V]`` (planar bending) or ``[u; f]``.
    """
    n, d = P.shape[0], P.shape[1]
    if d == 2 and (kind is None or kind.name == "planar_bending"):
        T = np.zeros((n, 4, 4), dtype=P.dtype)
        T[:, range(4), range(4)] = 1.0
        # V+ = V- + P_ww w + P_wpsi psi ;  M+ = M- + P_psiw w + P_psipsi psi
        T[:, 3, 0], T[:, 3, 1] = P[:, 0, 0], P[:, 0, 1]
        T[:, 2, 0], T[:, 2, 1] = P[:, 1, 0], P[:, 1, 1]
        return T
    T = np.zeros((n, 2 * d, 2 * d), dtype=P.dtype)
    T[:, range(2 * d), range(2 * d)] = 1.0
    T[:, d:, :d] = P
    return T


def _stiffness_to_transfer(D, d):
    """Transfer matrix ``[u; f]_b = T [u; f]_a`` from a member's dynamic stiffness (short
    members only: inverts ``D_ab``)."""
    Daa, Dab, Dba, Dbb = D[:, :d, :d], D[:, :d, d:], D[:, d:, :d], D[:, d:, d:]
    iDab = np.linalg.inv(Dab)
    T = np.empty(D.shape, dtype=D.dtype)
    T[:, :d, :d] = -iDab @ Daa            # u_b = D_ab^-1 (-f_a - D_aa u_a)
    T[:, :d, d:] = -iDab
    T[:, d:, :d] = Dba + Dbb @ T[:, :d, :d]
    T[:, d:, d:] = Dbb @ T[:, :d, d:]
    return T


def _kind_transfer(member, lap, kind):
    """Transfer matrix of a member in a frame or spatial chain, ``[u; f]`` order."""
    rigid = member.rigid_dofs(kind)
    if not rigid:
        return _stiffness_to_transfer(member.kind_stiffness(lap, kind), kind.d)
    from flexdyn.model.frames import partial_member

    d = kind.d
    D, _, elastic, P = partial_member(member, lap, kind, rigid, count=False)
    TE = _stiffness_to_transfer(D, len(elastic))
    e = len(elastic)
    T = np.zeros((lap.n, 2 * d, 2 * d), dtype=np.result_type(TE, P))
    idx = elastic + [d + i for i in elastic]
    T[:, np.ix_(idx, idx)[0], np.ix_(idx, idx)[1]] = TE
    for i in rigid:
        T[:, i, i] = 1.0
        T[:, d + i, d + i] = 1.0
        T[:, d + i, i] = P[:, i, i]       # f_b = f_a + (inertia) u
    del e
    return T


def _kind(kind):
    from flexdyn.tmm.kinds import kind_of

    return kind_of(kind)


def _diag_point(lap, kind, trans, rot):
    """Point dynamic stiffness with ``trans`` on translations, ``rot`` on rotations."""
    P = np.zeros((lap.n, kind.d, kind.d), dtype=np.result_type(lap.dtype, np.asarray(trans),
                                                               np.asarray(rot)))
    for i in kind.translations:
        P[:, i, i] = trans
    for i in kind.rotations:
        P[:, i, i] = rot
    return P


def _map_transfer(R, P, kind):
    """Transfer of a rigid map ``u_b = R u_a`` with inertia ``P`` in ``u_a`` (``[u; f]`` order):
    ``f_b = R^-T (f_a + P u_a)``."""
    n, d = P.shape[0], kind.d
    Rit = np.linalg.inv(R).T
    T = np.zeros((n, 2 * d, 2 * d), dtype=P.dtype)
    T[:, :d, :d] = R
    T[:, d:, :d] = Rit @ P
    T[:, d:, d:] = Rit
    return T


class Element:
    """Base class of chain elements (see module docstring for the interface)."""

    type_name: ClassVar[str] = "element"
    #: Axial extent of the element (m); point elements have none.
    length: float = 0.0

    @property
    def damped(self) -> bool:
        """True if the element dissipates energy or depends on ``s`` other than via ``s^2``."""
        return False

    def sweep(self, state, lap: Laplace) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def transfer(self, lap: Laplace, kind=None) -> np.ndarray:
        """Exact transfer matrix (n, 2d, 2d); state ``[w, psi, M, V]`` or ``[u; f]``."""
        raise NotImplementedError(f"{self.type_name} releases a state variable and has no "
                                  "transfer matrix")

    def mirrored(self) -> "Element":
        """The element seen with x reversed."""
        return self

    def refine(self, pieces: int) -> tuple["Element", ...]:
        """Split into ``pieces`` equal parts (point elements return themselves)."""
        return (self,)

    def pieces_for(self, omega: float) -> int:
        """Number of pieces with no clamped-clamped frequency below ``omega`` (1 here)."""
        return 1

    def parameters(self) -> dict:
        """Field values, for reports and sweeps."""
        return {f.name: getattr(self, f.name) for f in fields(self)}  # type: ignore[arg-type]

    def _require_undamped(self, lap):
        if lap.real and self.damped:
            raise ModelError("is damped: the undamped (real) analysis does not apply; "
                             "use complex eigenvalues", item=self.type_name)


# --------------------------------------------------------------------------- members
@dataclass(frozen=True, kw_only=True)
class Member(Element):
    """A uniform distributed member between two stations."""

    #: the member can be cut at any point (False for composite members)
    splittable: ClassVar[bool] = True

    def dynamic_stiffness(self, lap: Laplace, *, count: bool = False):  # pragma: no cover
        raise NotImplementedError

    def rigid_dofs(self, kind):
        """Local DOFs carried rigidly (axially / torsionally rigid members), none by default."""
        out = []
        if kind.name != "planar_bending":
            if getattr(self, "axially_rigid", False):
                out.append(0)
            if kind.name == "spatial" and getattr(self, "torsionally_rigid", False):
                out.append(3)
        return out

    def sweep(self, state, lap):
        rigid = self.rigid_dofs(state.kind)
        if rigid:
            from flexdyn.model.frames import partial_member

            D, J0, elastic, P = partial_member(self, lap, state.kind, rigid,
                                               count=state.count is not None)
            state.member_partial(D, elastic, J0, P)
        elif state.count is not None:
            D, J0 = self.kind_stiffness(lap, state.kind, count=True)
            state.member(D, J0)
        else:
            state.member(self.kind_stiffness(lap, state.kind))

    def kind_stiffness(self, lap, kind=None, *, count=False):
        """Dynamic stiffness (n, 2d, 2d) for the state kind (planar bending by default)."""
        K = _kind(kind)
        if K.name == "planar_bending":
            return self.dynamic_stiffness(lap, count=count)
        return _assemble_member(self, lap, K, count)

    def clamped_count(self, omega) -> np.ndarray:
        """Number of clamped-clamped natural frequencies of the member below ``omega``."""
        return self.dynamic_stiffness(Laplace.from_omega(omega), count=True)[1]

    def refine(self, pieces):
        return tuple(replace(self, length=self.length / pieces) for _ in range(pieces))

    def split(self, fraction: float) -> tuple["Member", "Member"]:
        """Two pieces of lengths ``fraction L`` and ``(1 - fraction) L``."""
        return (replace(self, length=self.length * fraction),
                replace(self, length=self.length * (1.0 - fraction)))


@dataclass(frozen=True, kw_only=True)
class Beam(Member):
    """Euler-Bernoulli beam: ``EI w'''' + rhoA w_tt = 0``.

    Parameters
    ----------
    length : float
        m, > 0.
    EI : float
        Bending stiffness, N m^2, > 0.
    mass_per_length : float
        kg/m, > 0.
    kelvin_voigt : float
        Kelvin-Voigt coefficient ``eta`` (s): ``EI -> EI (1 + eta s)``.
    damping_per_length : float
        Viscous damping per length ``c`` (N s/m^2): ``rhoA s^2 -> rhoA s^2 + c s``.
    """

    type_name: ClassVar[str] = "beam"
    length: float
    EI: float
    mass_per_length: float
    kelvin_voigt: float = 0.0
    damping_per_length: float = 0.0
    EA: float | None = None
    GJ: float | None = None
    EI_z: float | None = None
    polar_inertia_per_length: float | None = None
    axially_rigid: bool = False
    torsionally_rigid: bool = False

    def __post_init__(self):
        _check_member(self)

    @classmethod
    def from_section(cls, *, length: float, section: Section, material: Material, **kw):
        """Beam with ``EI = E I``, ``mass_per_length = density A`` and, for frames and
        spatial chains, ``EA``, ``GJ``, ``EI_z`` and the polar inertia."""
        p = section_properties(section, material)
        return cls(length=length, EI=p.EI, mass_per_length=p.mass_per_length, EA=p.EA,
                   GJ=p.GJ, EI_z=p.EI_z, polar_inertia_per_length=p.polar_inertia_per_length,
                   **kw)

    @property
    def damped(self):
        return self.kelvin_voigt != 0.0 or self.damping_per_length != 0.0

    def _terms(self, lap):
        self._require_undamped(lap)
        EI = self.EI * (1.0 + self.kelvin_voigt * lap.s) if self.kelvin_voigt else self.EI
        mass = self.mass_per_length * lap.s2
        if self.damping_per_length:
            mass = mass + self.damping_per_length * lap.s
        return EI, mass

    def dynamic_stiffness(self, lap, *, count=False):
        EI, mass = self._terms(lap)
        D = eb_dynamic_stiffness(EI=EI, mass_term=mass, length=self.length)
        if count:
            return D, self.clamped_count(np.sqrt(-lap.s2))
        return D

    def clamped_count(self, omega):
        return eb_clamped_count(EI=self.EI, rhoA=self.mass_per_length, length=self.length,
                                omega=np.asarray(omega, dtype=float))

    def transfer(self, lap, kind=None):
        if _kind(kind).name != "planar_bending":
            return _kind_transfer(self, lap, _kind(kind))
        EI, mass = self._terms(lap)
        return timoshenko_transfer(EI=EI, kGA=np.inf, mass_term=mass,
                                   rhoI_s2=np.zeros_like(mass), length=self.length)

    def field_terms(self, lap):
        """``(EI, kGA, rhoA s^2 + c s, rhoI s^2)`` of the field equations at ``lap``."""
        EI, mass = self._terms(lap)
        return EI, np.inf, mass, 0.0

    def pieces_for(self, omega):
        # piece lambda = L_p (rhoA omega^2/EI)^(1/4) below 4 (< 4.730 first clamped root)
        lam = self.length * (self.mass_per_length * omega**2 / self.EI) ** 0.25
        return max(1, int(math.ceil(lam / 4.0)))


@dataclass(frozen=True, kw_only=True)
class TimoshenkoBeam(Member):
    """Timoshenko beam: shear deformation ``kGA`` and rotary inertia ``rhoI``.

    Parameters
    ----------
    length, EI, mass_per_length : float
        As for :class:`Beam`.
    kGA : float
        Shear stiffness (shear coefficient times G A), N, > 0.
    rotary_inertia_per_length : float
        ``rho I`` (kg m), >= 0.
    kelvin_voigt, damping_per_length : float
        Damping as for :class:`Beam` (Kelvin-Voigt applied to ``EI`` and ``kGA``).
    """

    type_name: ClassVar[str] = "timoshenko_beam"
    length: float
    EI: float
    kGA: float
    mass_per_length: float
    rotary_inertia_per_length: float = 0.0
    kelvin_voigt: float = 0.0
    damping_per_length: float = 0.0
    EA: float | None = None
    GJ: float | None = None
    EI_z: float | None = None
    rotary_inertia_per_length_z: float | None = None
    polar_inertia_per_length: float | None = None
    axially_rigid: bool = False
    torsionally_rigid: bool = False

    def __post_init__(self):
        _check(self.kGA, "kGA", positive=True)
        _check(self.rotary_inertia_per_length, "rotary_inertia_per_length", nonneg=True)
        _check_member(self)

    @classmethod
    def from_section(cls, *, length: float, section: Section, material: Material, **kw):
        """Timoshenko beam from a section and material (Cowper shear coefficient)."""
        p = section_properties(section, material)
        return cls(length=length, EI=p.EI, kGA=p.kGA, mass_per_length=p.mass_per_length,
                   rotary_inertia_per_length=p.rotary_inertia_per_length, EA=p.EA, GJ=p.GJ,
                   EI_z=p.EI_z, rotary_inertia_per_length_z=p.rotary_inertia_per_length_z,
                   polar_inertia_per_length=p.polar_inertia_per_length, **kw)

    @property
    def damped(self):
        return self.kelvin_voigt != 0.0 or self.damping_per_length != 0.0

    def _terms(self, lap):
        self._require_undamped(lap)
        f = (1.0 + self.kelvin_voigt * lap.s) if self.kelvin_voigt else 1.0
        mass = self.mass_per_length * lap.s2
        if self.damping_per_length:
            mass = mass + self.damping_per_length * lap.s
        return self.EI * f, self.kGA * f, mass, self.rotary_inertia_per_length * lap.s2

    def dynamic_stiffness(self, lap, *, count=False):
        EI, kGA, mass, rot = self._terms(lap)
        return timoshenko_dynamic_stiffness(EI=EI, kGA=kGA, mass_term=mass, rhoI_s2=rot,
                                            length=self.length, count=count)

    def transfer(self, lap, kind=None):
        if _kind(kind).name != "planar_bending":
            return _kind_transfer(self, lap, _kind(kind))
        EI, kGA, mass, rot = self._terms(lap)
        return timoshenko_transfer(EI=EI, kGA=kGA, mass_term=mass, rhoI_s2=rot,
                                   length=self.length)

    def field_terms(self, lap):
        """``(EI, kGA, rhoA s^2 + c s, rhoI s^2)`` of the field equations at ``lap``."""
        return self._terms(lap)

    def pieces_for(self, omega):
        m = self.mass_per_length * omega**2
        ratio = self.rotary_inertia_per_length / self.mass_per_length
        p = 1
        while True:
            h = self.length / p
            bound = (math.pi / h) ** 2 * min(self.kGA / 2.0,
                                             self.EI / (2.0 * (h / math.pi) ** 2 + ratio))
            if m < 0.5 * bound or p > 10**6:
                return p
            p *= 2


# ------------------------------------------------------------------ point elements
@dataclass(frozen=True, kw_only=True)
class PointMass(Element):
    """Point mass ``mass`` (kg) and rotary inertia ``inertia`` (kg m^2) at a station."""

    type_name: ClassVar[str] = "mass"
    mass: float
    inertia: float = 0.0

    def __post_init__(self):
        _check(self.mass, "mass", nonneg=True)
        _check(self.inertia, "inertia", nonneg=True)
        if self.mass == 0 and self.inertia == 0:
            raise ModelError("mass and inertia are both zero", field="mass")

    def stiffness(self, lap):
        """Dynamic stiffness ``s^2 diag(m, J)`` (n, 2, 2)."""
        P = np.zeros((lap.n, 2, 2), dtype=lap.dtype)
        P[:, 0, 0] = self.mass * lap.s2
        P[:, 1, 1] = self.inertia * lap.s2
        return P

    def kind_point(self, lap, kind):
        if kind.name == "planar_bending":
            return self.stiffness(lap)
        return _diag_point(lap, kind, self.mass * lap.s2, self.inertia * lap.s2)

    def sweep(self, state, lap):
        state.add_point(self.kind_point(lap, state.kind))

    def transfer(self, lap, kind=None):
        return _point_transfer(self.kind_point(lap, _kind(kind)), _kind(kind))


@dataclass(frozen=True, kw_only=True)
class GroundSpring(Element):
    """Translational ``k`` (N/m) and rotational ``k_rot`` (N m/rad) springs to ground.

    ``c`` and ``c_rot`` are the matching viscous dampers (N s/m, N m s/rad).
    """

    type_name: ClassVar[str] = "ground_spring"
    k: float = 0.0
    k_rot: float = 0.0
    c: float = 0.0
    c_rot: float = 0.0
    k_axial: float = 0.0

    def __post_init__(self):
        for name in ("k", "k_rot", "c", "c_rot", "k_axial"):
            _check(getattr(self, name), name, nonneg=True)
        if self.k == self.k_rot == self.c == self.c_rot == self.k_axial == 0:
            raise ModelError("all spring and damper constants are zero", field="k")

    @property
    def damped(self):
        return self.c != 0.0 or self.c_rot != 0.0

    def stiffness(self, lap):
        """Dynamic stiffness ``diag(k + c s, k_rot + c_rot s)`` (n, 2, 2)."""
        self._require_undamped(lap)
        P = np.zeros((lap.n, 2, 2), dtype=lap.dtype)
        P[:, 0, 0] = self.k + (self.c * lap.s if self.c else 0.0)
        P[:, 1, 1] = self.k_rot + (self.c_rot * lap.s if self.c_rot else 0.0)
        return P

    def kind_point(self, lap, kind):
        """Springs: ``k`` on the transverse translations, ``k_axial`` along the local x axis,
        ``k_rot`` on every rotation (planar frames: the in-plane one)."""
        if kind.name == "planar_bending":
            return self.stiffness(lap)
        self._require_undamped(lap)
        kt = self.k + (self.c * lap.s if self.c else 0.0)
        kr = self.k_rot + (self.c_rot * lap.s if self.c_rot else 0.0)
        P = _diag_point(lap, kind, kt, kr)
        P[:, 0, 0] = self.k_axial
        return P

    def sweep(self, state, lap):
        state.add_point(self.kind_point(lap, state.kind))

    def transfer(self, lap, kind=None):
        return _point_transfer(self.kind_point(lap, _kind(kind)), _kind(kind))


@dataclass(frozen=True, kw_only=True)
class RigidBody(Element):
    """Rigid body of ``length`` (m) with ``mass``, ``inertia_cg`` about its centre of mass
    and the centre of mass at ``cg`` (m) from its left end.

    Kinematics ``u_b = R u_a`` with ``R = [[1, l], [0, 1]]``; its inertia in the left
    station's coordinates is ``s^2 (m [[1, c], [c, c^2]] + diag(0, J_cg))``.
    """

    type_name: ClassVar[str] = "rigid_body"
    mass: float
    inertia_cg: float = 0.0
    length: float = 0.0
    cg: float = 0.0

    def __post_init__(self):
        _check(self.mass, "mass", nonneg=True)
        _check(self.inertia_cg, "inertia_cg", nonneg=True)
        _check(self.length, "length", nonneg=True)
        _check(self.cg, "cg")

    def inertia(self, lap):
        """Dynamic stiffness of the body's inertia in the left coordinates (n, 2, 2)."""
        m, c, J = self.mass, self.cg, self.inertia_cg
        M = np.array([[m, m * c], [m * c, m * c * c + J]])
        return lap.s2[:, None, None] * M[None]

    def link(self):
        """Kinematic matrix ``R``."""
        return np.array([[1.0, self.length], [0.0, 1.0]])

    def kind_inertia(self, lap, kind):
        """``s^2 (m A_t^T A_t + J A_r^T A_r)``: the mass at the centre of mass (on the local
        x axis at ``cg``), rotary inertia ``inertia_cg`` about every axis."""
        if kind.name == "planar_bending":
            return self.inertia(lap)
        At = kind.rigid_link(self.cg)[list(kind.translations)]
        Ar = np.eye(kind.d)[list(kind.rotations)]
        M = self.mass * At.T @ At + self.inertia_cg * Ar.T @ Ar
        return lap.s2[:, None, None] * M[None]

    def sweep(self, state, lap):
        K = state.kind
        if K.name == "planar_bending":
            state.map(self.link(), self.inertia(lap))
        else:
            state.map(K.rigid_link(self.length), self.kind_inertia(lap, K))

    def transfer(self, lap, kind=None):
        K = _kind(kind)
        if K.name != "planar_bending":
            return _map_transfer(K.rigid_link(self.length), self.kind_inertia(lap, K), K)
        R = self.link()
        Rit = np.linalg.inv(R).T
        P = self.inertia(lap)
        n = lap.n
        T = np.zeros((n, 4, 4), dtype=lap.dtype)
        T[:, 0:2, 0:2] = R
        # [V_b, M_b] = R^-T ([V_a, M_a] + P u_a), state order [w, psi, M, V]
        F = Rit @ P                       # rows (V, M), cols (w, psi)
        T[:, 3, 0:2], T[:, 2, 0:2] = F[:, 0], F[:, 1]
        T[:, 3, 3], T[:, 3, 2] = Rit[0, 0], Rit[0, 1]
        T[:, 2, 3], T[:, 2, 2] = Rit[1, 0], Rit[1, 1]
        return T

    def mirrored(self):
        return replace(self, cg=self.length - self.cg)


# ------------------------------------------------------------------------ releases
@dataclass(frozen=True, kw_only=True)
class Hinge(Element):
    """Rotational spring joining two sections: ``psi_right = psi_left + M / k_rot``."""

    type_name: ClassVar[str] = "hinge"
    k_rot: float
    axis: str | None = None

    def __post_init__(self):
        _check(self.k_rot, "k_rot", positive=True)

    def sweep(self, state, lap):
        state.release(np.full(lap.n, self.k_rot, dtype=lap.dtype),
                      state.kind.rotation_dof(self.axis))

    def transfer(self, lap, kind=None):
        K = _kind(kind)
        if K.name != "planar_bending":
            d = K.d
            i = K.rotation_dof(self.axis)
            T = np.zeros((lap.n, 2 * d, 2 * d), dtype=lap.dtype)
            T[:, range(2 * d), range(2 * d)] = 1.0
            T[:, i, d + i] = 1.0 / self.k_rot
            return T
        T = np.zeros((lap.n, 4, 4), dtype=lap.dtype)
        T[:, range(4), range(4)] = 1.0
        T[:, 1, 2] = 1.0 / self.k_rot
        return T


@dataclass(frozen=True, kw_only=True)
class Pin(Element):
    """Moment-free hinge: ``M = 0`` on both sides, the slope is free to jump."""

    type_name: ClassVar[str] = "pin"
    axis: str | None = None

    def sweep(self, state, lap):
        state.release(np.zeros(lap.n, dtype=lap.dtype), state.kind.rotation_dof(self.axis))


@dataclass(frozen=True, kw_only=True)
class Support(Element):
    """Intermediate pinned support: ``w = 0``, the reaction (a jump in ``V``) is free."""

    type_name: ClassVar[str] = "support"

    def sweep(self, state, lap):
        for i in state.kind.translations:
            state.constrain(np.eye(state.kind.d)[i])


def _assemble_member(member, lap, kind, count):
    from flexdyn.model.frames import member_blocks

    member._require_undamped(lap)
    D, J = member_blocks(member, lap, kind, count)
    return (D, J) if count else D


@dataclass(frozen=True, kw_only=True)
class Angle(Element):
    """A turn of the local frame at a station (Book 1976: "angle in the arm shape").

    The following elements' x axis is turned by ``angle_deg`` about the current frame's
    ``axis`` (right-handed): in a planar frame about y (in the plane of vibration); in a
    spatial chain about x, y or z (y: in the x-z plane, z: out of it). Displacements and
    forces are re-expressed in the new frame, ``u_new = R u_old``.
    """

    type_name: ClassVar[str] = "angle"
    angle_deg: float
    axis: str = "y"
    reversed_: bool = False

    def __post_init__(self):
        _check(self.angle_deg, "angle_deg")
        if self.axis not in ("x", "y", "z"):
            raise ModelError(f"must be x, y or z (got {self.axis!r})", field="axis")

    def matrix(self, kind):
        """``R`` (d, d) for the state kind."""
        from flexdyn.model.frames import rotation_matrix

        if kind.name == "planar_bending":
            raise ModelError("an angle needs state planar_frame or spatial", item="angle",
                             field="type")
        R3 = rotation_matrix(self.axis, np.radians(self.angle_deg))
        if kind.name == "planar_frame":
            if self.axis != "y":
                raise ModelError("a planar frame turns about y only (use state: spatial)",
                                 field="axis")
            # (u, w) are the x and z components; psi = -ty is unchanged
            R = np.array([[R3[0, 0], R3[0, 2], 0.0], [R3[2, 0], R3[2, 2], 0.0],
                          [0.0, 0.0, 1.0]])
        else:
            R = np.zeros((6, 6))
            R[:3, :3] = R3
            R[3:, 3:] = R3
        if self.reversed_:
            Q = kind.mirror
            R = Q @ R.T @ Q
        return R

    def sweep(self, state, lap):
        state.map(self.matrix(state.kind))

    def transfer(self, lap, kind=None):
        K = _kind(kind)
        R = self.matrix(K)
        return _map_transfer(R, np.zeros((lap.n, K.d, K.d), dtype=lap.dtype), K)

    def mirrored(self):
        return replace(self, reversed_=not self.reversed_)
