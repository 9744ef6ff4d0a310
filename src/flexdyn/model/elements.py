"""Physical elements of a chain, one class each.

Every element says what it is in terms of the primitives of :mod:`flexdyn.tmm.ops` --
its dynamic stiffness, point terms, kinematic maps or releases -- through one method,
``ops(kind)``; everything else is derived from those primitives by the base class and
by :mod:`flexdyn.tmm` (the sweep, transfer matrices, the mirror image, energies for the
Rayleigh check, rigid-body kinematics, rigid inertia). The interface (checked by a
behavioural test):

* ``ops(kind)`` -- the primitives for a state kind (:mod:`flexdyn.tmm.kinds`);
* ``transfer(lap, kind=None)`` -- the exact transfer matrix in the kind's *public* state
  order (``[w, psi, M, V]`` for planar bending), derived from ``ops``; releases (pins,
  supports) have none and raise;
* ``mirrored()`` -- the same element seen from the other end (x -> -x);
* ``refine(pieces)`` -- split a distributed member into equal pieces (others: itself);
* ``undamped()`` -- the element without its damping (controllers: the static part);
* ``length`` (0 for point elements), ``damped``, ``parameters()``;
* ``rotation_role`` -- for the chain's structural checks: ``"pin"`` and ``"elbow"`` for
  elements that release a rotation, ``"neutral"`` for zero-length elements that neither
  carry nor resist rotation, ``None`` otherwise.

Sign conventions: see :mod:`flexdyn.tmm`. Units SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import ClassVar

import numpy as np

from flexdyn.errors import ModelError
from flexdyn.model.sections import Material, Section, section_properties
from flexdyn.tmm.fields import BendingField, RodField
from flexdyn.tmm.kinds import kind_of
from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm import ops as O

__all__ = ["Element", "Member", "Beam", "TimoshenkoBeam", "PointMass", "RigidBody",
           "GroundSpring", "Hinge", "Pin", "Support", "Angle", "rotation_matrix"]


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


def _diag(kind, trans, rot, axial=None):
    """A ``(d, d)`` diagonal: ``trans`` on the translations, ``rot`` on the rotations and
    ``axial`` (if given) on the axial displacement."""
    P = np.zeros((kind.d, kind.d))
    for i in kind.translations:
        P[i, i] = trans
    for i in kind.rotations:
        P[i, i] = rot
    if axial is not None and kind.axial is not None:
        P[kind.axial, kind.axial] = axial
    return P


def rotation_matrix(axis, angle):
    """Components in the new frame of a vector given in the old one, for the local frame
    turned by ``angle`` (rad) about the old frame's ``axis`` (x, y or z): ``R = Rot^T``."""
    c, s = math.cos(angle), math.sin(angle)
    if axis == "x":
        rot = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    elif axis == "y":
        rot = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    elif axis == "z":
        rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    else:
        raise ModelError(f"axis must be x, y or z (got {axis!r})", field="axis")
    return rot.T


