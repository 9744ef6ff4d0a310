"""State kinds: which displacements each station carries.

* ``planar_bending`` (default, 4 states): ``u = [w, psi]``, ``f = [V, M]``; public state
  ``[w, psi, M, V]`` (see :mod:`flexdyn.tmm`).
* ``planar_frame`` (6 states): ``u = [u, w, psi]`` (axial, transverse, slope),
  ``f = [N, V, M]`` (axial force, shear, moment); bending in the x-z plane exactly as
  for ``planar_bending``; ``N = EA u'``. Public state ``[u, w, psi, N, V, M]``.
* ``spatial`` (12 states): ``u = [u, v, w, tx, ty, tz]`` (translations along the local
  x, y, z axes and small rotations about them, right-handed), ``f = [N, Vy, Vz, T, My,
  Mz]``. Bending in the x-z plane uses the slope ``psi = dw/dx = -ty``; in the x-y plane
  ``dv/dx = tz``. Public state ``[u..tz, N..Mz]``.

Forces are work-conjugate to the displacements in every kind, so every matrix of the
sweep stays symmetric.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexdyn.errors import ModelError

__all__ = ["Kind", "KINDS", "kind_of"]


@dataclass(frozen=True, eq=False)
class Kind:
    """Description of one state kind (see module docstring)."""

    name: str
    dofs: tuple
    forces: tuple
    mirror: np.ndarray
    boundaries: dict
    translations: tuple
    rotations: tuple
    release: int                 # default DOF released by a pin or hinge
    axes: dict = field(default_factory=dict)   # rotation DOF by axis name

    @property
    def d(self) -> int:
        return len(self.dofs)

    def boundary_rows(self, name):
        try:
            idx = self.boundaries[name]
        except KeyError:
            raise ModelError(f"unknown boundary condition {name!r} for state {self.name}; "
                             f"expected one of {', '.join(self.boundaries)}") from None
        return tuple(np.eye(self.d)[i] for i in idx)

    def rotation_dof(self, axis=None) -> int:
        if axis is None:
            return self.release
        try:
            return self.axes[axis]
        except KeyError:
            raise ModelError(f"axis {axis!r} is not available in state {self.name} "
                             f"(expected one of {', '.join(self.axes)})", field="axis") from None

    def state_vector(self, u, f):
        """Public state from ``u`` and ``f`` (batch, d, k): ``[w, psi, M, V]`` or ``[u; f]``."""
        if self.name == "planar_bending":
            return np.concatenate([u, f[:, 1:2], f[:, 0:1]], axis=1)
        return np.concatenate([u, f], axis=1)

    def split_state(self, z):
        """Inverse of :meth:`state_vector`: ``(u, f)``."""
        d = self.d
        if self.name == "planar_bending":
            return z[:, 0:2], np.concatenate([z[:, 3:4], z[:, 2:3]], axis=1)
        return z[:, :d], z[:, d:]

    @property
    def state_names(self):
        if self.name == "planar_bending":
            return ("w", "psi", "M", "V")
        return self.dofs + self.forces

    def rigid_link(self, length):
        """Displacements at ``x + length`` of a rigid segment in terms of those at ``x``."""
        R = np.eye(self.d)
        L = float(length)
        if self.name == "planar_bending":
            R[0, 1] = L
        elif self.name == "planar_frame":
            R[1, 2] = L
        else:
            R[1, 5] = L          # v += L tz
            R[2, 4] = -L         # w -= L ty
        return R


KINDS = {
    "planar_bending": Kind(
        name="planar_bending", dofs=("w", "psi"), forces=("V", "M"),
        mirror=np.diag([1.0, -1.0]),
        boundaries={"clamped": (0, 1), "free": (), "pinned": (0,), "sliding": (1,)},
        translations=(0,), rotations=(1,), release=1, axes={"y": 1}),
    "planar_frame": Kind(
        name="planar_frame", dofs=("u", "w", "psi"), forces=("N", "V", "M"),
        mirror=np.diag([-1.0, 1.0, -1.0]),
        boundaries={"clamped": (0, 1, 2), "free": (), "pinned": (0, 1), "sliding": (2,)},
        translations=(0, 1), rotations=(2,), release=2, axes={"y": 2}),
    "spatial": Kind(
        name="spatial", dofs=("u", "v", "w", "tx", "ty", "tz"),
        forces=("N", "Vy", "Vz", "T", "My", "Mz"),
        mirror=np.diag([-1.0, -1.0, 1.0, -1.0, -1.0, 1.0]),
        boundaries={"clamped": (0, 1, 2, 3, 4, 5), "free": (), "pinned": (0, 1, 2),
                    "sliding": (3, 4, 5)},
        translations=(0, 1, 2), rotations=(3, 4, 5), release=4,
        axes={"x": 3, "y": 4, "z": 5}),
}


def kind_of(obj) -> Kind:
    """The :class:`Kind` of a chain, a kind name or a kind."""
    if isinstance(obj, Kind):
        return obj
    if isinstance(obj, str):
        return KINDS[obj]
    return KINDS[getattr(obj, "state", None) or "planar_bending"]
