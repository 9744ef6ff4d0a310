"""Parallel elements: two or more sub-chains joined at both ends (Book 1976, element
table: "parallel elements").

Each branch is a sequence of elements (beams, masses, springs, rigid bodies, hinges,
joints, pins, supports between its members, angles in frames). It compiles to a
:class:`flexdyn.tmm.ops.Composite`: every branch is condensed to its two end stations
by the same sweep as a chain (:func:`flexdyn.tmm.sweep.two_port`), with the left
station's displacements kept, so the branch's two-port dynamic stiffness is exact and
stable and its clamped-clamped count (the negative pivots of the eliminated interior)
comes with it. The branches add: ``D = sum_b D_b``, ``J0 = sum_b J_b``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from flexdyn.errors import ModelError
from flexdyn.model.elements import Element, Member, Support
from flexdyn.tmm import ops as O
from flexdyn.tmm.kinds import kind_of

__all__ = ["Parallel"]


@dataclass(frozen=True, kw_only=True)
class Parallel(Member):
    """Branches (tuples of elements) joined rigidly at both ends."""

    type_name: ClassVar[str] = "parallel"
    splittable: ClassVar[bool] = False
    branches: tuple

    def __post_init__(self):
        br = tuple(tuple(b) for b in self.branches)
        object.__setattr__(self, "branches", br)
        if len(br) < 2:
            raise ModelError("needs at least two branches", field="branches")
        lengths = []
        for i, b in enumerate(br):
            if not b:
                raise ModelError(f"branch {i} is empty", field="branches")
            members = [j for j, el in enumerate(b) if isinstance(el, Member)]
            if not members:
                raise ModelError(f"branch {i}: a parallel branch needs at least one beam",
                                 field="branches")
            for j, el in enumerate(b):
                if not isinstance(el, Element):
                    raise ModelError(f"branch {i}: item {j} is not an element",
                                     field="branches")
                if isinstance(el, Support) and (j < members[0] or j > members[-1]):
                    raise ModelError(f"branch {i}: a support at the end of a branch would "
                                     "support the common station; put it outside the "
                                     "parallel element", field="branches")
            lengths.append(sum(el.length for el in b))
        if max(lengths) - min(lengths) > O.BRANCH_RTOL * max(max(lengths), 1e-300):
            raise ModelError(f"branches have different lengths {lengths}", field="branches")
        object.__setattr__(self, "length", float(lengths[0]))

    @property
    def damped(self):
        return any(el.damped for b in self.branches for el in b)

    @property
    def required_state(self):
        need = [el.required_state for b in self.branches for el in b]
        order = ("planar_frame", "spatial")
        need = [n for n in need if n is not None]
        return max(need, key=order.index) if need else None

    def undamped(self):
        return Parallel(branches=tuple(tuple(e for e in (el.undamped() for el in b)
                                             if e is not None) for b in self.branches))

    def ops(self, kind):
        K = kind_of(kind)
        branches = []
        for i, b in enumerate(self.branches):
            ops = []
            for j, el in enumerate(b):
                try:
                    ops.extend(el.ops(K))
                except ModelError as exc:
                    raise ModelError(f"branch {i}, item {j} ({el.type_name}): {exc.message}",
                                     field=exc.field or "branches") from None
            branches.append(tuple(ops))
        return (O.Composite(branches=tuple(branches), length=self.length, d=K.d),)

    def mirrored(self):
        return Parallel(branches=tuple(tuple(el.mirrored() for el in reversed(b))
                                       for b in self.branches))

    def refine(self, pieces):
        return (self,)

    def split(self, fraction):
        raise NotImplementedError("a parallel element is not split")

    def clamped_count(self, omega):
        from flexdyn.tmm.laplace import Laplace

        op = self.ops("planar_bending")[0]
        return op.stiffness(Laplace.from_omega(np.asarray(omega, dtype=float)), count=True)[1]

    def parameters(self):
        return {"branches": [[el.type_name for el in b] for b in self.branches]}
