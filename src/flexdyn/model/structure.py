r"""A structure model: named nodes joined by members (branched and closed-loop structures).

A member is any chain of elements (the chain form's elements, in the member's local
axes) from its ``from`` node to its ``to`` node. Node displacements are in *global*
components, in the state kind's order (:mod:`flexdyn.tmm.kinds`): ``(u, w, psi)`` in a
planar frame -- ``u`` along global x, ``w`` along global z, ``psi`` the rotation from
+x toward +z -- and ``(u, v, w, tx, ty, tz)`` in a spatial structure.

Geometry (stated once; ``flexdyn show`` draws it)
------------------------------------------------
* Planar frames: a member's ``direction_deg`` ``theta`` is measured from +x toward +z,
  counterclockwise in the x-z plane drawn with x to the right and z up; its local axis
  is ``(cos theta, sin theta)``. (A chain's ``angle`` element *turns* right-handedly
  about y, which is clockwise in that drawing: the opposite sense.)
* Spatial: ``direction`` is the local x axis; the local z axis is the component of
  global +z normal to it (global +x for a vertical member), local y = z x x; ``roll_deg``
  then turns (y, z) about x.
* ``planar_bending``: members lie on the x axis (``direction_deg`` 0 or 180).

Node positions follow from the members, from the first node; a closed loop must
close (a one-line error names the member that closes it and the gap).

Supports: ``clamped`` (every displacement), ``pinned`` (the translations), ``sliding``
(the rotations), ``roller_x``/``roller_y``/``roller_z`` (the one translation along that
global axis: ``roller_z`` is a roller on a floor normal to z), ``free``.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from flexdyn.errors import InputError, ModelError
from flexdyn.tmm import ops as O
from flexdyn.tmm.graph import GraphProgram, Link
from flexdyn.tmm.kinds import KINDS
from flexdyn.tmm.program import Program, geometry

__all__ = ["Node", "Member", "Structure", "SUPPORT_KINDS", "member_frame"]

SUPPORT_KINDS = ("clamped", "pinned", "sliding", "free", "roller_x", "roller_y", "roller_z")
_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Node:
    """A node: point mass ``mass`` (every translation), rotary ``inertia`` (a number: every
    rotation; spatial: three principal values with ``inertia_axes``, rows = principal
    axes in global components), springs and dampers to ground on named displacements
    (``{"w": 1e4}``, global components)."""

    name: str
    mass: float = 0.0
    inertia: float | tuple = 0.0
    inertia_axes: tuple | None = None
    springs: dict = field(default_factory=dict)
    dampers: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Member:
    """Elements from node ``start`` to node ``end``; ``direction_deg`` (planar) or
    ``direction`` and ``roll_deg`` (spatial) set its local axes at ``start``."""

    start: str
    end: str
    elements: tuple
    direction_deg: float = 0.0
    direction: tuple | None = None
    roll_deg: float = 0.0


def member_frame(kind_name, *, direction_deg=0.0, direction=None, roll_deg=0.0):
    """``R3`` (3, 3): rows are the member's local x, y, z axes in global components."""
    if kind_name == "spatial" and direction is not None:
        x = np.asarray(direction, dtype=float)
        nx = float(np.linalg.norm(x))
        if not np.isfinite(nx) or nx == 0.0:
            raise ModelError(f"must be a nonzero vector (got {list(direction)})",
                             field="direction")
        x = x / nx
        up = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 1.0 - 1e-9 else np.array([1.0, 0, 0])
        z = up - (up @ x) * x
        z /= np.linalg.norm(z)
        y = np.cross(z, x)
        c, s = math.cos(math.radians(roll_deg)), math.sin(math.radians(roll_deg))
        y, z = c * y + s * z, -s * y + c * z
        return np.array([x, y, z])
    t = math.radians(direction_deg)
    c, s = math.cos(t), math.sin(t)
    if abs(c) < 1e-15:
        c = 0.0
    if abs(s) < 1e-15:
        s = 0.0
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


