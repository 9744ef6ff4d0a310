"""A chain model: boundary conditions and elements from left to right.

Stations: station 0 is the left end, station ``k`` is just after element ``k``
(1-based), station ``n`` (``"right"``) is the right end. A load "at station k" acts
at the junction between elements ``k`` and ``k + 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from flexdyn.errors import InputError, ModelError
from flexdyn.model.elements import Element, GroundSpring, Hinge, Member, Pin, PointMass, \
    RigidBody, Support

__all__ = ["Chain", "BOUNDARY_KINDS"]

BOUNDARY_KINDS = ("clamped", "free", "pinned", "sliding")


@dataclass(frozen=True, eq=False)
class Chain:
    """A planar bending chain.

    Parameters
    ----------
    elements : sequence of Element
        Left to right.
    left, right : str
        Boundary conditions: ``clamped`` (w = psi = 0), ``free`` (M = V = 0),
        ``pinned`` (w = M = 0) or ``sliding`` (psi = V = 0).
    name : str
        Used in reports.
    source : str, optional
        File the chain was read from (named in error messages).
    analyses : dict, optional
        The model file's ``analyses:`` section (used by ``flexdyn run``).
    """

    elements: tuple
    left: str = "clamped"
    right: str = "free"
    name: str = "model"
    source: str | None = None
    analyses: dict | None = field(default=None, repr=False)
    state: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "elements", tuple(self.elements))
        object.__setattr__(self, "state", self._infer_state())
        for side in ("left", "right"):
            kind = getattr(self, side)
            if kind not in BOUNDARY_KINDS:
                raise ModelError(f"unknown boundary condition {kind!r}; expected one of "
                                 f"{', '.join(BOUNDARY_KINDS)}", source=self.source,
                                 item="boundary", field=side)
        if not self.elements:
            raise ModelError("the chain has no elements", source=self.source, item="elements")
        for i, el in enumerate(self.elements):
            if not isinstance(el, Element):
                raise ModelError(f"is not an element (got {type(el).__name__})",
                                 source=self.source, item=f"elements[{i}]")
        self._check_structure()

    def _infer_state(self):
        from flexdyn.model.elements import Angle

        kinds = ("planar_bending", "planar_frame", "spatial")
        if self.state is not None and self.state not in kinds:
            raise ModelError(f"unknown state {self.state!r}; expected one of {', '.join(kinds)}",
                             source=self.source, item="state")
        angles = [el for el in self.elements if isinstance(el, Angle)]
        axes = {getattr(el, "axis", None) for el in self.elements} - {None, "y"}
        inferred = "spatial" if axes else ("planar_frame" if angles else "planar_bending")
        if self.state is None:
            return inferred
        order = {k: i for i, k in enumerate(kinds)}
        if order[self.state] < order[inferred]:
            i = next(i for i, el in enumerate(self.elements)
                     if isinstance(el, Angle) or getattr(el, "axis", None) not in (None, "y"))
            raise ModelError(f"needs state {inferred} (the chain has "
                             f"{'angles' if angles else 'out-of-plane axes'}); got {self.state}",
                             source=self.source, item=f"elements[{i}]", field="type")
        return self.state

    @property
    def kind(self):
        """The :class:`flexdyn.tmm.kinds.Kind` of the chain's state."""
        from flexdyn.tmm.kinds import KINDS

        return KINDS[self.state]

    # ------------------------------------------------------------------ checks
    def _err(self, i, message, fieldname="type"):
        el = self.elements[i]
        return ModelError(message, source=self.source, item=f"elements[{i}] ({el.type_name})",
                          field=fieldname)

    def _check_structure(self):
        els = self.elements
        n = len(els)

        def rot_free_end(side):
            return getattr(self, side) in ("free", "pinned")

        def neutral(el):
            # zero-length element that neither resists nor carries rotation
            return (isinstance(el, PointMass) and el.inertia == 0) or (
                isinstance(el, GroundSpring) and el.k_rot == 0 and el.c_rot == 0) or isinstance(
                el, Support)

        from flexdyn.model.joints import Joint

        # a pin (or an elbow joint) whose slope on one side is attached to nothing
        for i, el in enumerate(els):
            if isinstance(el, Joint) and el.to == "link":
                j = i + 1
                while j < n and neutral(els[j]):
                    j += 1
                k = i - 1
                while k >= 0 and neutral(els[k]):
                    k -= 1
                if (j >= n and self.right in ("free", "pinned")) or (
                        k < 0 and self.left in ("free", "pinned")):
                    raise self._err(i, "an elbow joint (to: link) at a free end drives nothing; "
                                       "use to: ground at a supported base, or add the link")
                continue
            if not isinstance(el, Pin):
                continue
            j = i - 1
            while j >= 0 and neutral(els[j]):
                j -= 1
            if j < 0 and rot_free_end("left"):
                raise self._err(i, f"a pin at the {self.left} left end leaves a massless, "
                                   "unrestrained rotation (a pin at a free end)")
            if j >= 0 and isinstance(els[j], Pin):
                raise self._err(i, f"two pins (elements[{j}] and elements[{i}]) with nothing "
                                   "between them that carries rotation")
            j = i + 1
            while j < n and neutral(els[j]):
                j += 1
            if j >= n and rot_free_end("right"):
                raise self._err(i, f"a pin at the {self.right} right end leaves a massless, "
                                   "unrestrained rotation (a pin at a free end)")
        if not any(isinstance(el, (Member, PointMass, RigidBody)) for el in els):
            raise ModelError("the chain has no mass (no beam, mass or rigid body)",
                             source=self.source, item="elements")

    # --------------------------------------------------------------- geometry
    @property
    def n_elements(self) -> int:
        return len(self.elements)

    @property
    def n_stations(self) -> int:
        return len(self.elements) + 1

    @property
    def total_length(self) -> float:
        return float(sum(el.length for el in self.elements))

    def station_positions(self) -> np.ndarray:
        """x (m) of stations 0..n."""
        return np.concatenate([[0.0], np.cumsum([el.length for el in self.elements])])

    @property
    def damped(self) -> bool:
        return any(el.damped for el in self.elements)

    def station_index(self, spec, *, what: str = "station") -> int:
        """Resolve ``0..n``, ``"left"``, ``"right"`` (or a string of an int) to an index."""
        n = self.n_elements
        if isinstance(spec, str):
            text = spec.strip().lower()
            if text == "left":
                return 0
            if text in ("right", "tip", "end"):
                return n
            try:
                spec = int(text)
            except ValueError:
                raise InputError(f"station {spec!r} is not an integer 0..{n}, 'left' or "
                                 "'right'", item=what) from None
        if isinstance(spec, bool) or not isinstance(spec, (int, np.integer)):
            raise InputError(f"station {spec!r} is not an integer", item=what)
        if spec < 0 or spec > n:
            raise InputError(f"station {spec} is out of range 0..{n} (the chain has {n} "
                             "elements)", item=what)
        return int(spec)

    # ---------------------------------------------------------- derived chains
    def mirrored(self) -> "Chain":
        """The chain seen from its right end (x -> L - x)."""
        return replace(self, elements=tuple(el.mirrored() for el in reversed(self.elements)),
                       left=self.right, right=self.left, analyses=None, state=self.state)

    def with_elements(self, elements) -> "Chain":
        return replace(self, elements=tuple(elements))

    def refined(self, pieces) -> tuple["Chain", list[tuple[int, float]]]:
        """Split member ``i`` into ``pieces[i]`` equal parts.

        Returns the refined chain and, for each of its stations, ``(element, x_local)``:
        the original element index (1-based, 0 for the left end) the station ends, and
        its distance from that element's left end.
        """
        new = []
        where = [(0, 0.0)]
        for i, (el, p) in enumerate(zip(self.elements, pieces), start=1):
            parts = el.refine(int(p)) if p > 1 else (el,)
            x = 0.0
            for part in parts:
                new.append(part)
                x += part.length
                where.append((i, x))
            where[-1] = (i, el.length)
        return replace(self, elements=tuple(new), analyses=None), where

    # -------------------------------------------------------- rigid-body modes
    def rigid_body_modes(self) -> int:
        """Number of zero-frequency (rigid-body / mechanism) modes, from kinematics.

        Zero-energy motions are rigid between releases: the station displacements are
        linear in the rigid motion of the first segment (``d`` parameters) and one
        rotation parameter per pin (or elbow joint without static stiffness); members and
        rigid bodies carry them rigidly, angles rotate them. Boundary conditions,
        supports, ground springs and base joints are linear constraints on the
        parameters; the count is the dimension of their null space.
        """
        from flexdyn.model.elements import Angle, Hinge, Member, RigidBody
        from flexdyn.model.joints import Joint

        K = self.kind
        d = K.d
        L = max(self.total_length, 1e-300)

        def static_z(el):
            N, D = el.impedance_polys()
            d0 = np.polyval(D, 0.0)
            return np.inf if d0 == 0 else np.polyval(N, 0.0) / d0

        releases = [i for i, el in enumerate(self.elements)
                    if isinstance(el, Pin) or (isinstance(el, Joint) and el.to == "link"
                                               and static_z(el) == 0)]
        npar = d + len(releases)
        X = np.zeros((d, npar))
        X[:, :d] = np.eye(d)
        scale = np.ones(d)
        for i in K.translations:
            scale[i] = 1.0 / L          # rows in consistent units
        rows = []

        def fix(dofs):
            for i in dofs:
                rows.append(X[i] * scale[i])

        fix(K.boundaries[self.left])
        for i, el in enumerate(self.elements):
            if i in releases:
                dof = K.rotation_dof(getattr(el, "axis", None))
                X = X.copy()
                X[dof] = 0.0
                X[dof, d + releases.index(i)] = 1.0
            elif isinstance(el, (Member, RigidBody)):
                X = K.rigid_link(el.length) @ X
            elif isinstance(el, Angle):
                X = el.matrix(K) @ X
            elif isinstance(el, Support):
                fix(K.translations)
            elif isinstance(el, GroundSpring):
                if el.k > 0 or el.c > 0:
                    fix([t for t in K.translations if t != 0 or K.name == "planar_bending"])
                if el.k_axial > 0 and K.name != "planar_bending":
                    fix([0])
                if el.k_rot > 0 or el.c_rot > 0:
                    fix(K.rotations)
            elif isinstance(el, Joint) and el.to == "ground" and static_z(el) != 0:
                fix([K.rotation_dof(el.axis)])
            elif isinstance(el, Hinge) or isinstance(el, Joint):
                pass
        fix(K.boundaries[self.right])
        if not rows:
            return npar
        sv = np.linalg.svd(np.array(rows), compute_uv=False)
        rank = int(np.sum(sv > 1e-10 * max(1.0, sv[0])))
        return npar - rank

    def frequency_scale(self) -> float:
        """A characteristic angular frequency (rad/s) used to scale searches."""
        L = max(self.total_length, 1e-12)
        cands = []
        for el in self.elements:
            if isinstance(el, Member):
                cands.append((math.pi / L) ** 2 * math.sqrt(el.EI / el.mass_per_length))
        if not cands:
            m = sum(getattr(el, "mass", 0.0) for el in self.elements) or 1.0
            k = [el.k for el in self.elements if isinstance(el, GroundSpring) and el.k > 0]
            k += [el.k_rot for el in self.elements if isinstance(el, (GroundSpring,)) and el.k_rot > 0]
            k += [el.k_rot for el in self.elements if isinstance(el, Hinge)]
            cands.append(math.sqrt(min(k) / m) if k else 1.0)
        return float(min(cands))
