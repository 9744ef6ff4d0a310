"""The undeformed geometry of a model, independent of how the model was built.

A :class:`Layout` holds named nodes (global positions), members between nodes (a
polyline and the local frame at their start) and supports at nodes. It is what
``flexdyn show`` prints and draws (:mod:`flexdyn.plotting.layout`), and the common
form of every kind of model: :func:`chain_layout` builds it for a chain
(:class:`flexdyn.model.Chain`); node-member structures build their own.

Coordinates are global: ``x`` along the first member of a chain, ``z`` the direction
of its transverse displacement ``w`` and ``y = z x x``. Planar models lie in the x-z
plane. A local frame is a ``(3, 3)`` matrix whose columns are the local x, y and z
axes in global components.

The sense of turns. A chain's ``{type: angle, angle_deg: a, axis: y}`` turns the
following elements right-handedly about y: the new x axis is ``(cos a, 0, -sin a)``,
so in a drawing with x to the right and z up a positive angle turns the arm
clockwise, toward -z (:func:`flexdyn.model.elements.rotation_matrix`). A member's
``direction_deg`` (:attr:`LayoutMember.direction_deg`) is measured the other way, from
+x toward +z (counterclockwise in that drawing), as structure files give it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flexdyn.errors import ModelError

__all__ = ["Layout", "LayoutNode", "LayoutMember", "LayoutSupport", "chain_layout",
           "SUPPORT_KINDS"]

#: support kinds the drawing knows (others are drawn as a generic marker)
SUPPORT_KINDS = ("clamped", "pinned", "sliding", "roller_x", "roller_z", "spring")


def _frozen_array(value, shape, what):
    arr = np.array(value, dtype=float)
    if arr.ndim != len(shape) or any(s is not None and n != s for n, s in zip(arr.shape, shape)):
        want = "(" + ", ".join("k" if s is None else str(s) for s in shape) + \
            ("," if len(shape) == 1 else "") + ")"
        raise ModelError(f"must have shape {want} (got {arr.shape})", item=what)
    if not np.all(np.isfinite(arr)):
        raise ModelError("must be finite", item=what)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class LayoutNode:
    """A named point of the model.

    Parameters
    ----------
    name : str
        Unique within the layout (a chain's stations: ``"0"``, ``"1"``, ..., ``"right"``).
    position : array_like, shape (3,)
        Global x, y, z (m).
    mass : float
        A point mass at the node (kg), 0 if none.
    label : str
        What sits at the node, for the drawing (e.g. ``"m=3, J=1.5"``).
    kind : str
        The point element at the node (``"mass"``, ``"hinge"``, ``"pin"``, ``"joint"``,
        ``"angle"``, ...), ``""`` for a plain node.
    """

    name: str
    position: np.ndarray
    mass: float = 0.0
    label: str = ""
    kind: str = ""

    def __post_init__(self):
        object.__setattr__(self, "position",
                           _frozen_array(self.position, (3,), f"node {self.name!r}: position"))
        object.__setattr__(self, "mass", float(self.mass))

    def to_dict(self) -> dict:
        return {"name": self.name, "position": self.position.tolist(), "mass": self.mass,
                "label": self.label, "kind": self.kind}


@dataclass(frozen=True, eq=False)
class LayoutMember:
    """A member between two nodes.

    Parameters
    ----------
    index : int
        The member's index in its model (a chain: the element's 0-based index).
    label : str
        E.g. ``"elements[2] beam"`` or ``"members[2]"``.
    start, end : str
        Node names.
    points : array_like, shape (k, 3)
        Polyline along the member (global, m), ``k >= 2``.
    axes : array_like, shape (3, 3)
        Local frame at the start: columns are the local x, y, z axes (global components).
    kind : str
        ``"beam"``, ``"timoshenko_beam"``, ``"rigid_body"``, ``"rod"``, ``"parallel_branch"``...
    """

    index: int
    label: str
    start: str
    end: str
    points: np.ndarray
    axes: np.ndarray
    kind: str

    def __post_init__(self):
        pts = _frozen_array(self.points, (None, 3), f"{self.label}: points")
        if pts.shape[0] < 2:
            raise ModelError(f"needs at least two points (got {pts.shape[0]})",
                             item=f"{self.label}: points")
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "axes", _frozen_array(self.axes, (3, 3), f"{self.label}: axes"))

    @property
    def length(self) -> float:
        """Length of the polyline (m)."""
        return float(np.sum(np.linalg.norm(np.diff(self.points, axis=0), axis=1)))

    @property
    def direction(self) -> np.ndarray:
        """Unit vector from the first to the last point (the local x axis if they meet)."""
        d = self.points[-1] - self.points[0]
        n = float(np.linalg.norm(d))
        return d / n if n > 0 else np.array(self.axes[:, 0])

    @property
    def direction_deg(self) -> float:
        """Direction in the x-z plane, degrees from +x toward +z (counterclockwise with x
        to the right and z up; the sense of a structure file's ``direction_deg``).

        ``nan`` if the member leaves the x-z plane.
        """
        d = self.direction
        if abs(d[1]) > 1e-12:
            return math.nan
        return math.degrees(math.atan2(d[2], d[0]))

    @property
    def midpoint(self) -> np.ndarray:
        """The point halfway along the polyline."""
        seg = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        total = float(seg.sum())
        if total == 0:
            return np.array(self.points[0])
        s = np.concatenate([[0.0], np.cumsum(seg)])
        j = int(np.clip(np.searchsorted(s, total / 2) - 1, 0, seg.size - 1))
        t = (total / 2 - s[j]) / seg[j] if seg[j] > 0 else 0.0
        return self.points[j] + t * (self.points[j + 1] - self.points[j])

    def to_dict(self) -> dict:
        return {"index": int(self.index), "label": self.label, "kind": self.kind,
                "start": self.start, "end": self.end, "length": self.length,
                "direction": self.direction.tolist(),
                "direction_deg": None if math.isnan(self.direction_deg) else self.direction_deg,
                "points": self.points.tolist(), "axes": self.axes.tolist()}


@dataclass(frozen=True)
class LayoutSupport:
    """A support at a node: ``clamped``, ``pinned``, ``sliding``, ``roller_x``,
    ``roller_z``, ``spring`` (:data:`SUPPORT_KINDS`; other kinds are drawn generically)."""

    node: str
    kind: str

    def to_dict(self) -> dict:
        return {"node": self.node, "kind": self.kind}


@dataclass(frozen=True, eq=False)
class Layout:
    """Undeformed geometry: nodes, members and supports (see module docstring).

    Parameters
    ----------
    name : str
        The model's name.
    state : str
        The model's state (``planar_bending``, ``planar_frame``, ``spatial``, ...).
    nodes : tuple of LayoutNode
    members : tuple of LayoutMember
    supports : tuple of LayoutSupport
    """

    name: str
    state: str
    nodes: tuple
    members: tuple
    supports: tuple = field(default=())

    def __post_init__(self):
        for attr in ("nodes", "members", "supports"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        names = [n.name for n in self.nodes]
        if len(set(names)) != len(names):
            dup = next(n for n in names if names.count(n) > 1)
            raise ModelError(f"node name {dup!r} is used twice", item="layout")
        known = set(names)
        for m in self.members:
            for end in (m.start, m.end):
                if end not in known:
                    raise ModelError(f"unknown node {end!r}", item=m.label)
        for s in self.supports:
            if s.node not in known:
                raise ModelError(f"support at an unknown node {s.node!r}", item="supports")

    def node(self, name: str) -> LayoutNode:
        """The node called ``name``."""
        for n in self.nodes:
            if n.name == name:
                return n
        raise KeyError(name)

    @property
    def points(self) -> np.ndarray:
        """Every node position and member point, ``(k, 3)``."""
        parts = [np.array([n.position for n in self.nodes]).reshape(-1, 3)]
        parts += [m.points for m in self.members]
        return np.concatenate(parts, axis=0)

    @property
    def extent(self) -> float:
        """The largest side of the bounding box (m); 1 if the layout is a point."""
        p = self.points
        span = float(np.max(np.ptp(p, axis=0))) if p.size else 0.0
        return span if span > 0 else 1.0

    @property
    def planar(self) -> bool:
        """True if the layout lies in the x-z plane and its state is not ``spatial``."""
        return self.state != "spatial" and \
            bool(np.all(np.abs(self.points[:, 1]) <= 1e-12 * self.extent))

    def to_dict(self) -> dict:
        """Plain data (JSON): name, state, nodes, members, supports."""
        return {"name": self.name, "state": self.state,
                "nodes": [n.to_dict() for n in self.nodes],
                "members": [m.to_dict() for m in self.members],
                "supports": [s.to_dict() for s in self.supports]}

    def table(self) -> str:
        """Plain-text table: nodes with coordinates (supports in brackets, then what sits
        there), members with their ends, length and direction."""
        def count(k, what):
            return f"{k} {what}" + ("" if k == 1 else "s")

        lines = [f"# {self.name} ({self.state}): {count(len(self.nodes), 'node')}, "
                 f"{count(len(self.members), 'member')}, "
                 f"{count(len(self.supports), 'support')}"]
        sup = {}
        for s in self.supports:
            sup.setdefault(s.node, []).append(s.kind)
        w = max([4] + [len(n.name) for n in self.nodes])
        lines.append(f"{'node':<{w}} {'x [m]':>11} {'y [m]':>11} {'z [m]':>11}  what")
        for n in self.nodes:
            what = " ".join([f"[{k}]" for k in sup.get(n.name, [])] + [n.label])
            x, y, z = (0.0 if abs(v) < 1e-15 else v for v in n.position)
            lines.append(f"{n.name:<{w}} {x:11.6g} {y:11.6g} {z:11.6g}  {what}".rstrip())
        if self.members:
            wm = max(len(m.label) for m in self.members)
            lines.append("")
            lines.append(f"{'member':<{wm}} {'start':>6} {'end':>6} {'length [m]':>11} "
                         f"{'dir [deg]':>10}  direction (x, y, z)")
            for m in self.members:
                d = m.direction
                ang = "-" if math.isnan(m.direction_deg) else f"{m.direction_deg:.6g}"
                vec = ", ".join(f"{0.0 if abs(v) < 1e-15 else v:.6g}" for v in d)
                lines.append(f"{m.label:<{wm}} {m.start:>6} {m.end:>6} {m.length:11.6g} "
                             f"{ang:>10}  ({vec})")
            lines.append("dir: in the x-z plane, degrees from +x toward +z (counterclockwise "
                         "with x to the right and z up)")
        return "\n".join(lines)

    def plot(self, *, ax=None, path=None, title=None):
        """Draw the layout (:func:`flexdyn.plotting.layout.draw`); with ``path``, also
        save the figure there. Returns the figure."""
        from flexdyn.plotting.layout import draw

        fig = draw(self, ax=ax, title=title)
        if path is not None:
            from flexdyn.plotting.tmm import save

            save(fig, path)
        return fig


# --------------------------------------------------------------------------- chains
def _g(x):
    return f"{float(x):.4g}"


def _axis_text(el):
    axis = getattr(el, "axis", None)
    return f" about {axis}" if axis else ""


def _point_label(el) -> tuple[str, float]:
    """``(label, mass)`` of a point element (length 0) for the drawing."""
    t = el.type_name
    if t == "mass":
        lab = f"m={_g(el.mass)}" + (f", J={_g(el.inertia)}" if el.inertia else "")
        return lab, float(el.mass)
    if t == "rigid_body":
        return f"rigid body m={_g(el.mass)}, J={_g(el.inertia_cg)}", float(el.mass)
    if t == "ground_spring":
        parts = [f"{k}={_g(getattr(el, k))}" for k in ("k", "k_rot", "k_axial", "c", "c_rot")
                 if getattr(el, k)]
        return "spring " + ", ".join(parts), 0.0
    if t == "hinge":
        return f"hinge k_rot={_g(el.k_rot)}{_axis_text(el)}", 0.0
    if t == "pin":
        return f"pin{_axis_text(el)}", 0.0
    if t == "support":
        return "support", 0.0
    if t == "joint":
        return f"joint to {el.to}{_axis_text(el)}", 0.0
    if t == "angle":
        return f"angle {el.angle_deg:+g} deg about {el.axis}", 0.0
    return t, 0.0


def _member_label(i, el) -> str:
    lab = f"elements[{i}] {el.type_name}"
    if el.type_name == "rigid_body":
        lab += f" m={_g(el.mass)}"
    return lab


def _branch_members(i, el, start, end, p0, R):
    """Polylines of a parallel element's branches: brackets offset along the local z axis
    (the branches share one line in the model; the offset only separates them)."""
    branches = el.branches
    nb = len(branches)
    L = float(el.length)
    out = []
    for b, branch in enumerate(branches):
        off = (b - (nb - 1) / 2.0) * 0.12 * L
        pts = [p0]
        x = 0.0
        pts.append(p0 + R[:, 2] * off)
        for sub in branch:
            if sub.length > 0:
                x += float(sub.length)
                pts.append(p0 + R[:, 0] * x + R[:, 2] * off)
        pts.append(p0 + R[:, 0] * L)
        what = ", ".join(sub.type_name for sub in branch)
        out.append(LayoutMember(index=i, label=f"elements[{i}] parallel, branch {b} ({what})",
                                start=start, end=end, points=np.array(pts), axes=R,
                                kind="parallel_branch"))
    return out


def chain_layout(chain) -> Layout:
    """The undeformed geometry of a chain.

    Nodes are the stations (``"0"`` the left end, ``"k"`` just after element ``k``,
    the right end ``"right"``); members are the elements with a length (beams,
    Timoshenko beams, rigid bodies; a parallel element as one polyline per branch, kind
    ``parallel_branch``, drawn straight and offset along the local z axis only to separate
    the branches, its point elements named in the branch's label);
    point elements (masses, springs, hinges, pins, joints, supports, angles) are named
    by their station's ``kind`` and ``label``; the boundary conditions, intermediate
    supports (``pinned``) and ground springs (``spring``) are supports.

    Positions and frames come from the compiled program
    (:func:`flexdyn.tmm.program.geometry`): each operation advances along the current
    local x axis by its length, and angles turn the frame. A positive ``angle`` about y
    turns the following elements toward -z (see the module docstring).

    Parameters
    ----------
    chain : Chain

    Returns
    -------
    Layout

    Examples
    --------
    >>> from flexdyn.model import Angle, Beam, Chain
    >>> beam = Beam(length=1.0, EI=1.0, mass_per_length=1.0, EA=100.0)
    >>> lay = chain_layout(Chain([beam, Angle(angle_deg=90), beam], state="planar_frame"))
    >>> [n.name for n in lay.nodes]
    ['0', '1', '2', 'right']
    >>> [round(float(v), 12) + 0.0 for v in lay.node("right").position]
    [1.0, 0.0, -1.0]
    """
    from flexdyn.tmm.program import geometry

    prog = chain.program
    geo = geometry(prog)
    n = chain.n_elements
    names = [str(k) for k in range(n)] + ["right"]
    pos = [geo[prog.nodes[k]][0] for k in range(n + 1)]
    nodes = [LayoutNode(name=names[0], position=pos[0], label="left end")]
    members, supports = [], []
    for i, el in enumerate(chain.elements):
        k = i + 1
        a, b = prog.nodes[i], prog.nodes[k]
        if el.length > 0:
            nodes.append(LayoutNode(name=names[k], position=pos[k]))
            p0, R = geo[a][0], geo[a][1]
            if getattr(el, "branches", None):
                members.extend(_branch_members(i, el, names[i], names[k], p0, R))
                continue
            pts = [geo[j][0] for j in range(a, b + 1)]
            keep = [pts[0]] + [p for p, q in zip(pts[1:], pts[:-1]) if np.any(p != q)]
            if len(keep) < 2:
                keep = [pts[0], pts[-1]]
            members.append(LayoutMember(index=i, label=_member_label(i, el), start=names[i],
                                        end=names[k], points=np.array(keep), axes=R,
                                        kind=el.type_name))
            continue
        label, mass = _point_label(el)
        nodes.append(LayoutNode(name=names[k], position=pos[k], mass=mass, label=label,
                                kind=el.type_name))
        if el.type_name == "support":
            supports.append(LayoutSupport(node=names[k], kind="pinned"))
        elif el.type_name == "ground_spring":
            supports.append(LayoutSupport(node=names[k], kind="spring"))
    if chain.left != "free":
        supports.insert(0, LayoutSupport(node=names[0], kind=chain.left))
    if chain.right != "free":
        supports.append(LayoutSupport(node=names[n], kind=chain.right))
    return Layout(name=chain.name, state=chain.state, nodes=tuple(nodes),
                  members=tuple(members), supports=tuple(supports))
