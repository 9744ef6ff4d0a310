"""Grouping runs of short members into well-conditioned segments.

A chain of many short stiff members is ill-conditioned in stiffness form: the
element stiffness ``EI/h^3`` dwarfs the inertia terms that decide the low
frequencies, and block elimination loses about ``(L/h)^4`` ulps (1e-7 relative
for 200 pieces of a cantilever). Transfer matrices of short members, on the
contrary, are close to the identity and their product is accurate as long as the
segment stays short in wavelengths. So consecutive members are multiplied as
transfer matrices while the segment's phase ``lambda = l (rhoA_max |s|^2 /
EI_min)^(1/4)`` stays below one, and only then converted to a dynamic stiffness.

Such a segment has no clamped-clamped natural frequency below ``omega`` (its
Wittrick-Williams ``J0`` is zero): by the Rayleigh quotient its lowest one is
above that of a uniform member with the smallest stiffnesses and largest
inertias of the run, bounded below as in :mod:`flexdyn.tmm.uniform`.
"""

from __future__ import annotations

import math

import numpy as np

from flexdyn.model.elements import Member
from flexdyn.tmm.uniform import batched_transfer, chain_product, stiffness_from_transfer

__all__ = ["Segment", "group_short_members"]


class Segment(Member):
    """Consecutive members combined through their transfer matrices (internal use)."""

    type_name = "segment"
    splittable = True

    def __init__(self, members):
        object.__setattr__(self, "members", tuple(members))
        object.__setattr__(self, "length", float(sum(m.length for m in members)))

    @property
    def damped(self):
        return any(m.damped for m in self.members)

    def transfer(self, lap):
        T = batched_transfer([m.field_terms(lap) for m in self.members],
                             [m.length for m in self.members])
        return chain_product(T)

    def dynamic_stiffness(self, lap, *, count=False):
        D = stiffness_from_transfer(self.transfer(lap))
        if count:
            return D, np.zeros(lap.n, dtype=np.int64)
        return D

    def split(self, fraction):
        """Two segments meeting at ``fraction`` of the length (inside one member)."""
        target = fraction * self.length
        x = 0.0
        for i, m in enumerate(self.members):
            if x + m.length >= target:
                a, b = m.split((target - x) / m.length)
                left = list(self.members[:i]) + [a]
                right = [b] + list(self.members[i + 1:])
                wrap = (lambda ms: ms[0] if len(ms) == 1 else Segment(ms))
                return wrap(left), wrap(right)
            x += m.length
        raise ValueError("fraction outside the segment")  # pragma: no cover

    def mirrored(self):
        return Segment([m.mirrored() for m in reversed(self.members)])

    def parameters(self):
        return {"members": len(self.members), "length": self.length}

    def __repr__(self):
        return f"Segment({len(self.members)} members, length={self.length:g})"


def _fits(members, s2max, count):
    length = sum(m.length for m in members)
    EI = min(m.EI for m in members)
    rhoA = max(m.mass_per_length for m in members)
    lam = length * (rhoA * s2max / EI) ** 0.25
    if lam > 1.0:
        return False
    kGA = min(getattr(m, "kGA", math.inf) for m in members)
    if math.isfinite(kGA) and rhoA * s2max * length**2 / kGA > 1.0:
        return False
    if count:
        rhoI = max(getattr(m, "rotary_inertia_per_length", 0.0) for m in members)
        bound = (math.pi / length) ** 2 * min(
            kGA / (2 * rhoA) if math.isfinite(kGA) else math.inf,
            EI / (2 * rhoA * (length / math.pi) ** 2 + rhoI))
        if s2max >= 0.5 * bound:
            return False
    return True


def group_short_members(elements, s2max, *, count, keep=()):
    """Replace runs of short consecutive members by :class:`Segment` objects.

    Parameters
    ----------
    elements : sequence of Element
    s2max : float
        Largest ``|s|^2`` of the batch.
    count : bool
        Also enforce the ``J0 = 0`` bound.
    keep : iterable of int
        Stations (0..n) that must remain stations.

    Returns
    -------
    new_elements : list
    station_map : ndarray
        Old station -> new station (only meaningful for stations that remain).
    """
    keep = set(int(k) for k in keep)
    out = []
    smap = np.zeros(len(elements) + 1, dtype=int)
    run = []

    def flush():
        if len(run) == 1:
            out.append(run[0])
        elif run:
            out.append(Segment(run))
        run.clear()

    for i, el in enumerate(elements):
        # station i precedes element i (0-based); keep it as a station if required
        if i in keep and run:
            flush()
        uniform = isinstance(el, Member) and not isinstance(el, Segment) and \
            hasattr(el, "field_terms")
        if uniform and _fits(run + [el], s2max, count):
            run.append(el)
            smap[i + 1] = len(out) + 1
            continue
        flush()
        if uniform and _fits([el], s2max, count):
            run.append(el)
            smap[i + 1] = len(out) + 1
            continue
        out.append(el)
        smap[i + 1] = len(out)
    flush()
    return out, smap