class Element:
    """Base class of chain elements (see module docstring for the interface)."""

    type_name: ClassVar[str] = "element"
    #: Axial extent of the element (m); point elements have none.
    length: float = 0.0
    #: role in the chain's structural checks (see module docstring)
    rotation_role: ClassVar[str | None] = None
    #: a distributed member (mass and stiffness along its length)
    distributed: ClassVar[bool] = False

    @property
    def damped(self) -> bool:
        """True if the element dissipates energy or depends on ``s`` other than via ``s^2``."""
        return False

    def ops(self, kind) -> tuple:  # pragma: no cover - abstract
        """The element as primitives of :mod:`flexdyn.tmm.ops` for ``kind``."""
        raise NotImplementedError

    def transfer(self, lap: Laplace, kind=None) -> np.ndarray:
        """Exact transfer matrix ``(n, 2d, 2d)`` in the kind's public state order."""
        K = kind_of(kind or "planar_bending")
        T = None
        for op in self.ops(K):
            try:
                t = op.transfer(lap, K)
            except O.NoTransfer:
                raise NotImplementedError(f"{self.type_name} releases a state variable and "
                                          "has no transfer matrix") from None
            T = t if T is None else t @ T
        if T is None:
            T = np.broadcast_to(np.eye(2 * K.d), (lap.n, 2 * K.d, 2 * K.d)).copy()
        return K.public_transfer(T)

    def mirrored(self) -> "Element":
        """The element seen with x reversed."""
        return self

    def refine(self, pieces: int) -> tuple["Element", ...]:
        """Split into ``pieces`` equal parts (point elements return themselves)."""
        return (self,)

    def undamped(self) -> "Element | None":
        """The element without damping (``None`` if nothing is left)."""
        return self

    @property
    def required_state(self) -> str | None:
        """The smallest state kind the element needs (``None``: any): elements turning about
        an axis other than y need ``spatial``."""
        axis = getattr(self, "axis", None)
        return "spatial" if axis not in (None, "y") else None

    def parameters(self) -> dict:
        """Field values, for reports and sweeps."""
        return {f.name: getattr(self, f.name) for f in fields(self)}  # type: ignore[arg-type]

    # ---- energies of a fixed planar-bending shape (Rayleigh form of sensitivities) ----
    def shape_kinematics(self, shape, idx, prev, *, weights):
        """The kinematic quantities of a fixed planar-bending mode ``shape`` that this
        element's energies need: ``idx`` the shape's points inside the element, ``prev``
        the point before it, ``weights(n_intervals, h)`` a quadrature rule (members).

        Used with :meth:`shape_energies` by :mod:`flexdyn.optimize.energies`. The base
        raises: an element without an energy form is never counted as storing none.
        """
        raise ModelError(f"no energy form for element type {self.type_name!r}", field="type")

    def shape_energies(self, kin, omega: float) -> tuple[float, float]:
        """Strain energy ``U`` and reference kinetic energy ``T*`` (``T = omega^2 T*``) of
        the fixed shape's kinematics ``kin`` (from :meth:`shape_kinematics` of an element
        of the same type) with this element's coefficients, at ``omega``."""
        raise ModelError(f"no energy form for element type {self.type_name!r}", field="type")


