r"""Transfer matrices of the groups of short members of a program, many groups at once.

A :class:`flexdyn.tmm.program.Group` enters the sweep by the product of its members' exact
transfer matrices (:func:`flexdyn.tmm.uniform.short_transfer`, one series piece each). The
members of *all* groups of a sweep with the same field layout are evaluated in one batch
(axes: members x frequencies, ``(M, n, 2e, 2e)``) and each group's product is formed by a
pairwise (tree) reduction done for every group at once (:func:`segmented_product`, the
same pairing as :func:`flexdyn.tmm.uniform.chain_product`). A sweep then consumes the
products in order; they are computed in windows of consecutive groups so that a large
batch of frequencies (a frequency response) never holds more than :data:`BUDGET`
member matrices at a time.
"""

from __future__ import annotations

import numpy as np

from flexdyn.tmm.bounds import bmul
from flexdyn.tmm.small import mul

__all__ = ["member_parameters", "stacked_transfer", "segmented_product", "GroupTransfers",
           "BUDGET"]

#: largest number of member matrices (members x frequencies) evaluated in one batch
BUDGET = 400_000


def member_parameters(group):
    """The members' lengths and field parameters as ``(m, 1)`` arrays (cached on the group):
    ``(L, fields, key)`` with ``fields[j] = (kind, arrays)`` and ``key`` what groups must
    share to be evaluated together (layout, damping terms present)."""
    cached = group.__dict__.get("_member_parameters")
    if cached is not None:
        return cached
    from flexdyn.tmm.fields import BendingField

    members = group.members
    first = members[0]
    col = (lambda vals: np.array(vals, dtype=float)[:, None])  # noqa: E731
    L = col([m.length for m in members])
    fields, key = [], [tuple(first.elastic), bool(group.damped)]
    for j, placed in enumerate(first.fields):
        fs = [m.fields[j].field for m in members]
        eta, c = col([f.eta for f in fs]), col([f.c for f in fs])
        has_eta, has_c = bool(np.any(eta)), bool(any(f.c for f in fs))
        if isinstance(placed.field, BendingField):
            arrays = dict(EI=col([f.EI for f in fs]), eta=eta, kGA=col([f.kGA for f in fs]),
                          rho=col([f.rhoA for f in fs]), c=c, rhoI=col([f.rhoI for f in fs]))
            kind = "bend"
        else:
            arrays = dict(EA=col([f.EA for f in fs]), eta=eta, rho=col([f.rho for f in fs]),
                          c=c)
            kind = "rod"
        fields.append((kind, arrays, has_eta, has_c))
        key.append((kind, tuple(placed.dofs), float(placed.sign), has_eta, has_c))
    out = (L, fields, tuple(key))
    group.__dict__["_member_parameters"] = out     # frozen dataclass: no __setattr__
    return out


def stacked_transfer(groups, lap, *, bound=False):
    """Transfer matrices over the elastic DOFs (``[u; f]``) of every member of ``groups``
    (which share :func:`member_parameters`' key), stacked: ``(M, n, 2e, 2e)`` (and the
    bounds)."""
    from flexdyn.tmm.rod import rod_transfer
    from flexdyn.tmm.uniform import short_transfer

    params = [member_parameters(g) for g in groups]
    first = groups[0].members[0]
    el = first.elastic
    pos = {i: k for k, i in enumerate(el)}
    e = len(el)
    L = np.concatenate([p[0] for p in params]) if len(params) > 1 else params[0][0]
    m = L.shape[0]
    n = lap.n
    dt = lap.dtype if not groups[0].damped else complex
    T = np.zeros((m, n, 2 * e, 2 * e), dtype=dt)
    E = np.zeros((m, n, 2 * e, 2 * e)) if bound else None
    s, s2 = lap.s[None, :], lap.s2[None, :]
    for j, placed in enumerate(first.fields):
        kind, _, has_eta, has_c = params[0][1][j]

        def arr(name):
            vals = [p[1][j][1][name] for p in params]
            return np.concatenate(vals) if len(vals) > 1 else vals[0]

        fac = 1.0 + arr("eta") * s if has_eta else 1.0
        mass = arr("rho") * s2
        if has_c:
            mass = mass + arr("c") * s
        if kind == "bend":
            kGA = arr("kGA")
            if has_eta:
                kGA = np.where(np.isfinite(kGA), kGA * fac, np.inf)
            out = short_transfer(EI=arr("EI") * fac, kGA=kGA, mass_term=mass,
                                 rhoI_s2=arr("rhoI") * s2, length=L, bound=bound)
        else:
            out = rod_transfer(EA=arr("EA") * fac, mass_term=mass, length=L, bound=bound)
        Tb, Eb = out if bound else (out, None)
        idx = [pos[i] for i in placed.dofs] + [e + pos[i] for i in placed.dofs]
        S = placed.signs()
        r, c = np.ix_(idx, idx)
        T[:, :, r, c] = Tb * S[:, None] * S[None, :]
        if bound:
            E[:, :, r, c] = Eb
    return (T, E) if bound else T


