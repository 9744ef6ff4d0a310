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
from flexdyn.tmm.program import SPLITS, Program, _bands, _edge, computational, entire_value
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
    fresh: bool = False  # the start node appears here (a new front)


def _by_band(lap, fn):
    """Apply ``fn(sub_lap, s2max, index)`` per frequency band (factor four in ``|s|^2``) of
    ``lap``: every link takes its computational form for the band."""
    s2abs = np.abs(lap.s2) if lap.n else np.zeros(0)
    bands = _bands(s2abs)
    for b in sorted(set(bands.tolist())):
        idx = np.flatnonzero(bands == b)
        fn(lap.take(idx), _edge(int(b)), idx)


def _fresh(st):
    """``d`` new coordinates (no stiffness yet) for a node opening a new front."""
    d, nq = st.d, st.nq
    n = st.K.shape[0]
    K = np.zeros((n, nq + d, nq + d), dtype=st.K.dtype)
    K[:, :nq, :nq] = st.K
    if st.err is not None:
        emb = np.eye(nq + d)[:, :nq]
        st.err.step(emb, emb.T, np.zeros((n, nq + d, nq + d)))
    st.K = K
    if st.r is not None:
        r = np.zeros((n, nq + d, st.r.shape[2]), dtype=st.r.dtype)
        r[:, :nq] = st.r
        st.r = r
    G = np.zeros((d, nq + d))
    G[:, nq:] = np.eye(d)
    st.G = G
    if st.ops is not None:
        st.ops.append(("X", nq))


