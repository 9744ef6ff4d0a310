"""Parallel elements: two or more sub-chains clamped together at both ends (Book 1976,
element table: "parallel elements").

Each branch is a sequence of elements that have transfer matrices (beams, masses,
springs, rigid bodies, hinges, joints). Its 4x4 dynamic stiffness between the two
common end stations is built stably: the branch is cut into groups of phase at most
one (members split as needed, zero-length elements attached to a neighbouring
member piece), each group's transfer-matrix product (well conditioned) is turned into
a stiffness, and the groups are joined in series by condensing the middle nodes
exactly (as in the sweep). The branches add: ``D = sum_b D_b``. Clamped-clamped count
(Wittrick-Williams ``J0``): with both end stations fixed the branches are independent,
so ``J0 = sum_b J_b`` where ``J_b`` counts the clamped-clamped natural frequencies of
branch ``b`` (certified by flexdyn's own count).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from flexdyn.errors import ModelError
from flexdyn.model.elements import Member, Pin, Support
from flexdyn.tmm.small import mul
from flexdyn.tmm.uniform import stiffness_from_transfer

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
            for el in b:
                if isinstance(el, (Pin, Support)):
                    raise ModelError(f"branch {i}: a {el.type_name} has no transfer matrix "
                                     "(not allowed inside a parallel branch)", field="branches")
            lengths.append(sum(el.length for el in b))
        if max(lengths) - min(lengths) > 1e-9 * max(max(lengths), 1e-300):
            raise ModelError(f"branches have different lengths {lengths}", field="branches")
        object.__setattr__(self, "length", float(lengths[0]))

    @property
    def damped(self):
        return any(el.damped for b in self.branches for el in b)

    @property
    def mass_per_length(self):       # used only for scale estimates
        return sum(getattr(el, "mass_per_length", 0.0) for b in self.branches for el in b) or 1.0

    @property
    def EI(self):                    # used only for scale estimates
        return sum(getattr(el, "EI", 0.0) for b in self.branches for el in b) or 1.0

    def _branch_D(self, b, lap):
        import math

        s_abs = float(np.max(np.abs(lap.s))) if lap.n else 0.0
        groups, cur, phase, pending = [], None, 0.0, []
        for el in b:
            if isinstance(el, Member) and hasattr(el, "field_terms"):
                lam = el.length * (el.mass_per_length * s_abs**2 / el.EI) ** 0.25
                kga = getattr(el, "kGA", math.inf)
                if math.isfinite(kga):
                    lam = max(lam, el.length * s_abs * math.sqrt(el.mass_per_length / kga))
                p = max(1, int(math.ceil(lam)))
                for piece in el.refine(p):
                    if cur is not None and phase + lam / p > 1.0:
                        groups.append(cur)
                        cur, phase = None, 0.0
                    T = piece.transfer(lap)
                    for z in pending:           # zero-length elements waiting for a member
                        T = mul(T, z)
                    pending = []
                    cur = T if cur is None else mul(T, cur)
                    phase += lam / p
            else:
                T = el.transfer(lap)
                if cur is None:
                    pending.append(T)
                else:
                    cur = mul(T, cur)
        if cur is None:
            raise ModelError("a parallel branch needs at least one beam", field="branches")
        if pending:                               # trailing zero-length elements
            for z in pending:
                cur = mul(z, cur)
        groups.append(cur)
        D = stiffness_from_transfer(groups[0])
        for T in groups[1:]:
            D = _series(D, stiffness_from_transfer(T))
        return D

    def sweep(self, state, lap):
        from flexdyn.tmm.small import det2

        Ds = [self._branch_D(b, lap) for b in self.branches]
        D = sum(Ds)
        if state.count is not None:
            state.member(D, self.clamped_count(np.sqrt(-lap.s2)))
            return
        pole = None
        if not lap.real:
            # each branch's clamped-clamped modes are eigenvalues of the element with its
            # ends fixed: remove each branch's poles, 1 / det T_uf,b = det D_ab,b
            pole = np.prod([det2(Db[:, :2, 2:]) for Db in Ds], axis=0)
        state.member(D, None, pole_det=pole)

    def dynamic_stiffness(self, lap, *, count=False):
        D = sum(self._branch_D(b, lap) for b in self.branches)
        if count:
            return D, self.clamped_count(np.sqrt(-lap.s2))
        return D

    def clamped_count(self, omega):
        from flexdyn.model.chain import Chain
        from flexdyn.tmm.chainsweep import count_below

        omega = np.asarray(omega, dtype=float)
        return sum(count_below(Chain(list(b), left="clamped", right="clamped"), omega)
                   for b in self.branches)

    def transfer(self, lap):
        D = self.dynamic_stiffness(lap)
        # invert p = D u:  [-f_a; f_b] = D [u_a; u_b] -> z_b = T z_a (state [w, psi, M, V])
        Daa, Dab, Dba, Dbb = D[:, :2, :2], D[:, :2, 2:], D[:, 2:, :2], D[:, 2:, 2:]
        iDab = np.linalg.inv(Dab)
        Tuu = -iDab @ Daa
        Tuf = -iDab
        Tfu = Dba + Dbb @ Tuu
        Tff = Dbb @ Tuf
        n = D.shape[0]
        T = np.zeros((n, 4, 4), dtype=D.dtype)
        T[:, 0:2, 0:2] = Tuu
        T[:, 0:2, [3, 2]] = Tuf
        T[:, [3, 2], 0:2] = Tfu
        for i, r in enumerate((3, 2)):
            T[:, r, [3, 2]] = Tff[:, i]
        return T

    def mirrored(self):
        return Parallel(branches=tuple(tuple(el.mirrored() for el in reversed(b))
                                       for b in self.branches))

    def refine(self, pieces):
        return (self,)

    def split(self, fraction):
        raise NotImplementedError("a parallel element is not split")

    def pieces_for(self, omega):
        return 1

    def parameters(self):
        return {"branches": [[el.type_name for el in b] for b in self.branches]}


def _series(Da, Db):
    """Two-ports ``[a, m]`` and ``[m, b]`` joined at ``m`` (middle node condensed)."""
    from flexdyn.tmm.small import inv2

    P = Da[:, 2:, 2:] + Db[:, :2, :2]
    Pi = inv2(P)
    X, Y = mul(Da[:, :2, 2:], Pi), mul(Db[:, 2:, :2], Pi)
    out = np.empty_like(Da)
    out[:, :2, :2] = Da[:, :2, :2] - mul(X, Da[:, 2:, :2])
    out[:, :2, 2:] = -mul(X, Db[:, :2, 2:])
    out[:, 2:, :2] = -mul(Y, Da[:, 2:, :2])
    out[:, 2:, 2:] = Db[:, 2:, 2:] - mul(Y, Db[:, :2, 2:])
    return out
