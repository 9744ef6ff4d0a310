"""Test structures for the frame-graph analyses, as plain data (tests only).

Shared by the flexdyn tests and the independent references (:mod:`mp_graph`,
:mod:`opensees_peer`, :mod:`hub_beam`); conventions are those of :mod:`mp_graph`:

* ``nodes``: ``{name: dict(mass=m, inertia=J)}`` (both optional, default 0); every node is
  listed. ``mass`` acts on both translations, ``inertia`` on the rotation psi.
* ``members``: ``(a, b, direction_deg, L, EA, EI, rhoA)``, one uniform Euler-Bernoulli
  beam-rod from node ``a`` to node ``b`` along ``(cos theta, sin theta)`` in (X, Z), Z up.
* ``supports``: ``{name: kind}``, kind one of ``clamped`` (U, W, psi fixed), ``pinned``
  (U, W), ``roller_x`` (U = 0: the translation ALONG X is fixed), ``roller_z`` (W = 0),
  ``free``.
* ``origin``: optional ``(name, (X, Z))`` placing one node; the others follow the members.
* ``rigid``: the number of rigid-body modes the structure has (stated here for the
  reader; :func:`mp_graph.rigid_modes` computes it from the static stiffness and the
  self-tests check the two agree).

``MP_FRAME_ITEMS`` gives the clamped-free chains again in the item form of
:mod:`mp_frame` (``("member", L, EA, EI, rhoA)``, ``("corner", theta_deg)``), whose corner
``+theta`` turns the next member's axis from its x toward its z, i.e. adds ``+theta`` to
``direction_deg`` here (checked on a U- and a Z-shaped frame, whose spectra differ).

Use :func:`case` for a fresh (deep) copy.
"""

from __future__ import annotations

import copy

# steel-like section of the portal: E = 2.1e11 Pa, A = 2e-3 m^2, I = 1e-5 m^4,
# rho = 7850 kg/m^3 -> EI = 2.1e6 N m^2, EA = 4.2e8 N, rhoA = 15.7 kg/m
STEEL = dict(EA=4.2e8, EI=2.1e6, rhoA=15.7)


def _m(a, b, theta, L, EA, EI, rhoA):
    return (a, b, theta, L, EA, EI, rhoA)


def _portal(base_right="clamped"):
    s = STEEL
    cols = [_m(f"base{i}", f"top{i}", 90, 3.0, s["EA"], s["EI"], s["rhoA"]) for i in range(3)]
    beams = [_m(f"top{i}", f"top{i + 1}", 0, 4.0, s["EA"], s["EI"], s["rhoA"]) for i in range(2)]
    return dict(
        nodes={n: {} for n in ("base0", "base1", "base2", "top0", "top1", "top2")},
        members=cols + beams,
        supports={"base0": "clamped", "base1": "clamped", "base2": base_right},
        origin=("base0", (0.0, 0.0)),
        rigid=0,
    )


def _triangle(supports):
    mem = [_m("a", "b", 0, 1.0, 1000.0, 1.0, 1.0), _m("b", "c", 120, 1.0, 1000.0, 1.0, 1.0),
           _m("c", "a", 240, 1.0, 1000.0, 1.0, 1.0)]
    return dict(nodes={"a": {}, "b": {}, "c": {}}, members=mem, supports=supports,
                rigid=1 if supports else 3)


def _chain(name_dirs, props, supports):
    """Clamped-free chain n0 - n1 - ... along the given directions."""
    nodes = {f"n{i}": {} for i in range(len(name_dirs) + 1)}
    mem = [_m(f"n{i}", f"n{i + 1}", th, *p) for i, (th, p) in enumerate(zip(name_dirs, props))]
    return dict(nodes=nodes, members=mem, supports=supports, rigid=0)


_UNIT = (1.0, 100.0, 1.0, 1.0)              # L, EA, EI, rhoA
_CHAIN_PROPS = [(0.4, 100.0, 1.0, 1.0), (0.3, 150.0, 2.0, 1.5), (0.5, 80.0, 0.7, 0.8)]

CASES = {
    # hub (mass 3, inertia 1.5) with three unit cantilevers at 0, 120, 240 degrees; free
    "tri_spacecraft": dict(
        nodes={"hub": dict(mass=3.0, inertia=1.5), "a": {}, "b": {}, "c": {}},
        members=[_m("hub", "a", 0, 1.0, 100.0, 1.0, 1.0),
                 _m("hub", "b", 120, 1.0, 100.0, 1.0, 1.0),
                 _m("hub", "c", 240, 1.0, 100.0, 1.0, 1.0)],
        supports={},
        rigid=3,
    ),
    # three columns (height 3) clamped at X = 0, 4, 8; two beams (length 4) joining the tops
    "two_bay_portal": _portal("clamped"),
    # the same with the right base on a roller that fixes only U (the translation along X)
    "two_bay_portal_roller_x": _portal("roller_x"),
    # ... and on one that fixes only W
    "two_bay_portal_roller_z": _portal("roller_z"),
    # equilateral triangle a(0,0) b(1,0) c(1/2, sqrt3/2), a pinned (it can still turn about a)
    "triangle_pinned": _triangle({"a": "pinned"}),          # 1 rigid mode: rotation about a
    # the same, free
    "triangle_free": _triangle({}),
    # L-frame: clamped at n0, 1.0 along X, then 0.7 along Z; free end n2
    "l_frame": _chain([0, 90], [_UNIT, (0.7, 100.0, 1.0, 1.0)], {"n0": "clamped"}),
    # U and Z frames (0, 90, 180 and 0, 90, 0 degrees), clamped-free
    "u_frame": _chain([0, 90, 180], [_UNIT, (0.7, 100.0, 1.0, 1.0), (0.5, 100.0, 1.0, 1.0)],
                      {"n0": "clamped"}),
    "z_frame": _chain([0, 90, 0], [_UNIT, (0.7, 100.0, 1.0, 1.0), (0.5, 100.0, 1.0, 1.0)],
                      {"n0": "clamped"}),
    # a straight clamped-free chain of three different members, along X ...
    "straight_chain": _chain([0, 0, 0], _CHAIN_PROPS, {"n0": "clamped"}),
    # ... and the same chain pointing at 37 degrees (same spectrum)
    "straight_chain_37": _chain([37, 37, 37], _CHAIN_PROPS, {"n0": "clamped"}),
}