def segmented_product(T, E, lengths):
    """Products ``T[k+m-1] @ ... @ T[k]`` of consecutive segments of the stack ``T``
    (``(M, n, k, k)``; segment lengths ``lengths``), by a pairwise tree within every
    segment (all segments at once): ``(G, n, k, k)`` (and the bounds, ``E`` not ``None``)."""
    lengths = np.asarray(lengths, dtype=np.int64)
    sid = np.repeat(np.arange(lengths.size), lengths)
    start = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    pos = np.arange(sid.size) - start[sid]
    seglen = lengths.copy()
    while np.any(seglen > 1):
        ev = np.flatnonzero(pos % 2 == 0)
        paired = pos[ev] + 1 < seglen[sid[ev]]
        lo = ev[paired]
        newT = T[ev]
        if E is None:
            newT[paired] = mul(T[lo + 1], T[lo])
        else:
            newE = E[ev]
            newT[paired], newE[paired] = bmul(T[lo + 1], E[lo + 1], T[lo], E[lo])
            E = newE
        T = newT
        sid, pos = sid[ev], pos[ev] // 2
        seglen = (seglen + 1) // 2
    return T, E


class GroupTransfers:
    """The group products of one or more sweeps, computed ahead in windows.

    ``programs`` is a list of ``(ops, stop)``: the sweeps (e.g. from both ends of a
    chain) in the order they run; their groups share the windows (one batched evaluation
    serves both sweeps of a short chain). ``get(k, p)`` returns ``(T, E)`` of the group at
    operation ``k`` of sweep ``p`` (``E`` is ``None`` without bounds), or ``None`` when
    that operation is not a group handled here; :meth:`view` gives sweep ``p``'s
    ``get(k)``.
    """

    def __init__(self, programs, lap, *, bound):
        from flexdyn.tmm.program import Group

        self.programs = programs
        self.lap = lap
        self.bound = bool(bound)
        self.groups = [(p, k) for p, (ops, stop) in enumerate(programs)
                       for k in range(len(ops) if stop is None else stop)
                       if isinstance(ops[k], Group) and not ops[k].members[0].rigid]
        self.ready = {}
        self.next = 0          # index into self.groups of the first not computed

    def get(self, k, p=0):
        key = (p, k)
        if key in self.ready:
            return self.ready.pop(key)
        if self.next >= len(self.groups) or self.groups[self.next] != key:
            return None
        self._window()
        return self.ready.pop(key)

    def view(self, p):
        return lambda k: self.get(k, p)

    def _op(self, key):
        return self.programs[key[0]][0][key[1]]

    def _window(self):
        n = max(self.lap.n, 1)
        window, members = [], 0
        while self.next < len(self.groups):
            key = self.groups[self.next]
            mk = len(self._op(key).members)
            if window and (members + mk) * n > BUDGET:
                break
            window.append(key)
            members += mk
            self.next += 1
        by_key = {}
        for key in window:
            by_key.setdefault(member_parameters(self._op(key))[2], []).append(key)
        for keys in by_key.values():
            groups = [self._op(key) for key in keys]
            out = stacked_transfer(groups, self.lap, bound=self.bound)
            T, E = out if self.bound else (out, None)
            P, EP = segmented_product(T, E, [len(g.members) for g in groups])
            for i, key in enumerate(keys):
                self.ready[key] = (P[i], EP[i] if EP is not None else None)
