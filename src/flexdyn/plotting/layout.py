"""Drawings of a :class:`flexdyn.model.layout.Layout` (the undeformed geometry).

Planar layouts are drawn in the x-z plane with x to the right and z up (equal aspect);
spatial ones on 3-D axes. Members are lines (rigid bodies thick and grey), labelled at
their midpoints; nodes are dots with their names (nodes at one place share a label);
point masses are filled circles whose area grows with the mass; supports have the
usual symbols (hatched ground for clamped, a triangle for pinned, a triangle on rollers
for ``roller_*``, a zig-zag for a spring, a wall on rollers for sliding); the local x
and z axes (spatial: x, y, z) are small arrows at the start of every member.
"""

from __future__ import annotations

import math

import numpy as np

from flexdyn.plotting import pyplot

__all__ = ["draw"]

_MEMBER_STYLE = {
    "beam": dict(color="C0", lw=2.5),
    "timoshenko_beam": dict(color="C1", lw=2.5),
    "rod": dict(color="C4", lw=1.8, ls="--"),
    "rigid_body": dict(color="0.45", lw=6.0, solid_capstyle="butt"),
    "parallel_branch": dict(color="C2", lw=1.6),
}
_AXIS_COLORS = {"x": "tab:red", "y": "tab:green", "z": "tab:blue"}
_POINT_MARKERS = {             # point elements other than masses: marker, face colour
    "hinge": ("o", "white"), "pin": ("o", "white"), "joint": ("h", "gold"),
    "angle": ("D", "white"), "rigid_body": ("s", "0.45"),
}


def draw(layout, *, ax=None, title=None):
    """Draw ``layout``; returns the figure.

    Parameters
    ----------
    layout : Layout
    ax : matplotlib Axes, optional
        Draw into these axes (3-D axes for a spatial layout); default a new figure.
    title : str, optional
        Default ``"NAME (STATE)"``.
    """
    plt = pyplot()
    title = title or f"{layout.name} ({layout.state})"
    if layout.planar:
        if ax is None:
            fig, ax = plt.subplots(figsize=(7.5, 6.0))
        _planar(layout, ax)
    else:
        if ax is None:
            fig = plt.figure(figsize=(7.5, 6.5))
            ax = fig.add_subplot(projection="3d")
        _spatial(layout, ax)
    ax.set_title(title)
    return ax.figure


# ---------------------------------------------------------------------- planar
def _xz(p):
    p = np.asarray(p, dtype=float)
    return p[..., [0, 2]]


def _groups(layout):
    """Nodes grouped by position: ``[(position (3,), [names], [nodes])]``."""
    tol = 1e-9 * layout.extent
    groups = []
    for n in layout.nodes:
        for g in groups:
            if np.max(np.abs(g[0] - n.position)) <= tol:
                g[1].append(n.name)
                g[2].append(n)
                break
        else:
            groups.append((n.position, [n.name], [n]))
    return groups


def _tangent(layout, position):
    """Unit tangent pointing into a member that starts or ends at ``position`` (3,)."""
    tol = 1e-9 * layout.extent
    for m in layout.members:
        for a, b in ((m.points[0], m.points[1]), (m.points[-1], m.points[-2])):
            if np.max(np.abs(a - position)) <= tol:
                t = b - a
                n = np.linalg.norm(t)
                if n > 0:
                    return t / n
    return np.array([1.0, 0.0, 0.0])


def _hatch(ax, a, b, out, s, **kw):
    """A ground line from ``a`` to ``b`` (2-D) hatched on the side ``out`` (unit 2-D)."""
    ax.plot([a[0], b[0]], [a[1], b[1]], color="k", lw=1.6, zorder=3, **kw)
    along = (b - a) / max(np.linalg.norm(b - a), 1e-300)
    for t in np.linspace(0.0, 1.0, 7):
        p = a + t * (b - a)
        q = p + 0.45 * s * (out - along)
        ax.plot([p[0], q[0]], [p[1], q[1]], color="k", lw=0.8, zorder=3)