@dataclass(frozen=True, eq=False)
class Structure:
    """Nodes, members and supports.

    Parameters
    ----------
    nodes : sequence of Node
        The first is where positions (and the sweep) start.
    members : sequence of Member
    supports : dict
        Node name -> support kind (:data:`SUPPORT_KINDS`).
    state : str
        ``planar_bending``, ``planar_frame`` or ``spatial``.
    name, source, analyses
        As for :class:`~flexdyn.model.chain.Chain`.
    """

    nodes: tuple
    members: tuple
    supports: dict = field(default_factory=dict)
    state: str = "planar_frame"
    name: str = "structure"
    source: str | None = None
    analyses: dict | None = field(default=None, repr=False)

    def __post_init__(self):
        object.__setattr__(self, "nodes", tuple(self.nodes))
        object.__setattr__(self, "members", tuple(self.members))
        if self.state not in KINDS:
            raise ModelError(f"unknown state {self.state!r}; expected one of "
                             f"{', '.join(KINDS)}", source=self.source, item="state")
        if not self.nodes:
            raise ModelError("the structure has no nodes", source=self.source, item="nodes")
        if not self.members:
            raise ModelError("the structure has no members", source=self.source,
                             item="members")
        names = [n.name for n in self.nodes]
        if len(set(names)) != len(names):
            dup = next(n for n in names if names.count(n) > 1)
            raise ModelError(f"node {dup!r} is defined twice", source=self.source,
                             item="nodes")
        for i, m in enumerate(self.members):
            for fld, nm in (("from", m.start), ("to", m.end)):
                if nm not in names:
                    raise ModelError(f"unknown node {nm!r} (nodes: {', '.join(names)})",
                                     source=self.source, item=f"members[{i}]", field=fld)
            if m.start == m.end:
                raise ModelError("a member must join two different nodes",
                                 source=self.source, item=f"members[{i}]", field="to")
        for nm, kind in self.supports.items():
            if nm not in names:
                raise ModelError(f"unknown node {nm!r} (nodes: {', '.join(names)})",
                                 source=self.source, item="supports", field=str(nm))
            if kind not in SUPPORT_KINDS:
                raise ModelError(f"unknown support {kind!r}; expected one of "
                                 f"{', '.join(SUPPORT_KINDS)}", source=self.source,
                                 item="supports", field=str(nm))
        _ = self.positions      # geometry checks (connected, loops close)
        self._check_mass()

    # ------------------------------------------------------------------ basics
    @property
    def kind(self):
        return KINDS[self.state]

    @property
    def node_names(self) -> tuple:
        return tuple(n.name for n in self.nodes)

    def node_index(self, name, *, what="node") -> int:
        try:
            return self.node_names.index(str(name))
        except ValueError:
            raise InputError(f"unknown node {name!r} (nodes: {', '.join(self.node_names)})",
                             item=what) from None

    @property
    def damped(self) -> bool:
        return any(el.damped for m in self.members for el in m.elements) or \
            any(n.dampers for n in self.nodes)

    def _err(self, i, message, fieldname=None):
        return ModelError(message, source=self.source, item=f"members[{i}]", field=fieldname)

    @cached_property
    def member_programs(self) -> tuple:
        """Each member's elements compiled to operations (local axes, start to end)."""
        K = self.kind
        out = []
        for i, m in enumerate(self.members):
            if not m.elements:
                raise self._err(i, "the member has no elements", "elements")
            ops, nodes = [], [0]
            for j, el in enumerate(m.elements):
                try:
                    ops.extend(el.ops(K))
                except ModelError as exc:
                    raise ModelError(exc.message, source=self.source,
                                     item=f"members[{i}].elements[{j}] ({el.type_name})",
                                     field=exc.field) from None
                nodes.append(len(ops))
            out.append(Program(K, "free", "free", tuple(ops), tuple(nodes)))
        return tuple(out)

    def _member_program(self, i) -> Program:
        return self.member_programs[i]

    def _check_mass(self):
        if any(n.mass > 0 or np.any(np.asarray(n.inertia, dtype=float) > 0)
               for n in self.nodes):
            return
        from flexdyn.tmm.laplace import Laplace

        K = self.kind
        one, zero = Laplace.from_omega(np.array([1.0])), Laplace.from_omega(np.array([0.0]))
        for p in self.member_programs:
            for op in p.ops:
                if op.is_member:
                    return
                with np.errstate(divide="ignore", invalid="ignore"):
                    P1 = op.dynamic(one, K)
                    if P1 is not None and np.any(P1 != op.dynamic(zero, K)):
                        return
        if True:
            raise ModelError("the structure has no mass (no beam, mass or rigid body)",
                             source=self.source, item="members")

    # ------------------------------------------------------------------ geometry
    def _frames(self, i):
        """``(R3_start, offset_local, R3_end)`` of member ``i`` (rows = local axes)."""
        m = self.members[i]
        try:
            R3 = member_frame(self.state, direction_deg=m.direction_deg,
                              direction=m.direction, roll_deg=m.roll_deg)
        except ModelError as exc:
            raise self._err(i, exc.message, exc.field) from None
        geo = geometry(self._member_program(i))
        p_end, Rg_end = geo[-1]
        return R3, p_end, Rg_end.T @ R3

    @cached_property
    def positions(self) -> dict:
        """Node name -> global position (3,); checks connectivity and loop closure."""
        names = self.node_names
        pos = {names[0]: np.zeros(3)}
        frames = [self._frames(i) for i in range(len(self.members))]
        total = sum(float(np.linalg.norm(f[1])) for f in frames) or 1.0
        adj = {n: [] for n in names}
        for i, m in enumerate(self.members):
            adj[m.start].append(i)
            adj[m.end].append(i)
        seen = set()
        queue = deque([names[0]])
        while queue:
            n = queue.popleft()
            for i in adj[n]:
                if i in seen:
                    continue
                seen.add(i)
                m = self.members[i]
                R3, p_end, _ = frames[i]
                offset = R3.T @ p_end
                if m.start == n:
                    other, p = m.end, pos[n] + offset
                else:
                    other, p = m.start, pos[n] - offset
                if other in pos:
                    gap = float(np.linalg.norm(p - pos[other]))
                    if gap > 1e-9 * total:
                        raise self._err(i, f"the loop closed by this member from "
                                        f"{m.start!r} to {m.end!r} does not close: its end "
                                        f"misses node {other!r} by {gap:.6g} m", "to")
                else:
                    pos[other] = p
                    queue.append(other)
        for n in names:
            if n not in pos:
                raise ModelError(f"node {n!r} is not connected to node {names[0]!r} by "
                                 "members", source=self.source, item="nodes", field=n)
        if self.kind.name != "spatial":
            for i, (R3, _, R3e) in enumerate(frames):
                if self.kind.frame_rotation(R3) is None or self.kind.frame_rotation(R3e) is None:
                    raise self._err(i, f"leaves the plane of a {self.state} structure",
                                    "direction_deg")
        return pos

    # ------------------------------------------------------------------ program
    def _node_points(self, node):
        K = self.kind
        d = K.d
        ops = []
        P2 = np.zeros((d, d))
        for i in K.translations:
            P2[i, i] = node.mass
        inertia = node.inertia
        if np.ndim(inertia) == 0:
            for i in K.rotations:
                P2[i, i] = float(inertia)
        else:
            if K.name != "spatial":
                raise ModelError("three principal inertias need state spatial",
                                 source=self.source, item=f"nodes.{node.name}",
                                 field="inertia")
            A = np.eye(3) if node.inertia_axes is None else np.asarray(node.inertia_axes,
                                                                        dtype=float)
            if A.shape != (3, 3) or not np.allclose(A @ A.T, np.eye(3), atol=1e-9):
                raise ModelError("inertia_axes must be three orthonormal rows",
                                 source=self.source, item=f"nodes.{node.name}",
                                 field="inertia_axes")
            J = A.T @ np.diag(np.asarray(inertia, dtype=float)) @ A
            r = list(K.rotations)
            P2[np.ix_(r, r)] = J
        if np.any(P2):
            ops.append(O.Point(P2=P2))
        for table, key in ((node.springs, "P0"), (node.dampers, "P1")):
            if not table:
                continue
            P = np.zeros((d, d))
            for name, v in table.items():
                if name not in K.dofs:
                    raise ModelError(f"unknown displacement {name!r} for state {K.name} "
                                     f"(expected one of {', '.join(K.dofs)})",
                                     source=self.source, item=f"nodes.{node.name}",
                                     field="springs" if key == "P0" else "dampers")
                P[K.dofs.index(name), K.dofs.index(name)] = float(v)
            ops.append(O.Point(**{key: P}))
        return tuple(ops)

    def support_rows(self, name) -> np.ndarray:
        K = self.kind
        kind = self.supports.get(name, "free")
        eye = np.eye(K.d)
        if kind.startswith("roller_"):
            ax = _AXES[kind[-1]]
            idx = [i for i, a in zip(K.translations, K.t3) if a == ax]
            if not idx:
                raise ModelError(f"a {kind} support has no translation along {kind[-1]} in "
                                 f"a {K.name} structure", source=self.source,
                                 item="supports", field=name)
            return eye[idx]
        rows = {"clamped": list(range(K.d)), "pinned": list(K.translations),
                "sliding": list(K.rotations), "free": []}[kind]
        return eye[rows].reshape(-1, K.d)

    @cached_property
    def program(self) -> GraphProgram:
        """The structure compiled to links and node operations (:mod:`flexdyn.tmm.graph`)."""
        K = self.kind
        idx = {n: i for i, n in enumerate(self.node_names)}
        links = []
        for i, m in enumerate(self.members):
            R3, _, R3e = self._frames(i)
            links.append(Link(a=idx[m.start], b=idx[m.end], prog=self._member_program(i),
                              Ra=K.frame_rotation(R3), Rb=K.frame_rotation(R3e)))
        points = tuple(self._node_points(n) for n in self.nodes)
        supports = tuple(self.support_rows(n) for n in self.node_names)
        return GraphProgram(kind=K, n_nodes=len(self.nodes), links=tuple(links),
                            points=points, supports=supports, labels=self.node_names)

    def layout(self):
        """The undeformed geometry (:class:`flexdyn.model.layout.Layout`, ``flexdyn show``)."""
        from flexdyn.model.layout import Layout, LayoutMember, LayoutNode, LayoutSupport

        nodes = []
        for n in self.nodes:
            bits = [f"m={n.mass:g}"] if n.mass else []
            if np.any(np.asarray(n.inertia, dtype=float)):
                bits.append(f"J={n.inertia if np.ndim(n.inertia) == 0 else list(n.inertia)}")
            bits += [f"k_{q}={v:g}" for q, v in n.springs.items()]
            nodes.append(LayoutNode(name=n.name, position=self.positions[n.name],
                                    mass=float(n.mass), label=", ".join(bits),
                                    kind="mass" if bits else ""))
        members = []
        for i, m in enumerate(self.members):
            R3, _, _ = self._frames(i)
            geo = geometry(self.member_programs[i])
            start = self.positions[m.start]
            pts = np.array([start + R3.T @ p for p, _ in geo])
            kinds = [el.type_name for el in m.elements if el.length > 0] or \
                [m.elements[0].type_name]
            members.append(LayoutMember(index=i, label=f"members[{i}]", start=m.start,
                                        end=m.end, points=pts, axes=R3.T,
                                        kind=kinds[0]))
        supports = tuple(LayoutSupport(node=n, kind=k) for n, k in self.supports.items()
                         if k != "free")
        return Layout(name=self.name, state=self.state, nodes=tuple(nodes),
                      members=tuple(members), supports=supports)

    # --------------------------------------------------------- chain protocol
    def rigid_body_modes(self) -> int:
        """Zero-frequency modes (rigid-body motions and mechanisms), from kinematics."""
        return self.program.rigid_body_modes()

    def frequency_scale(self) -> float:
        return self.program.frequency_scale()

    def max_phase(self, lap):
        """``(phase, item)``: the largest member wave phase at ``lap`` and where."""
        ph, (j, i) = self.program.max_phase(lap)
        if j is None:
            return ph, None
        prog = self.member_programs[j]
        k = int(np.searchsorted(np.asarray(prog.nodes), i, side="right")) - 1
        el = self.members[j].elements[k]
        return ph, f"members[{j}].elements[{k}] ({el.type_name})"

    @property
    def summary(self) -> str:
        """One line for reports: nodes, members, supports."""
        sup = ", ".join(f"{n} {k}" for n, k in self.supports.items()) or "none (free)"
        return (f"{len(self.nodes)} nodes, {len(self.members)} members ({self.n_elements} "
                f"elements, {self.total_length:.6g} m), state {self.state}, supports: {sup}")

    @property
    def n_elements(self) -> int:
        return sum(len(m.elements) for m in self.members)

    @property
    def total_length(self) -> float:
        return float(sum(el.length for m in self.members for el in m.elements))

    def undamped(self) -> "Structure":
        from dataclasses import replace

        members = tuple(replace(m, elements=tuple(e for e in (el.undamped() for el in
                                                            m.elements) if e is not None))
                        for m in self.members)
        nodes = tuple(replace(n, dampers={}) for n in self.nodes)
        return replace(self, members=members, nodes=nodes, analyses=None)
