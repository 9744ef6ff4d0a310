"""State kinds: which displacements each station carries, described by data.

Every kind uses ONE internal ordering, ``z = [u; f]``: the ``d`` displacements ``u``
followed by their work-conjugate internal forces ``f`` (so every matrix of the sweep is
symmetric on the undamped path). Nothing in flexdyn switches on the kind's name: a kind
is the data below, and code reads the data.

* ``planar_bending`` (4 states): ``u = [w, psi]``, ``f = [V, M]``. Its *public* state
  (reports, ``transfer()`` of elements, mode shapes) is ``[w, psi, M, V]`` (Book 1976);
  :attr:`Kind.public` is the permutation from ``[u; f]`` to that order.
* ``planar_frame`` (6 states): ``u = [u, w, psi]`` (axial, transverse, slope),
  ``f = [N, V, M]``; bending in the x-z plane as for ``planar_bending``, ``N = EA u'``.
* ``spatial`` (12 states): ``u = [u, v, w, tx, ty, tz]`` (translations along the local
  x, y, z axes and small rotations about them, right-handed), ``f = [N, Vy, Vz, T, My,
  Mz]``. Bending in the x-z plane uses the slope ``psi = dw/dx = -ty`` (so its moment
  is ``-My``); in the x-y plane ``dv/dx = tz``.

Signs (see :mod:`flexdyn.tmm`): a point element with dynamic stiffness ``P`` gives
``f+ = f- + P u``; a member's dynamic stiffness ``D`` maps ``[u_a; u_b]`` to the forces
applied on it, ``[-f_a; f_b]``. Seen from the other end (``x -> -x``) displacements
become ``Q u`` and forces ``-Q f`` with the diagonal :attr:`Kind.mirror` ``Q``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexdyn.errors import ModelError

__all__ = ["Kind", "KINDS", "kind_of", "BendingPlane"]


@dataclass(frozen=True)
class BendingPlane:
    """Where a bending field sits in a kind: ``w = u[w]``, ``psi = sign * u[psi]``.

    ``axis`` names the rotation axis of the plane's slope (``y`` for the x-z plane,
    ``z`` for the x-y plane); ``inertia`` is the name of the member field holding the
    plane's rotary inertia and ``stiffness`` that of its bending stiffness.
    """

    w: int
    psi: int
    sign: float
    axis: str
    stiffness: str = "EI"
    inertia: str = "rotary_inertia_per_length"


@dataclass(frozen=True, eq=False)
class Kind:
    """Description of one state kind (see module docstring).

    Attributes
    ----------
    name : str
    dofs, forces : tuple of str
        Names of ``u`` and of the conjugate ``f``.
    mirror : ndarray (d,)
        Diagonal of ``Q`` (``u -> Q u`` under ``x -> -x``).
    boundaries : dict
        Boundary name -> displacement indices it fixes.
    translations, rotations : tuple of int
    transverse : tuple of int
        Translations transverse to the local x axis (where a ground spring's ``k`` acts).
    axial, torsion : int or None
        The axial displacement and the twist (rod fields of members), if the kind has them.
    release : int
        Rotation released by a pin, hinge or joint without ``axis``.
    axes : dict
        Axis name -> rotation index.
    link : ndarray (d, d)
        Rigid link over a length ``L`` along x: ``u(x + L) = (I + L link) u(x)``.
    bending : tuple of BendingPlane
    public : tuple of int
        ``z_public = z[public]`` for ``z = [u; f]``.
    public_names : tuple of str
    t3, r3, r3sign : tuple
        The 3-D axis (0, 1, 2 for x, y, z) of each translation and rotation, and the
        sign relating each rotation to the rotation about that axis.
    """

    name: str
    dofs: tuple
    forces: tuple
    mirror: np.ndarray
    boundaries: dict
    translations: tuple
    rotations: tuple
    transverse: tuple
    axial: int | None
    torsion: int | None
    release: int
    axes: dict
    link: np.ndarray
    bending: tuple
    public: tuple
    public_names: tuple = field(default=())
    t3: tuple = ()
    r3: tuple = ()
    r3sign: tuple = ()

    @property
    def d(self) -> int:
        """Number of displacements per station."""
        return len(self.dofs)

    @property
    def state_names(self) -> tuple:
        """Names of the public state components."""
        return self.public_names

    @property
    def Q(self) -> np.ndarray:
        """The mirror as a matrix."""
        return np.diag(self.mirror)

    def boundary_rows(self, name):
        """Constraint rows ``c`` (``c . u = 0``) of a boundary condition."""
        try:
            idx = self.boundaries[name]
        except KeyError:
            raise ModelError(f"unknown boundary condition {name!r} for state {self.name}; "
                             f"expected one of {', '.join(self.boundaries)}") from None
        return tuple(np.eye(self.d)[i] for i in idx)

    def rotation_dof(self, axis=None) -> int:
        """Rotation index for ``axis`` (``None``: the kind's default release)."""
        if axis is None:
            return self.release
        try:
            return self.axes[axis]
        except KeyError:
            raise ModelError(f"axis {axis!r} is not available in state {self.name} "
                             f"(expected one of {', '.join(self.axes)})", field="axis") from None

    def rigid_link(self, length) -> np.ndarray:
        """Displacements at ``x + length`` of a rigid segment in terms of those at ``x``."""
        return np.eye(self.d) + float(length) * self.link

    def to_public(self, z):
        """Public state from ``z = [u; f]`` along axis ``-2`` (shape ``(..., 2d, k)``)."""
        return np.take(z, self.public, axis=-2)

    def state_vector(self, u, f):
        """Public state from ``u`` and ``f`` (each ``(..., d, k)``)."""
        return self.to_public(np.concatenate([u, f], axis=-2))

    def split_state(self, z):
        """``(u, f)`` from a public state (inverse of :meth:`state_vector`)."""
        inv = np.argsort(self.public)
        zz = np.take(z, inv, axis=-2)
        return zz[..., :self.d, :], zz[..., self.d:, :]

    def public_transfer(self, T):
        """A transfer matrix ``(n, 2d, 2d)`` in ``[u; f]`` order re-expressed in public order."""
        p = np.asarray(self.public)
        return T[..., p[:, None], p[None, :]]

    def frame_rotation(self, R3):
        """``R`` (d, d) re-expressing displacements after a turn of the local axes whose
        3-D version is ``R3``; ``None`` if the turn leaves the kind's plane."""
        R3 = np.asarray(R3, dtype=float)
        R = np.zeros((self.d, self.d))
        for idx, ax, sg in ((self.translations, self.t3, (1.0,) * len(self.t3)),
                            (self.rotations, self.r3, self.r3sign)):
            others = [a for a in range(3) if a not in ax]
            if others and np.max(np.abs(R3[np.ix_(ax, others)])) > 1e-14:
                return None
            S = np.diag(sg)
            R[np.ix_(idx, idx)] = S @ R3[np.ix_(ax, ax)] @ S
        return R

    def __repr__(self):
        return f"Kind({self.name})"


def _link(d, pairs):
    L = np.zeros((d, d))
    for i, j, v in pairs:
        L[i, j] = v
    return L


KINDS = {
    "planar_bending": Kind(
        name="planar_bending", dofs=("w", "psi"), forces=("V", "M"),
        mirror=np.array([1.0, -1.0]),
        boundaries={"clamped": (0, 1), "free": (), "pinned": (0,), "sliding": (1,)},
        translations=(0,), rotations=(1,), transverse=(0,), axial=None, torsion=None,
        release=1, axes={"y": 1}, link=_link(2, [(0, 1, 1.0)]),
        bending=(BendingPlane(w=0, psi=1, sign=1.0, axis="y"),),
        public=(0, 1, 3, 2), public_names=("w", "psi", "M", "V"),
        t3=(2,), r3=(1,), r3sign=(-1.0,)),
    "planar_frame": Kind(
        name="planar_frame", dofs=("u", "w", "psi"), forces=("N", "V", "M"),
        mirror=np.array([-1.0, 1.0, -1.0]),
        boundaries={"clamped": (0, 1, 2), "free": (), "pinned": (0, 1), "sliding": (2,)},
        translations=(0, 1), rotations=(2,), transverse=(1,), axial=0, torsion=None,
        release=2, axes={"y": 2}, link=_link(3, [(1, 2, 1.0)]),
        bending=(BendingPlane(w=1, psi=2, sign=1.0, axis="y"),),
        public=(0, 1, 2, 3, 4, 5), public_names=("u", "w", "psi", "N", "V", "M"),
        t3=(0, 2), r3=(1,), r3sign=(-1.0,)),
    "spatial": Kind(
        name="spatial", dofs=("u", "v", "w", "tx", "ty", "tz"),
        forces=("N", "Vy", "Vz", "T", "My", "Mz"),
        mirror=np.array([-1.0, -1.0, 1.0, -1.0, -1.0, 1.0]),
        boundaries={"clamped": (0, 1, 2, 3, 4, 5), "free": (), "pinned": (0, 1, 2),
                    "sliding": (3, 4, 5)},
        translations=(0, 1, 2), rotations=(3, 4, 5), transverse=(1, 2), axial=0, torsion=3,
        release=4, axes={"x": 3, "y": 4, "z": 5},
        link=_link(6, [(1, 5, 1.0), (2, 4, -1.0)]),
        bending=(BendingPlane(w=2, psi=4, sign=-1.0, axis="y"),
                 BendingPlane(w=1, psi=5, sign=1.0, axis="z", stiffness="EI_z",
                              inertia="rotary_inertia_per_length_z")),
        public=tuple(range(12)),
        public_names=("u", "v", "w", "tx", "ty", "tz", "N", "Vy", "Vz", "T", "My", "Mz"),
        t3=(0, 1, 2), r3=(0, 1, 2), r3sign=(1.0, 1.0, 1.0)),
}


def kind_of(obj) -> Kind:
    """The :class:`Kind` of a chain (its ``state``), a kind name or a kind."""
    if isinstance(obj, Kind):
        return obj
    if isinstance(obj, str):
        return KINDS[obj]
    return KINDS[getattr(obj, "state", None) or "planar_bending"]
