r"""Node-member graphs: branched and closed-loop structures on the chain kernels.

A :class:`GraphProgram` is what a structure model compiles to: its nodes (each with
``d`` displacements in *global* components, see :mod:`flexdyn.tmm.kinds`), the point
operations at every node (masses, inertias, springs to ground, in global components),
the support rows of every node, and its links -- each a member :class:`Program` (any
chain of operations) from node ``a`` to node ``b`` with the constant rotations ``Ra``,
``Rb`` from global components to the member's local ones at its two ends.

Frontal elimination (the same :class:`~flexdyn.tmm.sweep.SweepState` and primitives
as a chain). The state's coordinates hold the displacements of every *active* node.
Links are swept one after the other from a node already present (mirrored when only
their end node is): the start node's coordinates are *kept* (never eliminated by the
link), the link's interior is eliminated as it goes exactly as in a chain sweep, and
at its end either

* a new node's coordinates are the link's end coordinates (its supports constrain
  them, its point operations are added), or
* a node already present -- a closed loop -- is joined: the link's end displacements
  are tied to the node's (constraints that substitute the link's new coordinates,
  as for the branches of a parallel element).

A node whose links have all been swept is eliminated (its pivot block counted, with
its rounding-error bound). Every pivot of the global dynamic stiffness matrix is
thereby eliminated once, so by Sylvester's law of inertia

    J(omega) = sum_links J0 + (negative pivots) + (internal modes of joints),

the Wittrick-Williams count on the assembled exact dynamic stiffness, certified as in
a chain (:mod:`flexdyn.tmm.sweep`). A chain written as a path graph is swept exactly
like the chain from its left end.

For a frequency band the links take their computational form
(:func:`flexdyn.tmm.program.computational`: short members grouped; at re-evaluation
level 2 every long member in pieces below its first clamped-clamped frequency).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from flexdyn.errors import ModelError
from flexdyn.tmm.kinds import Kind
from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.program import SPLITS, Program, _bands, _by_band, _edge, computational
from flexdyn.tmm.sweep import SweepState

__all__ = ["Link", "GraphProgram"]


@dataclass(frozen=True, eq=False)
class Link:
    """A member between two nodes.

    Attributes
    ----------
    a, b : int
        Start and end node.
    prog : Program
        The member's operations from ``a`` to ``b`` in its local axes.
    Ra, Rb : ndarray (d, d)
        ``u_local = Ra u_global`` at ``a`` and ``u_local = Rb u_global`` at ``b`` (the
        local axes at the member's end, after its own turns).
    """

    a: int
    b: int
    prog: Program
    Ra: np.ndarray
    Rb: np.ndarray


@dataclass(frozen=True)
class _Step:
    link: int
    reverse: bool
    start: int
    end: int
    new: bool           # the end node appears here
    finished: tuple     # nodes all of whose links have been swept after this step


def _pad(G, nq):
    if G.shape[1] == nq:
        return G
    out = np.zeros((G.shape[0], nq))
    out[:, :G.shape[1]] = G
    return out


@dataclass(frozen=True, eq=False)
class GraphProgram:
    """Links, node point operations and node supports of a structure.

    Attributes
    ----------
    kind : Kind
    n_nodes : int
    links : tuple of Link
    points : tuple of tuple of Op
        Point operations at each node (global components).
    supports : tuple of ndarray
        Constraint rows ``(k, d)`` (``c . u = 0``) at each node.
    labels : tuple of str
        Node names (for messages).
    root : int
        The node the sweep starts from.
    """

    kind: Kind
    n_nodes: int
    links: tuple
    points: tuple
    supports: tuple
    labels: tuple
    root: int = 0
    #: the root is an interior point of a member and is eliminated last (the meeting node)
    meet: bool = False

    # ------------------------------------------------------------ chain protocol
    @cached_property
    def ops(self) -> tuple:
        """Every operation of the structure (links, then node points)."""
        return tuple(op for ln in self.links for op in ln.prog.ops) + \
            tuple(op for pts in self.points for op in pts)

    @cached_property
    def damped(self) -> bool:
        return any(op.damped for op in self.ops)

    def frequency_scale(self) -> float:
        """A characteristic angular frequency (rad/s) used to scale searches."""
        return float(min(ln.prog.frequency_scale() for ln in self.links))

    @cached_property
    def plan(self) -> tuple:
        """The order of the sweep: links from nodes already present."""
        n = self.n_nodes
        present = {self.root}
        done = [False] * len(self.links)
        incident = [0] * n
        for ln in self.links:
            incident[ln.a] += 1
            incident[ln.b] += 1
        swept = [0] * n
        steps = []
        fin = {i for i in present if incident[i] == 0}
        last = self.root if self.meet else None
        while not all(done):
            for j, ln in enumerate(self.links):
                if done[j] or not (ln.a in present or ln.b in present):
                    continue
                rev = ln.a not in present
                s, e = (ln.b, ln.a) if rev else (ln.a, ln.b)
                new = e not in present
                present.add(e)
                done[j] = True
                swept[ln.a] += 1
                swept[ln.b] += 1
                now = tuple(i for i in (s, e) if swept[i] == incident[i] and i not in fin
                            and i != last)
                fin.update(now)
                steps.append(_Step(j, rev, s, e, new, now))
                break
            else:
                missing = next(self.labels[i] for i in range(n) if i not in present)
                raise ModelError(f"node {missing!r} is not connected to node "
                                 f"{self.labels[self.root]!r} by members", item="nodes")
        if len(present) < n:
            missing = next(self.labels[i] for i in range(n) if i not in present)
            raise ModelError(f"node {missing!r} is not connected to node "
                             f"{self.labels[self.root]!r} by members", item="nodes")
        return tuple(steps)

    def meeting(self, level=0) -> "GraphProgram":
        """The structure with its longest member split at the golden section (``level``
        0) or rooted at its node with the most members (``level`` 1): the split point or
        that node becomes the root, eliminated last, so the last pivot is not a free end's condensed stiffness
        (whose poles crowd the high frequencies) -- as the chain sweeps meet inside their
        longest member (:func:`flexdyn.tmm.program.meeting_split`)."""
        key = min(level, 1)
        cache = self.__dict__.setdefault("_meetings", {})
        if key in cache:
            return cache[key]
        if key == 1:
            # the node with the most members: a mode vanishing on the whole member of the
            # golden split (two symmetric branches moving against each other while a
            # third rests) makes the pivots before the last one nearly singular there
            degree = [0] * self.n_nodes
            for ln in self.links:
                degree[ln.a] += 1
                degree[ln.b] += 1
            best = int(np.argmax(degree))
            if degree[best] > 1:
                out = GraphProgram(kind=self.kind, n_nodes=self.n_nodes, links=self.links,
                                   points=self.points, supports=self.supports,
                                   labels=self.labels, root=best, meet=True)
                cache[key] = out
                return out
            key = 0
            if key in cache:
                cache[1] = cache[0]
                return cache[0]
        best, where = -1.0, None
        for j, ln in enumerate(self.links):
            for i, op in enumerate(ln.prog.ops):
                if op.is_member and getattr(op, "splittable", False) and op.length > best:
                    best, where = op.length, (j, i)
        if where is None:
            cache[key] = self
            return self
        j, i = where
        ln = self.links[j]
        K = self.kind
        first, second = ln.prog.ops[i].split(SPLITS[key])
        n = self.n_nodes
        eye = np.eye(K.d)
        p1 = Program(K, "free", "free", ln.prog.ops[:i] + (first,), ())
        p2 = Program(K, "free", "free", (second,) + ln.prog.ops[i + 1:], ())
        links = list(self.links)
        links[j:j + 1] = [Link(a=ln.a, b=n, prog=p1, Ra=ln.Ra, Rb=eye),
                          Link(a=n, b=ln.b, prog=p2, Ra=eye, Rb=ln.Rb)]
        out = GraphProgram(kind=K, n_nodes=n + 1, links=tuple(links),
                           points=self.points + ((),), supports=self.supports + (np.zeros((0, K.d)),),
                           labels=self.labels + ("(meeting point)",), root=n, meet=True)
        cache[key] = out
        cache.setdefault(min(level, 1), out)
        return out

    def _link_ops(self, j, reverse, s2max, level):
        ln = self.links[j]
        prog = ln.prog
        if s2max is not None and s2max > 0:
            prog = computational(prog, s2max, level)[0]
        K = self.kind
        if not reverse:
            return ln.Ra, prog.ops, ln.Rb.T
        ops = prog.mirrored().ops
        return K.Q @ ln.Rb, ops, ln.Ra.T @ K.Q

    # ------------------------------------------------------------------ the sweep
    def sweep(self, lap, *, count=False, bound=False, s2max=None, level=0, poles=None,
              loads=None, nrhs=0, record=False):
        """The frontal elimination of the whole structure (see module docstring).

        ``loads``: ``{node: (n, d, nrhs) forces in global components}``. With ``record``
        the state keeps its eliminations; nodes are marked as ``("node", i)`` and link
        stations as ``("link", j, k)`` (``k``: node of the link's program, local axes).
        Returns the final state (every coordinate eliminated).
        """
        K = self.kind
        st = SweepState(lap, None, count=count, kind=K, bound=bound, nrhs=nrhs,
                        record=record, poles=poles)
        maps = {}
        blocks = {}
        unfinished = set(range(self.n_nodes))
        self._open(st, self.root, lap, maps, blocks, loads, start=0)
        for step in self.plan:
            R0, ops, R1 = self._link_ops(step.link, step.reverse, s2max, level)
            nq0 = st.nq
            st.G = _pad(maps[step.start], nq0)
            st.nk = nq0
            st.map(R0)
            prog = self.links[step.link].prog
            nops = len(ops)
            for k, op in enumerate(ops):
                op.apply(st, lap)
                if record and s2max is None:
                    st.mark(("link", step.link, nops - 1 - k if step.reverse else k + 1))
            st.map(R1)
            if step.new:
                self._open(st, step.end, lap, maps, blocks, loads, start=nq0)
            else:
                self._close(st, step, maps, nq0)
            unfinished.difference_update(step.finished)
            self._eliminate_ready(st, maps, blocks, unfinished)
            del prog
        if st.nq:
            st.nk = 0
            st._eliminate_trailing(0)
        return st

    def _open(self, st, node, lap, maps, blocks, loads, *, start):
        """A node appears: its supports, point operations and loads; its coordinates
        are kept from now on."""
        for c in self.supports[node]:
            try:
                st.constrain(c)
            except ModelError:
                raise ModelError(f"the support of node {self.labels[node]!r} constrains "
                                 "displacements carried rigidly from another node (put "
                                 "a flexible element before it)", item="supports") from None
        for op in self.points[node]:
            op.apply(st, lap)
        if loads and node in loads:
            st.add_load(loads[node])
        st.mark(("node", node))
        maps[node] = st.G.copy()
        own = np.flatnonzero(np.any(st.G[:, start:] != 0.0, axis=0)) + start
        blocks[node] = [int(c) for c in own]
        st.nk = st.nq

    def _close(self, st, step, maps, nq0):
        """A link ends at a node already present: tie its end to the node."""
        nq = st.nq
        Gb = _pad(maps[step.end], nq)
        rows = st.G - Gb
        st.nk = nq0
        st.G = Gb
        scale = max(1.0, float(np.abs(Gb).max(initial=0.0)))
        while rows.shape[0]:
            r0, rows = rows[0], rows[1:]
            if np.linalg.norm(r0) <= 1e-12 * scale:
                continue
            if np.linalg.norm(r0[st.nk:]) <= 1e-12:
                ln = self.links[step.link]
                raise ModelError(f"the member from {self.labels[ln.a]!r} to "
                                 f"{self.labels[ln.b]!r} closes a loop without a flexible "
                                 "element of its own", item="members")
            T = st.constrain_q(r0)
            if T is not None and rows.shape[0]:
                rows = rows @ T
        st._reduce()
        st.nk = st.nq

    def _eliminate_ready(self, st, maps, blocks, unfinished):
        """Eliminate the coordinates of finished nodes no unfinished node refers to."""
        while True:
            nq = st.nq
            live = [_pad(maps[i], nq) for i in unfinished if i in maps]
            used = np.zeros(nq, dtype=bool)
            for G in live:
                used |= np.any(G != 0.0, axis=0)
            ready = [i for i, cols in blocks.items() if i not in unfinished and cols
                     and not used[cols].any()]
            if not ready:
                return
            node = ready[0]
            cols = blocks.pop(node)
            rest = [c for c in range(nq) if c not in cols]
            order = rest + cols
            T = np.eye(nq)[:, order]
            st.G = np.zeros((st.d, nq))
            st._congruence(T)
            newpos = {old: new for new, old in enumerate(order)}
            for i in list(maps):
                maps[i] = _pad(maps[i], nq) @ T
            for i in blocks:
                blocks[i] = [newpos[c] for c in blocks[i]]
            keep = len(rest)
            st.nk = keep
            st._eliminate_trailing(keep)
            st.nk = keep
            for i in list(maps):
                maps[i] = maps[i][:, :keep]
            if node in maps and node not in unfinished:
                del maps[node]

    # --------------------------------------------------------------- counts
    def count_below(self, omega, *, certify=False, ratio=False, reevaluate=True):
        """Wittrick-Williams count below each ``omega`` (see
        :func:`flexdyn.tmm.program.count_below` for ``certify``, ``ratio``,
        ``reevaluate``; re-evaluation uses level 2, members in pieces)."""
        omega = np.asarray(omega, dtype=float)
        out = np.zeros(omega.shape, dtype=np.int64)
        ok = np.ones(omega.shape, dtype=bool)
        rat = np.zeros(omega.shape)
        lap = Laplace.from_omega(omega)

        def run(sub, s2max, idx, level=0):
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                st = self.meeting(level).sweep(sub, count=True, bound=certify, s2max=s2max,
                                               level=level)
            good = np.isfinite(st.logdet)
            out[idx] = st.count
            ok[idx] = st.certain & good
            rat[idx] = np.where(good, st.ratio, np.inf)
            return good

        def band(sub, s2max, idx):
            good = run(sub, s2max, idx)
            if certify:
                # the other meeting node is part of even the cheap screen: a symmetric
                # structure's modes make one or the other uncertain near every root
                for level in ((1, 2) if reevaluate else (1,)):
                    redo = np.flatnonzero(~ok[idx])
                    if not redo.size:
                        break
                    old = (out[idx[redo]].copy(), rat[idx[redo]].copy())
                    run(sub.take(redo), s2max, idx[redo], level=level)
                    worse = ~ok[idx[redo]] & (rat[idx[redo]] > old[1])
                    out[idx[redo][worse]] = old[0][worse]
                    rat[idx[redo][worse]] = old[1][worse]
                return
            bad = ~good
            nudge = 1.0
            while np.any(bad) and nudge < 1e6:
                nudge *= 4.0
                j = np.flatnonzero(bad)
                w = sub.s[j].imag * (1.0 + nudge * np.finfo(float).eps)
                with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                    st = self.meeting().sweep(Laplace.from_omega(w), count=True,
                                              s2max=s2max)
                out[idx[j]] = st.count
                bad[j] = ~np.isfinite(st.logdet)

        _by_band(self, lap, band)
        if certify:
            return (out, ok, rat) if ratio else (out, ok)
        return out

    def entire_characteristic(self, lap, *, s2max=None, level=0):
        """``(phase, log|F|)``: ``F = det K / prod_links det D_ab * prod_joints D_Z`` (as
        :func:`flexdyn.tmm.program.entire_characteristic`), entire, zeros = eigenvalues."""
        ph = np.ones(lap.n, dtype=lap.dtype)
        la = np.zeros(lap.n)

        def band(sub, edge, idx):
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                st = self.meeting(level).sweep(sub, s2max=edge, level=level, poles=True)
                logabs = st.logdet - st.pole_logdet
                phase = st.phase * np.conj(st.pole_phase)
                for op in self.ops:
                    v = op.pole_factor(sub)
                    if v is not None:
                        v = v.real if sub.real else v
                        a = np.abs(v)
                        logabs = logabs + np.log(a)
                        phase = phase * np.where(a > 0, v / np.where(a > 0, a, 1.0), 0.0)
            ph[idx] = phase
            la[idx] = logabs

        if s2max is not None:
            band(lap, _edge(int(_bands(np.array([float(s2max)]))[0])), np.arange(lap.n))
        else:
            _by_band(self, lap, band)
        return ph, la

    def real_characteristic(self, omega):
        """``(sign, log|F|)`` of the entire characteristic function at real ``omega``."""
        omega = np.asarray(omega, dtype=float)
        ph, la = self.entire_characteristic(Laplace.from_omega(omega))
        return np.real(ph), la

    # ------------------------------------------------------------ rigid-body modes
    def rigid_body_modes(self) -> int:
        """Zero-energy motions from kinematics (as :func:`flexdyn.tmm.program.rigid_modes_of`):
        every node's displacements linear in the parameters, links carrying them
        through their operations, loops and supports constraining them."""
        K = self.kind
        d = K.d
        rows = []
        npar = [d]

        def fix(R):
            for r in np.atleast_2d(np.asarray(R, dtype=float)):
                rows.append(r)

        def new_parameter(X, dof):
            Xn = np.zeros((X.shape[0], X.shape[1] + 1))
            Xn[:, :-1] = X
            if dof is not None:
                Xn[dof] = 0.0
                Xn[dof, -1] = 1.0
            npar[0] = max(npar[0], Xn.shape[1])
            return Xn

        X = {self.root: np.eye(d)}
        for c in self.supports[self.root]:
            fix(c @ X[self.root])
        for op in self.points[self.root]:
            X[self.root] = op.kinematics(K, X[self.root], new_parameter, fix)
        for step in self.plan:
            R0, ops, R1 = self._link_ops(step.link, step.reverse, None, 0)
            Y = R0 @ X[step.start]
            for op in ops:
                Y = op.kinematics(K, Y, new_parameter, fix)
            Y = R1 @ Y
            if step.new:
                for c in self.supports[step.end]:
                    fix(c @ Y)
                for op in self.points[step.end]:
                    Y = op.kinematics(K, Y, new_parameter, fix)
                X[step.end] = Y
            else:
                Z = X[step.end]
                n = max(Y.shape[1], Z.shape[1])
                fix(_pad(Y, n) - _pad(Z, n))
        n = npar[0]
        if not rows:
            return n
        M = np.zeros((len(rows), n))
        for k, r in enumerate(rows):
            M[k, :r.size] = r
        L = sum(op.length for ln in self.links for op in ln.prog.ops)
        M[:, list(K.translations)] *= (L or 1.0)
        nrm = np.max(np.abs(M), axis=1)
        # a loop carries a rigid motion back onto itself: its rows are rounding noise
        live = nrm > 1e-12 * max(1.0, float(nrm.max(initial=0.0)))
        M = M[live] / nrm[live, None]
        if M.size == 0:
            return n
        sv = np.linalg.svd(M, compute_uv=False)
        return n - int(np.sum(sv > 1e-10 * max(1.0, sv[0])))

    # ------------------------------------------------------------------ solves
    def solve(self, lap, *, loads, nrhs):
        """Displacements of every node and link station under node loads.

        Returns ``{("node", i): u (n, d, nrhs) global, ("link", j, k): u local}``.
        """
        with np.errstate(all="ignore"):
            st = self.sweep(lap, loads=loads, nrhs=nrhs, record=True)
            q = np.zeros((lap.n, 0, nrhs), dtype=st.K.dtype if st.r is None else
                         np.result_type(st.K, st.r))
            return st.back_substitute(q)

    def max_phase(self, lap):
        """``(phase, link, op)``: the largest wave phase of any member at ``lap``."""
        worst, where = 0.0, (None, None)
        for j, ln in enumerate(self.links):
            for i, op in enumerate(ln.prog.ops):
                if op.is_member and hasattr(op, "phase"):
                    with np.errstate(all="ignore"):
                        ph = op.phase(lap)
                    ph = math.inf if np.isnan(ph) else float(ph)
                    if ph > worst:
                        worst, where = ph, (j, i)
        return worst, where