def _support(ax, kind, p, t, s):
    """Symbol of a support at ``p`` (2-D); ``t`` the unit tangent into the member (2-D)."""
    down = np.array([0.0, -1.0])
    if kind in ("clamped", "sliding"):
        n = np.array([-t[1], t[0]])
        gap = 0.5 * s if kind == "sliding" else 0.0
        c = p - t * gap
        _hatch(ax, c - 1.2 * s * n, c + 1.2 * s * n, -t, s)
        if kind == "sliding":
            for k in (-0.6, 0.6):
                ax.add_patch(_circle(p - t * gap / 2 + k * s * n, gap / 2))
        return
    if kind in ("pinned", "roller_x", "roller_z"):
        d = np.array([-1.0, 0.0]) if kind == "roller_z" else down
        n = np.array([-d[1], d[0]])
        base = p + 1.2 * s * d
        tri = np.array([p, base + 0.75 * s * n, base - 0.75 * s * n])
        ax.add_patch(_polygon(tri))
        if kind == "pinned":
            _hatch(ax, base - 1.1 * s * n, base + 1.1 * s * n, d, s)
        else:
            r = 0.22 * s
            for k in (-0.45, 0.45):
                ax.add_patch(_circle(base + k * s * n + r * d, r))
            g = base + 2 * r * d
            _hatch(ax, g - 1.1 * s * n, g + 1.1 * s * n, d, s)
        return
    if kind == "spring":
        z = np.linspace(0.0, 1.6 * s, 10)
        x = np.zeros_like(z)
        x[1:-1:2], x[2:-1:2] = 0.35 * s, -0.35 * s
        ax.plot(p[0] + x, p[1] - z, color="k", lw=1.0, zorder=3)
        g = p + 1.6 * s * down
        _hatch(ax, g - np.array([0.8 * s, 0]), g + np.array([0.8 * s, 0]), down, s)
        return
    ax.plot(*p, marker="X", color="k", ms=9, zorder=4)
    ax.annotate(kind, p, xytext=(6, -12), textcoords="offset points", fontsize=7)


def _circle(c, r):
    from matplotlib.patches import Circle

    return Circle(tuple(c), r, fc="white", ec="k", lw=1.0, zorder=3)


def _polygon(xy):
    from matplotlib.patches import Polygon

    return Polygon(xy, closed=True, fc="white", ec="k", lw=1.2, zorder=3)


def _mass_sizes(layout):
    mmax = max([n.mass for n in layout.nodes] + [0.0])
    return (lambda m: 7.0 + 11.0 * math.sqrt(m / mmax)) if mmax > 0 else (lambda m: 0.0)


