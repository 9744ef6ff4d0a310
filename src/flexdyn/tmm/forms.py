r"""The computational form of a program: groups of short members, pieces, the meeting split.

For a band of frequencies (``|s|^2`` within a factor of four) a program
(:class:`flexdyn.tmm.program.Program`) is re-expressed so that every sweep step is well
conditioned (see :mod:`flexdyn.tmm.program`): runs of short members become one
:class:`Group` (the product of their exact transfer matrices), Timoshenko members are cut
into short pieces, at re-evaluation level 2 long members into pieces below their first
clamped-clamped frequency, and at level 3 the groups start from a shifted boundary. :func:`form_plan` makes the decisions (hashable, so bands with
the same decisions share one program object) and :func:`computational` builds the program;
:func:`meeting_split` and :func:`_split_for` put the meeting node of the two sweeps inside
the longest member.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.ops import Op, Uniform
from flexdyn.tmm.small import mul

__all__ = ["Group", "computational", "form_plan", "meeting_split", "GOLDEN", "SPLITS"]

GOLDEN = 0.3819660112501051


# ---------------------------------------------------------------------------- groups
@dataclass(frozen=True, eq=False, kw_only=True)
class Group(Op):
    """Consecutive short members combined through their exact transfer matrices."""

    members: tuple
    length: float
    is_member = True
    splittable = False

    @cached_property
    def damped(self):
        return any(m.damped for m in self.members)

    @property
    def elastic(self):
        return self.members[0].elastic

    def stiffness(self, lap, *, bound=False):
        out = [m.elastic_transfer(lap, bound=bound) for m in self.members]
        from flexdyn.tmm.uniform import stiffness_from_uf, transfer_product

        if bound:
            T, E = transfer_product([o[0] for o in out], [o[1] for o in out])
            return stiffness_from_uf(T, E)
        return stiffness_from_uf(transfer_product(out))

    def transfer_uf(self, lap, *, bound=False):
        """Transfer matrix of the elastic DOFs (product of the members'), every member
        and field evaluated at once (members stacked on a leading axis)."""
        from flexdyn.tmm.groups import stacked_transfer
        from flexdyn.tmm.uniform import chain_product

        out = stacked_transfer([self], lap, bound=bound)
        return chain_product(*out) if bound else chain_product(out)

    def apply(self, state, lap, transfer=None):
        """Add the group to the sweep; ``transfer``: its ``(T, E)`` when computed ahead
        (:class:`flexdyn.tmm.groups.GroupTransfers`)."""
        bound = state.bounded
        first = self.members[0]
        # the first group from a pinned or sliding end enters by its transfer matrix too
        # (see SweepState.member_transfer_start)
        start = not first.rigid and state.at_boundary_start()
        if start or (not first.rigid and state.try_full()):
            from flexdyn.tmm.uniform import daa_from_uf

            if transfer is None:
                out = self.transfer_uf(lap, bound=bound)
                T, ET = out if bound else (out, None)
            else:
                T, ET = transfer
            Daa, EDaa = daa_from_uf(T, ET)
            if start:
                J0 = np.zeros(lap.n, dtype=np.int64) if state.count is not None else None
                state.member_transfer_start(T, Daa, ET=ET, EDaa=EDaa, J0=J0)
            else:
                state.member_transfer(T, Daa, ET=ET, EDaa=EDaa)
            return
        if transfer is not None:
            from flexdyn.tmm.uniform import stiffness_from_uf

            out = stiffness_from_uf(*transfer) if bound else stiffness_from_uf(transfer[0])
        else:
            out = self.stiffness(lap, bound=bound)
        D, E = out if bound else (out, None)
        J0 = np.zeros(lap.n, dtype=np.int64) if state.count is not None else None
        if first.rigid:
            P = sum(m.rigid_point(lap) for m in self.members)
            state.member_partial(D, first.elastic, J0, P, E=E)
        else:
            state.member(D, J0, E=E)

    def transfer(self, lap, kind):
        T = self.members[0].transfer(lap, kind)
        for m in self.members[1:]:
            T = mul(m.transfer(lap, kind), T)
        return T

    def mirrored(self, kind):
        return Group(members=tuple(m.mirrored(kind) for m in reversed(self.members)),
                     length=self.length)


def _structure(m):
    return tuple((p.dofs, p.sign, type(p.field)) for p in m.fields), m.rigid


class _Info:
    """What the form's decisions read of a member, as numbers: its structure, its fields'
    types and :meth:`~flexdyn.tmm.fields.BendingField.constants`, and whether it is
    damped (then its phase is asked of the member)."""

    __slots__ = ("structure", "types", "consts", "damped")

    def __init__(self, op):
        self.structure = _structure(op)
        self.types = tuple(type(p.field) for p in op.fields)
        self.consts = tuple(p.field.constants() for p in op.fields)
        self.damped = op.damped

    def phase(self, op, lap, s2):
        """``op.phase(lap)`` (``op`` this member or one of its pieces; ``s2`` the batch's
        ``max |s|^2``)."""
        if self.damped:
            return op.phase(lap)
        return max(t.phase_of(c, op.length, s2) for t, c in zip(self.types, self.consts))


@lru_cache(maxsize=64)
def _infos(prog):
    return tuple(_Info(op) if isinstance(op, Uniform) else None for op in prog.ops)


class _Run:
    """A run of members being grouped, with its fields' worst constants and its length
    kept up to date, so that adding a member is checked in constant time (the same test
    as the fields' ``group_bound`` on the whole run)."""

    def __init__(self):
        self.members, self.worst, self.length = [], None, 0.0

    def clear(self):
        self.__init__()

    def __bool__(self):
        return bool(self.members)

    def _with(self, info, length):
        if not self.members:
            return info.consts, length
        return (tuple(t.worst_of(w, c) for t, w, c in zip(info.types, self.worst, info.consts)),
                self.length + length)

    def accepts(self, m, info, s2max):
        if self.members and self._structure != info.structure:
            return False
        worst, length = self._next = self._with(info, m.length)
        self._for = m
        return all(t.run_ok(w, length, s2max) for t, w in zip(info.types, worst))

    def append(self, m, info):
        self.worst, self.length = self._next if getattr(self, "_for", None) is m else \
            self._with(info, m.length)
        if not self.members:
            self._structure = info.structure
        self.members.append(m)


def _lap_for(s2max):
    return Laplace.from_omega(np.array([math.sqrt(s2max)]))


def _is_short(op, info, lap, s2):
    return info is not None and op.splittable is not False and info.phase(op, lap, s2) <= 1.0


@lru_cache(maxsize=512)
def computational(prog, s2max, level, keep=()):
    """The program re-expressed for ``|s|^2 <= s2max`` (see module docstring).

    Returns ``(program, node_map)``; ``node_map[i]`` is the new node of old node ``i``
    for nodes in ``keep`` (and the stations), ``-1`` for nodes swallowed by a group.
    Bands with the same decisions (:func:`form_plan`) get the same program object.
    """
    entries, nmap = form_plan(prog, s2max, level, keep)
    return _build(prog, entries, nmap)


@lru_cache(maxsize=512)
def form_plan(prog, s2max, level, keep=()):
    """The decisions of :func:`computational`, hashable: ``(entries, node_map)`` with
    entries ``("G", atoms)`` (a group), ``("O", atom)`` (an operation) and ``("C", atom,
    pieces)`` (a member cut into equal pieces); an atom ``(i, p)`` is operation ``i``, or
    for ``p > 1`` one of its ``p`` equal (Timoshenko) pieces."""
    lap = _lap_for(s2max) if s2max > 0 else None
    s2 = abs(complex(lap.s2[0])) if lap is not None else 0.0     # (as the fields' phase)
    infos = _infos(prog)
    keep = set(keep)
    entries, nmap = [], np.full(prog.n_ops + 1, -1, dtype=int)
    nmap[0] = 0
    run, atoms = _Run(), []
    # level 3: the first group of every run of short members is closed early (as if the
    # band were four times higher), which shifts every later group boundary of the run
    first = [True]

    def flush():
        if run:
            entries.append(("G", tuple(atoms)))
        run.clear()
        atoms.clear()

    for i, op in enumerate(prog.ops):
        if i in keep:
            flush()
            first[0] = True
        parts, p, info = [op], 1, infos[i]
        if lap is not None and info is not None and op.splittable and \
                _has_timoshenko(op) and info.phase(op, lap, s2) > 1.0:
            # Timoshenko members are cut into short pieces (no local doubling: the sweep's
            # Riccati steps keep the rounding of many pieces small, and J0 = 0 per piece)
            p = _short_pieces(op, lap)
            parts = [op.with_length(op.length / p)] * p
        short = lap is not None and _is_short(parts[0], info, lap, s2)  # the pieces are equal
        for part in parts:
            if short:
                lim = 4.0 * s2max if level >= 3 and first[0] else s2max
                if run and run.accepts(part, info, lim):
                    run.append(part, info)
                    atoms.append((i, p))
                    continue
                if run:
                    first[0] = False
                flush()
                if run.accepts(part, info, s2max):
                    run.append(part, info)
                    atoms.append((i, p))
                    continue
            flush()
            first[0] = True
            if level >= 2 and lap is not None and isinstance(part, Uniform) and part.splittable:
                entries.append(("C", (i, p), _pieces_below_poles(part, lap)))
            else:
                entries.append(("O", (i, p)))
        nmap[i + 1] = len(entries) + (1 if run else 0)
    flush()
    return tuple(entries), tuple(int(k) for k in nmap)


@lru_cache(maxsize=512)
def _build(prog, entries, nmap):
    """The program of a plan (:func:`form_plan`)."""
    pieces = {}

    def atom(a):
        i, p = a
        if p == 1:
            return prog.ops[i]
        if a not in pieces:
            pieces[a] = prog.ops[i].with_length(prog.ops[i].length / p)
        return pieces[a]

    new = []
    for e in entries:
        if e[0] == "G":
            run = [atom(a) for a in e[1]]
            new.append(Group(members=tuple(run), length=float(sum(m.length for m in run))))
        elif e[0] == "O":
            new.append(atom(e[1]))
        else:
            part, k = atom(e[1]), e[2]
            new.extend(part.with_length(part.length / k) for _ in range(k))
    nmap = np.array(nmap)
    nodes = tuple(int(nmap[k]) for k in prog.nodes)
    return prog.with_ops(new, nodes), nmap


def _has_timoshenko(op):
    return any(getattr(p.field, "timoshenko", False) for p in op.fields)


def _short_pieces(op, lap):
    """Pieces of phase at most one and provably without clamped-clamped frequency."""
    h = op.clamped_bound(lap)
    p = max(1, int(math.ceil(op.phase(lap) / 0.99)))
    if math.isfinite(h):
        p = max(p, int(math.ceil(op.length / h)))
    return min(p, 1_000_000)


def _pieces_below_poles(op, lap):
    """Pieces of a member with no clamped-clamped frequency near the batch's |s|."""
    h = op.clamped_bound(lap)
    ph = op.phase(lap)
    p = max(1, int(math.ceil(op.length / h)) if math.isfinite(h) else 1,
            int(math.ceil(ph / 3.0)))
    return min(p, 100000)


#: meeting fractions: the golden section, and for re-evaluation another irrational one
SPLITS = (GOLDEN, 1.0 - 1.0 / math.sqrt(2.0))


def meeting_split(prog, fraction=GOLDEN):
    """The program with its longest member split at ``fraction`` (the golden section by
    default), the new node and the map from old nodes to new ones."""
    best, where = -1.0, None
    for i, op in enumerate(prog.ops):
        if op.is_member and getattr(op, "splittable", False) and op.length > best:
            best, where = op.length, i
    n = prog.n_ops
    nmap = np.arange(n + 1)
    if where is None:
        return prog, max(1, n // 2) if n > 1 else n, nmap
    ops = list(prog.ops)
    ops[where:where + 1] = list(ops[where].split(fraction))
    nmap[where + 1:] += 1
    nodes = tuple(int(nmap[k]) for k in prog.nodes)
    return prog.with_ops(ops, nodes), where + 1, nmap


@lru_cache(maxsize=512)
def _split_for(prog, s2max, level, keep=()):
    """Meeting split, then the computational form for the band (kept: the meeting node).

    Levels: 0 the golden meeting; 1 another meeting fraction (a member piece that happens
    to sit near its clamped-clamped frequency at the golden split is not near it there);
    2 that, and every long member in pieces below their first clamped-clamped frequency;
    3 that, and the groups of short members shifted (the first group of every run closed
    as if the band were four times higher), so that other stations become pivots.
    """
    split, m, smap = _meeting_split(prog, SPLITS[min(level, 1)])
    comp, cmap = computational(split, s2max, level, keep=_kept(m, smap, keep))
    full = np.array([cmap[smap[k]] for k in range(prog.n_ops + 1)])
    return comp, _mirror(comp), int(cmap[m]), full


def _kept(m, smap, keep):
    return tuple(sorted({m} | {int(smap[k]) for k in keep}))


@lru_cache(maxsize=512)
def _meeting_split(prog, fraction):
    return meeting_split(prog, fraction)


@lru_cache(maxsize=512)
def _mirror(comp):
    return comp.mirrored()


def _plan_for(prog, s2max, level):
    """The plan of :func:`_split_for`'s form (for merging bands)."""
    split, m, smap = _meeting_split(prog, SPLITS[min(level, 1)])
    return form_plan(split, s2max, level, _kept(m, smap, ()))