# --------------------------------------------------------------------------- members
@dataclass(frozen=True, kw_only=True)
class Member(Element):
    """A uniform distributed member between two stations."""

    #: the member can be cut at any point (False for composite members)
    splittable: ClassVar[bool] = True
    distributed: ClassVar[bool] = True

    def fields_for(self, kind):
        """The member's fields placed at the kind's DOFs, and the rigidly carried DOFs."""
        placed = []
        for plane in kind.bending:
            EI = getattr(self, plane.stiffness, None) or self.EI
            rhoI = getattr(self, plane.inertia, None)
            if rhoI is None:
                rhoI = getattr(self, "rotary_inertia_per_length", 0.0) or 0.0
            placed.append(O.Placed(field=self._bending(EI, rhoI), dofs=(plane.w, plane.psi),
                                   sign=plane.sign))
        rigid, inertia = [], []
        f = self.kelvin_voigt
        if kind.axial is not None:
            if self.axially_rigid:
                rigid.append(kind.axial)
                inertia.append(self.mass_per_length * self.length)
            else:
                placed.append(O.Placed(field=RodField(EA=self._need("EA", kind),
                                                      rho=self.mass_per_length, eta=f,
                                                      c=self.damping_per_length),
                                       dofs=(kind.axial,)))
        if kind.torsion is not None:
            rhoIp = self.polar_inertia_per_length
            if rhoIp is None:
                rhoIp = (getattr(self, "rotary_inertia_per_length", 0.0) or 0.0) + \
                    (getattr(self, "rotary_inertia_per_length_z", 0.0) or 0.0)
                if rhoIp == 0:
                    raise ModelError("is required for a spatial chain (or give section and "
                                     "material)", field="polar_inertia_per_length")
            if self.torsionally_rigid:
                rigid.append(kind.torsion)
                inertia.append(rhoIp * self.length)
            else:
                placed.append(O.Placed(field=RodField(EA=self._need("GJ", kind), rho=rhoIp,
                                                      eta=f), dofs=(kind.torsion,)))
        return tuple(placed), tuple(rigid), tuple(inertia)

    def _need(self, name, kind):
        v = getattr(self, name, None)
        if v is None:
            raise ModelError(f"is required for a {self.type_name} in a {kind.name} chain "
                             "(or give section and material)", field=name)
        return v

    def ops(self, kind):
        K = kind_of(kind)
        placed, rigid, inertia = self.fields_for(K)
        return (O.Uniform(length=self.length, fields=placed, d=K.d, rigid=rigid,
                         rigid_inertia=inertia),)

    def refine(self, pieces):
        return tuple(replace(self, length=self.length / pieces) for _ in range(pieces))

    def split(self, fraction: float) -> tuple["Member", "Member"]:
        """Two pieces of lengths ``fraction L`` and ``(1 - fraction) L``."""
        return (replace(self, length=self.length * fraction),
                replace(self, length=self.length * (1.0 - fraction)))

    @property
    def damped(self):
        return self.kelvin_voigt != 0.0 or self.damping_per_length != 0.0

    def undamped(self):
        return replace(self, kelvin_voigt=0.0, damping_per_length=0.0)

    def shape_kinematics(self, shape, idx, prev, *, weights):
        """Quadrature weights, curvature ``M/EI``, shear strain ``V/kGA`` (Timoshenko),
        deflection and slope at the member's points (``prev`` is its left end)."""
        pts = np.concatenate([[prev], idx])
        n = pts.size - 1
        wts = weights(n, self.length / n)
        kga = getattr(self, "kGA", math.inf)
        gam = shape.V[pts] / kga if math.isfinite(kga) else None
        return (wts, shape.M[pts] / self.EI, gam, shape.w[pts], shape.psi[pts])

    def shape_energies(self, kin, omega):
        """``U = 1/2 int(EI kappa^2 + kGA gamma^2) dx``,
        ``T* = 1/2 int(rhoA w^2 + rhoI psi^2) dx``."""
        wts, kap, gam, w, psi = kin
        f = self.EI * kap**2
        if gam is not None:
            f = f + self.kGA * gam**2
        rhoI = getattr(self, "rotary_inertia_per_length", 0.0)
        return (0.5 * float(np.sum(wts * f)),
                0.5 * float(np.sum(wts * (self.mass_per_length * w**2 + rhoI * psi**2))))

    def clamped_count(self, omega) -> np.ndarray:
        """Number of clamped-clamped natural frequencies of the (planar) member below
        ``omega``."""
        lap = Laplace.from_omega(np.asarray(omega, dtype=float))
        op = self.ops("planar_bending")[0]
        return op.stiffness(lap, count=True)[1]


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
    EA, GJ, EI_z, polar_inertia_per_length : float, optional
        Axial and torsional stiffness, bending stiffness in the x-y plane and polar
        inertia (kg m) for planar frames and spatial chains.
    axially_rigid, torsionally_rigid : bool
        Carry the axial (torsional) DOF rigidly (exact kinematic tie with the inertia).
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

    def _bending(self, EI, rhoI):
        return BendingField(EI=EI, rhoA=self.mass_per_length, eta=self.kelvin_voigt,
                            c=self.damping_per_length)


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
        Damping as for :class:`Beam` (Kelvin-Voigt applied to ``EI``, ``kGA``, ``EA``
        and ``GJ``).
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

    def _bending(self, EI, rhoI):
        return BendingField(EI=EI, rhoA=self.mass_per_length, kGA=self.kGA, rhoI=rhoI,
                            eta=self.kelvin_voigt, c=self.damping_per_length)


# ------------------------------------------------------------------ point elements
@dataclass(frozen=True, kw_only=True)
class PointMass(Element):
    """Point mass ``mass`` (kg) and rotary inertia ``inertia`` (kg m^2) at a station
    (the mass on every translation, the inertia about every rotation axis).

    In a spatial chain ``inertia`` may be three principal values ``(J1, J2, J3)`` about
    ``inertia_axes`` (three orthonormal rows in the local axes of the station; default
    the local x, y, z): the inertia tensor ``A^T diag(J) A`` (a disk with polar inertia
    different from its diametral one)."""

    type_name: ClassVar[str] = "mass"
    mass: float
    inertia: float | tuple = 0.0
    inertia_axes: tuple | None = None

    def __post_init__(self):
        _check(self.mass, "mass", nonneg=True)
        if self.anisotropic:
            if len(self.inertia) != 3:
                raise ModelError("must be one number or three principal inertias",
                                 field="inertia")
            for v in self.inertia:
                _check(v, "inertia", nonneg=True)
            A = self.axes()
            if A.shape != (3, 3) or not np.allclose(A @ A.T, np.eye(3), atol=1e-9):
                raise ModelError("must be three orthonormal rows", field="inertia_axes")
        else:
            _check(self.inertia, "inertia", nonneg=True)
            if self.inertia_axes is not None:
                raise ModelError("needs three principal inertias", field="inertia_axes")
        if self.mass == 0 and not np.any(np.asarray(self.inertia, dtype=float)):
            raise ModelError("mass and inertia are both zero", field="mass")

    @property
    def anisotropic(self) -> bool:
        return np.ndim(self.inertia) > 0

    def axes(self) -> np.ndarray:
        return np.eye(3) if self.inertia_axes is None else np.asarray(self.inertia_axes,
                                                                       dtype=float)

    @property
    def required_state(self):
        return "spatial" if self.anisotropic else None

    @property
    def rotation_role(self):
        return "neutral" if not np.any(np.asarray(self.inertia, dtype=float)) else None

    def ops(self, kind):
        K = kind_of(kind)
        if not self.anisotropic:
            return (O.Point(P2=_diag(K, self.mass, self.inertia)),)
        P = _diag(K, self.mass, 0.0)
        A = self.axes()
        r = list(K.rotations)
        P[np.ix_(r, r)] = A.T @ np.diag(np.asarray(self.inertia, dtype=float)) @ A
        return (O.Point(P2=P),)

    def shape_kinematics(self, shape, idx, prev, *, weights):
        j = idx[-1]
        return (shape.w[j], shape.psi[j])

    def shape_energies(self, kin, omega):
        """``T* = 1/2 (m w^2 + J psi^2)`` (planar shapes: one rotary inertia)."""
        if self.anisotropic:
            raise ModelError("a planar shape's energies need one rotary inertia",
                             field="inertia")
        w, psi = kin
        return 0.0, 0.5 * (self.mass * w**2 + self.inertia * psi**2)