MP_FRAME_ITEMS = {
    "l_frame": [("member", *_UNIT), ("corner", 90), ("member", 0.7, 100.0, 1.0, 1.0)],
    "u_frame": [("member", *_UNIT), ("corner", 90), ("member", 0.7, 100.0, 1.0, 1.0),
                ("corner", 90), ("member", 0.5, 100.0, 1.0, 1.0)],
    "z_frame": [("member", *_UNIT), ("corner", 90), ("member", 0.7, 100.0, 1.0, 1.0),
                ("corner", -90), ("member", 0.5, 100.0, 1.0, 1.0)],
    "straight_chain": [("member", *p) for p in _CHAIN_PROPS],
    "straight_chain_37": [("member", *p) for p in _CHAIN_PROPS],
}

# the hub-and-appendages data of tri_spacecraft for hub_beam (closed form)
TRI_SPACECRAFT_HUB = dict(J=1.5, M=3.0, L=1.0, EI=1.0, EA=100.0, rhoA=1.0, n_arms=3)


def case(name):
    """A deep copy of the structure ``name`` of :data:`CASES`."""
    return copy.deepcopy(CASES[name])


# ------------------------------------------------------------------------------ spatial
# Structures of mp_graph3d: members (a, b, direction (dX, dY, dZ), L, EA, GJ, EIy, EIz,
# rhoA, rhoIp, roll_deg); node "inertia" a number or (J_X, J_Y, J_Z) (optionally "axes");
# supports "clamped" (six DOFs), "pinned" (three translations), "free", or DOF names among
# UX UY UZ RX RY RZ (rotations right-handed about X, Y, Z; the planar psi is -RY).
def _m3(a, b, d, L, EA, GJ, EIy, EIz, rhoA, rhoIp, roll=0.0):
    return (a, b, d, L, EA, GJ, EIy, EIz, rhoA, rhoIp, roll)


_S3 = dict(EA=4.2e8, GJ=8.0e5, EIy=2.1e6, EIz=1.0e6, rhoA=15.7, rhoIp=0.05)

SPATIAL_CASES = {
    # one member along (1, 2, 3), rolled 30 degrees: four uncoupled closed forms
    "skew_cantilever": dict(
        nodes={"a": {}, "b": {}},
        members=[_m3("a", "b", (1, 2, 3), 1.0, 100.0, 3.0, 1.0, 2.0, 1.0, 0.05, 30.0)],
        supports={"a": "clamped"}, rigid=0),
    # clamped a; a->b along X, b->c along Y (rolled 25 degrees), b->d along (0, 1, 1);
    # anisotropic sections, point masses, an axis-aligned anisotropic inertia at c
    "tripod": dict(
        nodes={"a": {}, "b": dict(mass=0.3), "d": {},
               "c": dict(mass=0.5, inertia=(0.01, 0.02, 0.05))},
        members=[_m3("a", "b", (1, 0, 0), 1.0, 100.0, 0.8, 1.0, 1.5, 1.0, 0.02),
                 _m3("b", "c", (0, 1, 0), 0.8, 100.0, 0.8, 1.0, 1.5, 1.0, 0.02, 25.0),
                 _m3("b", "d", (0, 1, 1), 0.5, 100.0, 0.8, 2.0, 1.0, 1.0, 0.02)],
        supports={"a": "clamped"}, rigid=0),
    # the two-bay portal in the X-Z plane as a space frame (out-of-plane EIz = 1e6,
    # GJ = 8e5, rhoIp = 0.05); its in-plane modes are those of two_bay_portal
    "portal_3d": dict(
        nodes={n: {} for n in ("base0", "base1", "base2", "top0", "top1", "top2")},
        members=[_m3(f"base{i}", f"top{i}", (0, 0, 1), 3.0, *_S3.values()) for i in range(3)]
        + [_m3(f"top{i}", f"top{i + 1}", (1, 0, 0), 4.0, *_S3.values()) for i in range(2)],
        supports={"base0": "clamped", "base1": "clamped", "base2": "clamped"}, rigid=0),
    # the spacecraft in the X-Z plane in space: hub inertia 1.5 about Y (the planar one),
    # 1.0 about X and 2.0 about Z; arms GJ = 1, rhoIp = 0.02, EIz = 2 (out of plane); free
    "tri_spacecraft_3d": dict(
        nodes={"hub": dict(mass=3.0, inertia=(1.0, 1.5, 2.0)), "a": {}, "b": {}, "c": {}},
        members=[_m3("hub", x, d, 1.0, 100.0, 1.0, 1.0, 2.0, 1.0, 0.02)
                 for x, d in (("a", (1, 0, 0)),
                              ("b", ("-0.5", "0", "0.8660254037844386467637231707529361834714")),
                              ("c", ("-0.5", "0", "-0.8660254037844386467637231707529361834714")))],
        supports={}, rigid=6),
}


def spatial_case(name):
    """A deep copy of the structure ``name`` of :data:`SPATIAL_CASES`."""
    return copy.deepcopy(SPATIAL_CASES[name])