def _pad(G, nq):
    """``G`` over ``nq`` coordinates (zero columns added, or dropped: a link's new
    coordinates substituted away after a map was padded over them)."""
    if G.shape[1] == nq:
        return G
    if G.shape[1] > nq:
        if np.any(G[:, nq:]):
            raise AssertionError("a node map refers to eliminated coordinates")
        return G[:, :nq]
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
        """The order of the sweep: every link from its node farther from the root toward
        the nearer one (leaves first, several fronts at once), so that every front moves
        toward the root as a chain's two sweeps move toward their meeting node."""
        return self._plan(range(len(self.links)))

    @cached_property
    def core_plan(self) -> tuple:
        """:attr:`plan` of the links not in a :attr:`branches` chain."""
        used = {j for links, _ in self.branches for j, _ in links}
        return self._plan([j for j in range(len(self.links)) if j not in used])

    @cached_property
    def branches(self) -> tuple:
        """Chains hanging from the rest: from a node with one member through nodes with
        two (never through the root) to the first other node, as ``((link, reverse),
        ...), (node, ...)``. They are swept as chains are (their own state, the Riccati
        form of short members, nothing kept) and enter the rest as the condensed
        stiffness at their last node."""
        n = self.n_nodes
        inc = [[] for _ in range(n)]
        for j, ln in enumerate(self.links):
            inc[ln.a].append(j)
            inc[ln.b].append(j)
        out = []
        for leaf in range(n):
            if len(inc[leaf]) != 1 or leaf == self.root:
                continue
            links, nodes = [], [leaf]
            cur, prev = leaf, None
            while True:
                j = next(k for k in inc[cur] if k != prev)
                ln = self.links[j]
                nxt = ln.b if ln.a == cur else ln.a
                links.append((j, ln.a != cur))
                nodes.append(nxt)
                if nxt == self.root or len(inc[nxt]) != 2:
                    break
                cur, prev = nxt, j
            if nodes[-1] == leaf or (len(inc[nodes[-1]]) == 1 and nodes[-1] != self.root):
                continue            # a path between two leaves: the root is elsewhere
            if self._condensable(links, nodes):
                out.append((tuple(links), tuple(nodes)))
        return tuple(out)

    def _condensable(self, links, nodes):
        """The chain ends with the full displacement of its last node (no support inside
        it takes a displacement away)."""
        lap = Laplace.from_omega(np.array([1.0]))
        with np.errstate(all="ignore"):
            st = self._sweep_branch(links, nodes, lap, count=False, bound=False, s2max=None,
                                    level=0, poles=None)
        return st.G.shape == (self.kind.d, self.kind.d) and \
            abs(np.linalg.det(st.G)) > 1e-12

    def _sweep_branch(self, links, nodes, lap, *, count, bound, s2max, level, poles):
        st = SweepState(lap, None, count=count, kind=self.kind, bound=bound, poles=poles)
        for c in self.supports[nodes[0]]:
            st.constrain(c)
        for op in self.points[nodes[0]]:
            op.apply(st, lap)
        for k, (j, rev) in enumerate(links):
            R0, ops, R1 = self._link_ops(j, rev, s2max, level)
            st.map(R0)
            for op in ops:
                op.apply(st, lap)
            st.map(R1)
            if k < len(links) - 1:
                for c in self.supports[nodes[k + 1]]:
                    st.constrain(c)
                for op in self.points[nodes[k + 1]]:
                    op.apply(st, lap)
        return st

    def _plan(self, subset) -> tuple:
        n = self.n_nodes
        adj = [[] for _ in range(n)]
        for j, ln in enumerate(self.links):
            adj[ln.a].append(ln.b)
            adj[ln.b].append(ln.a)
        dist = [None] * n
        dist[self.root] = 0
        queue = [self.root]
        for i in queue:
            for k in adj[i]:
                if dist[k] is None:
                    dist[k] = dist[i] + 1
                    queue.append(k)
        if any(x is None for x in dist):
            missing = next(self.labels[i] for i in range(n) if dist[i] is None)
            raise ModelError(f"node {missing!r} is not connected to node "
                             f"{self.labels[self.root]!r} by members", item="nodes")
        order = sorted(subset, key=lambda j: (
            -max(dist[self.links[j].a], dist[self.links[j].b]), j))
        incident = [0] * n
        for j in subset:
            incident[self.links[j].a] += 1
            incident[self.links[j].b] += 1
        swept = [0] * n
        present = set()
        last = self.root if self.meet else None
        steps = []
        for j in order:
            ln = self.links[j]
            rev = dist[ln.b] > dist[ln.a]
            s, e = (ln.b, ln.a) if rev else (ln.a, ln.b)
            fresh = s not in present
            new = e not in present
            present.update((s, e))
            swept[s] += 1
            swept[e] += 1
            now = tuple(i for i in (s, e) if swept[i] == incident[i] and i != last)
            steps.append(_Step(j, rev, s, e, new, now, fresh))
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
            # no branch point: the other meeting fraction, as a chain does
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
        st = SweepState(lap, "clamped", count=count, kind=K, bound=bound, nrhs=nrhs,
                        record=record, poles=poles)
        maps = {}
        blocks = {}
        unfinished = set(range(self.n_nodes))
        plan = self.plan
        attached = {}
        if not record:
            plan = self.core_plan
            for links, nodes in self.branches:
                b = self._sweep_branch(links, nodes, lap, count=count, bound=bound,
                                       s2max=s2max, level=level, poles=poles)
                b.try_full()
                attached.setdefault(nodes[-1], []).append(b)
            if not plan:
                _fresh(st)
                st.nk = 0
                self._open(st, self.root, lap, maps, blocks, loads, attached, start=0)
        for step in plan:
            if step.fresh:
                nq0 = st.nq
                _fresh(st)
                st.nk = nq0
                self._open(st, step.start, lap, maps, blocks, loads, attached, start=nq0)
            R0, ops, R1 = self._link_ops(step.link, step.reverse, s2max, level)
            nq0 = st.nq
            st.G = _pad(maps[step.start], nq0)
            st.nk = nq0
            st.map(R0)
            nops = len(ops)
            for k, op in enumerate(ops):
                op.apply(st, lap)
                if record and s2max is None:
                    st.mark(("link", step.link, nops - 1 - k if step.reverse else k + 1))
            st.map(R1)
            unfinished.difference_update(step.finished)
            if step.new:
                self._open(st, step.end, lap, maps, blocks, loads, attached, start=nq0)
            else:
                # a front that ends here is eliminated before it is tied to the node, so
                # its last pivot is not added to the node's block first (at a free end
                # the condensed stiffness is far below the member's own)
                nnew = st.nq - nq0
                end = self._eliminate_ready(st, maps, blocks, unfinished | {step.end},
                                            extra=st.G.copy(), trailing=nnew)
                st.G = end
                self._close(st, step, maps, st.nq - nnew)
            self._eliminate_ready(st, maps, blocks, unfinished)
        if st.nq:
            st.nk = 0
            st._eliminate_trailing(0)
        return st

    def _open(self, st, node, lap, maps, blocks, loads, attached, *, start):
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
        for b in attached.pop(node, ()):
            st.add_point(b.K, b.E if st.bounded else None)
            st.add_count(b.count, b.certain)
            st.ratio = np.maximum(st.ratio, b.ratio)
            st.logdet = st.logdet + b.logdet
            st.phase = st.phase * b.phase
            st.pole_logdet = st.pole_logdet + b.pole_logdet
            st.pole_phase = st.pole_phase * b.pole_phase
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
        Gn = st.G[:, nq0:]
        if Gn.shape[0] == Gn.shape[1] and abs(np.linalg.det(Gn)) > 0.5:
            # the link's end coordinates are the end displacements (G_n = I after a
            # member, or a turn): substitute them at once, q_n = G_n^-1 (G_b - G_k) q_k,
            # a congruence with exact entries when G_n is a signed permutation
            T = np.zeros((nq, nq0))
            T[:nq0] = np.eye(nq0)
            T[nq0:] = np.linalg.solve(Gn, Gb[:, :nq0] - st.G[:, :nq0])
            T[np.abs(T) < 1e-15] = 0.0
            st._congruence(T)
            st.G = Gb[:, :nq0]
            st.nk = st.nq
            return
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

    def _eliminate_ready(self, st, maps, blocks, unfinished, *, extra=None, trailing=0):
        """Eliminate the coordinates of finished nodes no unfinished node refers to
        (nor ``extra``, the map of a link's end not yet tied; its ``trailing`` new
        coordinates stay last and are not kept)."""
        while True:
            nq = st.nq
            live = [_pad(maps[i], nq) for i in unfinished if i in maps]
            if extra is not None:
                live.append(extra)
            used = np.zeros(nq, dtype=bool)
            for G in live:
                used |= np.any(G != 0.0, axis=0)
            ready = [i for i, cols in blocks.items() if i not in unfinished and cols
                     and not used[cols].any()]
            if not ready:
                return extra
            node = ready[0]
            cols = blocks.pop(node)
            rest = [c for c in range(nq) if c not in cols]
            order = rest + cols
            T = np.eye(nq)[:, order]
            st.G = np.zeros((st.d, nq))
            st._congruence(T)
            if extra is not None:
                extra = extra @ T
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
            if extra is not None:
                extra = extra[:, :keep]
                st.nk = keep - trailing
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

        _by_band(lap, band)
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
                phase, logabs = entire_value(st, self.ops, sub)
            ph[idx] = phase
            la[idx] = logabs

        if s2max is not None:
            band(lap, _edge(int(_bands(np.array([float(s2max)]))[0])), np.arange(lap.n))
        else:
            _by_band(lap, band)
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
        npar = [0]

        def fix(R):
            for r in np.atleast_2d(np.asarray(R, dtype=float)):
                rows.append(r)

        trans = []

        def new_parameter(X, dof):
            Xn = np.zeros((X.shape[0], npar[0] + 1))
            Xn[:, :X.shape[1]] = X
            if dof is not None:
                Xn[dof] = 0.0
                Xn[dof, -1] = 1.0
            npar[0] += 1
            return Xn

        X = {}
        npar[0] = 0
        for step in self.plan:
            if step.fresh:
                Y = np.zeros((d, npar[0]))
                for dof in range(d):
                    if dof in K.translations:
                        trans.append(npar[0])
                    Y = new_parameter(Y, dof)
                for c in self.supports[step.start]:
                    fix(c @ Y)
                for op in self.points[step.start]:
                    Y = op.kinematics(K, Y, new_parameter, fix)
                X[step.start] = Y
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
        M[:, trans] *= (L or 1.0)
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