def _planar(layout, ax):
    span = layout.extent
    s = 0.035 * span                 # symbol size
    arrow = 0.07 * span
    pt = 1.3 * span / 430.0           # about one typographic point in data units
    kinds_seen = {}
    for j, m in enumerate(layout.members):
        style = _MEMBER_STYLE.get(m.kind, dict(color="C5", lw=2.0))
        xz = _xz(m.points)
        line, = ax.plot(xz[:, 0], xz[:, 1], zorder=2, **style)
        kinds_seen.setdefault(m.kind, line)
        mid = _xz(m.midpoint)
        d = _xz(m.direction)
        nrm = np.array([-d[1], d[0]])
        ang = math.degrees(math.atan2(d[1], d[0]))
        if ang > 90 or ang < -90:
            ang += 180
        lift = 8.0 if j % 2 == 0 else -9.0       # neighbours' labels on either side
        text = m.label
        if len(text) * 3.6 * pt > m.length:     # too long for the member: its first word
            if m.kind == "parallel_branch" and "branch" in text:
                text = "branch" + text.rsplit("branch", 1)[1].split(" (")[0]
            else:
                text = text.split(" ")[0]
        ax.annotate(text, mid, xytext=tuple(lift * nrm), textcoords="offset points",
                    fontsize=6.5, ha="center", va="center", rotation=ang, color="0.15",
                    rotation_mode="anchor", zorder=6)
        if m.kind == "parallel_branch":
            continue
        p = _xz(m.points[0])
        for name, col in (("x", 0), ("z", 2)):
            e = _xz(m.axes[:, col]) * arrow
            ax.annotate("", p + e, p, arrowprops=dict(arrowstyle="->", lw=1.1,
                                                      color=_AXIS_COLORS[name]), zorder=5)
            ax.annotate(name, p + 1.12 * e, fontsize=7, color=_AXIS_COLORS[name],
                        ha="center", va="center", zorder=5)
    size = _mass_sizes(layout)
    arcs = _turns(layout, ax, span)
    for g, (pos, names, nodes) in enumerate(_groups(layout)):
        p = _xz(pos)
        ax.plot(*p, "o", color="k", ms=3, zorder=7)
        r = max([size(n.mass) / 2 for n in nodes if n.mass > 0] + [2.0])
        ax.annotate(", ".join(names), p, xytext=(-r - 2, r + 3), textcoords="offset points",
                    fontsize=8, ha="right", color="k", zorder=8,
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.7))
        labels = []
        for n in nodes:
            if n.mass > 0:
                ax.plot(*p, "o", color="k", ms=size(n.mass), zorder=6)
            elif n.kind in _POINT_MARKERS:
                mk, fc = _POINT_MARKERS[n.kind]
                ax.plot(*p, mk, mfc=fc, mec="k", ms=8, zorder=6)
            if n.label and n.kind and n.name not in arcs:
                labels.append(n.label)
        if labels:
            drop = -8.0 if g % 2 == 0 else -24.0     # neighbours' labels at two depths
            ax.annotate("\n".join(labels), p, xytext=(7, drop), textcoords="offset points",
                        fontsize=6.5, va="top", color="0.25", zorder=8)
    placed = []
    for sup in layout.supports:
        pos = layout.node(sup.node).position
        p = _xz(pos)
        # a second support at the same place is drawn beside the first, joined by a line
        k = sum(1 for q in placed if np.max(np.abs(q - p)) <= 1e-9 * span)
        placed.append(p)
        if k:
            q = p + np.array([2.4 * s * k, 0.0])
            ax.plot([p[0], q[0]], [p[1], q[1]], color="k", lw=1.0, zorder=3)
            p = q
        _support(ax, sup.kind, p, _xz(_tangent(layout, pos)), s)
    ax.set_aspect("equal", adjustable="box")
    pts = _xz(layout.points)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.15 * span
    zpad = max(pad, 0.3 * span - (hi[1] - lo[1]) / 2)   # room for labels on straight arms
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - zpad, hi[1] + zpad)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.grid(True, alpha=0.25)
    if kinds_seen:
        ax.legend(list(kinds_seen.values()), [k.replace("_", " ") for k in kinds_seen],
                  fontsize=7, loc="best", framealpha=0.8)