@dataclass(frozen=True, kw_only=True)
class GroundSpring(Element):
    """Translational ``k`` (N/m) and rotational ``k_rot`` (N m/rad) springs to ground.

    ``c`` and ``c_rot`` are the matching viscous dampers (N s/m, N m s/rad); ``k`` acts
    on the translations transverse to the local x axis, ``k_axial`` along it (frames and
    spatial chains), ``k_rot`` on every rotation.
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
    def rotation_role(self):
        return "neutral" if self.k_rot == 0 and self.c_rot == 0 else None

    @property
    def damped(self):
        return self.c != 0.0 or self.c_rot != 0.0

    def undamped(self):
        if self.k == self.k_rot == self.k_axial == 0:
            return None
        return replace(self, c=0.0, c_rot=0.0)

    def ops(self, kind):
        K = kind_of(kind)

        def mat(t, r, a):
            P = np.zeros((K.d, K.d))
            for i in K.transverse:
                P[i, i] = t
            for i in K.rotations:
                P[i, i] = r
            if K.axial is not None:
                P[K.axial, K.axial] = a
            return P

        P1 = mat(self.c, self.c_rot, 0.0) if self.damped else None
        return (O.Point(P0=mat(self.k, self.k_rot, self.k_axial), P1=P1),)

    def shape_kinematics(self, shape, idx, prev, *, weights):
        j = idx[-1]
        return (shape.w[j], shape.psi[j])

    def shape_energies(self, kin, omega):
        """``U = 1/2 (k w^2 + k_rot psi^2)`` (the dampers store none)."""
        w, psi = kin
        return 0.5 * (self.k * w**2 + self.k_rot * psi**2), 0.0


@dataclass(frozen=True, kw_only=True)
class RigidBody(Element):
    """Rigid body of ``length`` (m) with ``mass``, ``inertia_cg`` about its centre of mass
    and the centre of mass at ``cg`` (m) from its left end, on the local x axis.

    Kinematics ``u_b = R(length) u_a`` (the kind's rigid link); its inertia in the left
    station's coordinates is ``s^2 (m A^T A + J_cg B^T B)`` with ``A`` the translations of
    the centre of mass (``R(cg)``'s translation rows) and ``B`` the rotations.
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

    def inertia_matrix(self, kind) -> np.ndarray:
        """``m A^T A + J_cg B^T B`` (d, d) in the left station's coordinates."""
        K = kind_of(kind)
        A = K.rigid_link(self.cg)[list(K.translations)]
        B = np.eye(K.d)[list(K.rotations)]
        return self.mass * A.T @ A + self.inertia_cg * B.T @ B

    def ops(self, kind):
        K = kind_of(kind)
        return (O.Point(P2=self.inertia_matrix(K)),
                O.Map(R=K.rigid_link(self.length), length=self.length))

    def mirrored(self):
        return replace(self, cg=self.length - self.cg)

    def shape_kinematics(self, shape, idx, prev, *, weights):
        return (shape.w[prev], shape.psi[prev])

    def shape_energies(self, kin, omega):
        """``T* = 1/2 (m (w_a + c psi_a)^2 + J_cg psi_a^2)`` (left-end motion)."""
        w, psi = kin
        return 0.0, 0.5 * (self.mass * (w + self.cg * psi) ** 2 + self.inertia_cg * psi**2)


# ------------------------------------------------------------------------ releases
@dataclass(frozen=True, kw_only=True)
class Hinge(Element):
    """Rotational spring joining two sections: ``psi_right = psi_left + M / k_rot``."""

    type_name: ClassVar[str] = "hinge"
    k_rot: float
    axis: str | None = None

    def __post_init__(self):
        _check(self.k_rot, "k_rot", positive=True)

    def ops(self, kind):
        K = kind_of(kind)
        return (O.Release(dof=K.rotation_dof(self.axis), num=(float(self.k_rot),)),)

    def shape_kinematics(self, shape, idx, prev, *, weights):
        return shape.psi[idx[-1]] - shape.psi[prev]

    def shape_energies(self, kin, omega):
        """``U = 1/2 k_rot (psi_b - psi_a)^2``."""
        return 0.5 * self.k_rot * kin**2, 0.0


@dataclass(frozen=True, kw_only=True)
class Pin(Element):
    """Moment-free hinge: ``M = 0`` on both sides, the slope is free to jump."""

    type_name: ClassVar[str] = "pin"
    rotation_role: ClassVar[str] = "pin"
    axis: str | None = None

    def ops(self, kind):
        K = kind_of(kind)
        return (O.Release(dof=K.rotation_dof(self.axis)),)

    def shape_kinematics(self, shape, idx, prev, *, weights):
        return ()

    def shape_energies(self, kin, omega):
        """Stores no energy."""
        return 0.0, 0.0


@dataclass(frozen=True, kw_only=True)
class Support(Element):
    """Intermediate pinned support: the translations are fixed, the reactions free."""

    type_name: ClassVar[str] = "support"
    rotation_role: ClassVar[str] = "neutral"

    def ops(self, kind):
        K = kind_of(kind)
        return (O.Constrain(rows=np.eye(K.d)[list(K.translations)]),)

    def shape_kinematics(self, shape, idx, prev, *, weights):
        return ()

    def shape_energies(self, kin, omega):
        """Stores no energy."""
        return 0.0, 0.0


@dataclass(frozen=True, kw_only=True)
class Angle(Element):
    """A turn of the local frame at a station (Book 1976: "angle in the arm shape").

    The following elements' x axis is turned by ``angle_deg`` about the current frame's
    ``axis`` (right-handed): in a planar frame about y (in the plane of vibration); in a
    spatial chain about x, y or z (y: in the x-z plane, z: out of it). Displacements and
    forces are re-expressed in the new frame, ``u_new = R u_old``.

    Sense: about y the new x axis is ``(cos a, 0, -sin a)`` in the old frame, so in a
    drawing with x to the right and z up (``flexdyn show``) a positive angle turns the
    following elements clockwise, toward -z -- the opposite sense of a structure
    member's absolute ``direction_deg`` (from +x toward +z). See README.md, "Geometry
    and the sense of turns".
    """

    type_name: ClassVar[str] = "angle"
    angle_deg: float
    axis: str = "y"
    reversed_: bool = False

    def __post_init__(self):
        _check(self.angle_deg, "angle_deg")
        if self.axis not in ("x", "y", "z"):
            raise ModelError(f"must be x, y or z (got {self.axis!r})", field="axis")

    @property
    def required_state(self):
        return "planar_frame" if self.axis == "y" else "spatial"

    def rotation(self) -> np.ndarray:
        """The 3x3 ``R`` (components in the new frame of a vector of the old frame)."""
        R3 = rotation_matrix(self.axis, math.radians(self.angle_deg))
        return R3.T if self.reversed_ else R3

    def matrix(self, kind):
        """``R`` (d, d) for the state kind."""
        K = kind_of(kind)
        if K.axial is None:
            raise ModelError("an angle needs state planar_frame or spatial (the chain's "
                             f"state is {K.name})", field="type")
        R = K.frame_rotation(rotation_matrix(self.axis, np.radians(self.angle_deg)))
        if R is None:
            raise ModelError(f"a {K.name} turns about y only (use state: spatial)",
                             field="axis")
        if self.reversed_:
            Q = K.Q
            R = Q @ R.T @ Q
        return R

    def ops(self, kind):
        return (O.Map(R=self.matrix(kind), rotation3=self.rotation()),)

    def mirrored(self):
        return replace(self, reversed_=not self.reversed_)