def _turns(layout, ax, span):
    """At every node whose kind is ``angle``: an arc from the direction of the member that
    ends there to the direction of the member that starts there (the turn as drawn)."""
    from matplotlib.patches import FancyArrowPatch

    tol = 1e-9 * span
    done, drawn = [], set()
    for n in layout.nodes:
        if n.kind != "angle" or any(np.max(np.abs(q - n.position)) <= tol for q in done):
            continue
        done.append(n.position)
        into = [m for m in layout.members if np.max(np.abs(m.points[-1] - n.position)) <= tol]
        out = [m for m in layout.members if np.max(np.abs(m.points[0] - n.position)) <= tol]
        if not into or not out:
            continue
        a = _xz(into[0].points[-1] - into[0].points[-2])
        b = _xz(out[0].points[1] - out[0].points[0])
        t0, t1 = math.atan2(a[1], a[0]), math.atan2(b[1], b[0])
        turn = (t1 - t0 + math.pi) % (2 * math.pi) - math.pi
        if abs(turn) < 1e-9:
            continue
        r = 0.16 * span
        p = _xz(n.position)
        th = np.linspace(t0, t0 + turn, 40)
        ax.plot(p[0] + r * np.cos(t0) * np.linspace(0.3, 1.15, 2),
                p[1] + r * np.sin(t0) * np.linspace(0.3, 1.15, 2), color="0.5", lw=0.8, ls=":")
        arc = np.column_stack([p[0] + r * np.cos(th), p[1] + r * np.sin(th)])
        ax.add_patch(FancyArrowPatch(path=_path(arc), arrowstyle="-|>", mutation_scale=10,
                                     color="tab:purple", lw=1.2, zorder=5))
        tm = t0 + turn / 2
        sense = "clockwise" if turn < 0 else "counterclockwise"
        same = [m.label for m in layout.nodes if m.kind == "angle" and
                np.max(np.abs(m.position - n.position)) <= tol]
        drawn.update(m.name for m in layout.nodes if m.kind == "angle" and
                     np.max(np.abs(m.position - n.position)) <= tol)
        q = (p[0] + 1.15 * r * math.cos(tm), p[1] + 1.15 * r * math.sin(tm))
        ax.annotate("; ".join(same) + f":\ndrawn {math.degrees(turn):+.4g}\N{DEGREE SIGN} "
                    f"({sense})", q, xytext=(4 if math.cos(tm) >= 0 else -4, 0),
                    textcoords="offset points", fontsize=7, color="tab:purple",
                    ha="left" if math.cos(tm) >= 0 else "right", va="center", zorder=8,
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.85))
    return drawn


def _path(xy):
    from matplotlib.path import Path

    return Path(xy)


# --------------------------------------------------------------------- spatial
_SUPPORT_MARKERS = {"clamped": "s", "pinned": "^", "sliding": ">", "roller_x": "v",
                    "roller_z": "<", "spring": "*"}


def _spatial(layout, ax):
    span = layout.extent
    arrow = 0.1 * span
    for m in layout.members:
        style = _MEMBER_STYLE.get(m.kind, dict(color="C5", lw=2.0))
        style = {k: v for k, v in style.items() if k != "solid_capstyle"}
        P = m.points
        ax.plot(P[:, 0], P[:, 1], P[:, 2], **style)
        mid = m.midpoint
        ax.text(*mid, "  " + m.label, fontsize=7, color="0.15")
        if m.kind == "parallel_branch":
            continue
        p = m.points[0]
        for name, col in (("x", 0), ("y", 1), ("z", 2)):
            e = m.axes[:, col] * arrow
            ax.quiver(*p, *e, color=_AXIS_COLORS[name], lw=1.0, arrow_length_ratio=0.25)
            ax.text(*(p + 1.15 * e), name, fontsize=7, color=_AXIS_COLORS[name])
    size = _mass_sizes(layout)
    for pos, names, nodes in _groups(layout):
        ax.scatter(*pos, color="k", s=8)
        ax.text(*pos, ", ".join(names) + "  ", fontsize=8, ha="right")
        for n in nodes:
            if n.mass > 0:
                ax.scatter(*pos, color="k", s=size(n.mass) ** 2)
        labels = [n.label for n in nodes if n.label and n.kind]
        if labels:
            ax.text(*pos, "\n  " + "\n  ".join(labels), fontsize=7, va="top", color="0.25")
    for sup in layout.supports:
        pos = layout.node(sup.node).position
        ax.scatter(*pos, marker=_SUPPORT_MARKERS.get(sup.kind, "X"), s=140, facecolor="white",
                   edgecolor="k", linewidth=1.2, depthshade=False)
        ax.text(*(pos - np.array([0, 0, 0.06 * span])), sup.kind, fontsize=7, ha="center")
    P = layout.points
    lo, hi = P.min(axis=0), P.max(axis=0)
    c = (lo + hi) / 2
    half = 0.6 * span
    ax.set_xlim(c[0] - half, c[0] + half)
    ax.set_ylim(c[1] - half, c[1] + half)
    ax.set_zlim(c[2] - half, c[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
