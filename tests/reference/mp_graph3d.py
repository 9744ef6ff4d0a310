"""Independent high-precision reference for SPATIAL frame graphs (tests only).

The spatial counterpart of :mod:`mp_graph` (whose 1-D closed forms, Bunch-Kaufman inertia
and root finder it reuses; nothing from flexdyn). A structure is plain data::

    structure = dict(
        nodes={"hub": dict(mass=3.0, inertia=(1.0, 1.5, 2.0), axes=None), "a": {}, ...},
        members=[(a, b, (dX, dY, dZ), L, EA, GJ, EIy, EIz, rhoA, rhoIp, roll_deg), ...],
        supports={"base": "clamped"},
    )

Conventions
-----------
* Global right-handed axes X, Y, Z (Z up). Member directions may be floats, decimal
  strings or mpf (strings keep more than float accuracy: :func:`from_planar` uses them). Node DOFs ``(UX, UY, UZ, RX, RY, RZ)``:
  translations and small rotations right-handed about the global axes.
  NOTE: the planar psi of :mod:`mp_graph` (positive from +X toward +Z) is ``-RY`` here.
* Member axes: ``x = direction`` (normalised), reference up = global Z, or global X when
  ``x`` is within 1e-9 of vertical (``|x x Z| < 1e-9``); ``z0 = up - (up . x) x``
  normalised, ``y0 = z0 x x``; then ``(y, z)`` rolled by ``roll_deg`` about ``x``:
  ``y = cos r y0 + sin r z0``, ``z = -sin r y0 + cos r z0``. Local DOFs per end
  ``(u, v, w, rx, ry, rz)`` along / about ``(x, y, z)``; local = ``R`` global with the rows of
  ``R`` the unit vectors ``x, y, z``.
* Section: ``EA`` (axial), ``GJ`` (torsion, with ``rhoIp`` the polar mass moment per length),
  ``EIz`` for bending in the x-y plane (``v``, ``rz = v'``) and ``EIy`` in the x-z plane
  (``w``, ``ry = -w'``); Euler-Bernoulli (no rotary inertia of bending), ``rhoA`` per length.
  A planar member of :mod:`mp_graph` in the X-Z plane with roll 0 bends with ``EIy``.
* Node ``mass`` acts on the three translations; ``inertia`` on the rotations: a number
  (isotropic), three principal values (about the global axes unless ``axes``), or three
  principal values with ``axes`` = three orthonormal row vectors in (X, Y, Z) (floats,
  decimal strings or mpf): the tensor ``sum_i J_i a_i a_i^T``.
* Supports: ``"clamped"`` (all six), ``"pinned"`` (the three translations), ``"free"``, or
  an iterable of DOF names among ``UX UY UZ RX RY RZ``.

Member dynamic stiffness: the 12x12 is the rod (``EA, rhoA``), the shaft (``GJ, rhoIp``; the
same closed form), and two Euler-Bernoulli beams of :mod:`mp_graph` (``beam_stiffness``),
the x-z one with ``ry = -w'`` (so its rows and columns of the rotations change sign).
Wittrick-Williams: ``J0`` per member = rod + shaft + two beam clamped-clamped counts;
``J = J0 + s{K}``; rigid modes from the nullspace of the static stiffness (6 if free).
"""

from __future__ import annotations

import functools

import mpmath as mp

from tests.reference import mp_graph as G

DPS = 40

DOF_NAMES = ("UX", "UY", "UZ", "RX", "RY", "RZ")
_FIXED = {"clamped": DOF_NAMES, "pinned": DOF_NAMES[:3], "free": ()}


# ---------------------------------------------------------------------------- geometry
def member_axes(direction, roll_deg=0.0):
    """Rows ``x, y, z`` (mpf 3-vectors) of the member frame (see the module docstring)."""
    x = [mp.mpf(v) for v in direction]
    nx = mp.sqrt(mp.fsum(v * v for v in x))
    x = [v / nx for v in x]
    horiz = mp.sqrt(x[0] ** 2 + x[1] ** 2)            # |x cross Z|
    up = [mp.mpf(1), mp.mpf(0), mp.mpf(0)] if horiz < 1e-9 else [mp.mpf(0), mp.mpf(0), mp.mpf(1)]
    d = mp.fsum(u * v for u, v in zip(up, x))
    z0 = [u - d * v for u, v in zip(up, x)]
    nz = mp.sqrt(mp.fsum(v * v for v in z0))
    z0 = [v / nz for v in z0]
    y0 = [z0[1] * x[2] - z0[2] * x[1], z0[2] * x[0] - z0[0] * x[2], z0[0] * x[1] - z0[1] * x[0]]
    r = mp.radians(mp.mpf(roll_deg))
    c, s = mp.cos(r), mp.sin(r)
    y = [c * a + s * b for a, b in zip(y0, z0)]
    z = [-s * a + c * b for a, b in zip(y0, z0)]
    return [x, y, z]


def _norm_member(m):
    m = tuple(m)
    if len(m) == 10:
        m = m + (0.0,)
    a, b, d, L, EA, GJ, EIy, EIz, rhoA, rhoIp, roll = m
    # direction components may be given as decimal strings (or mpf) for more than float
    # accuracy (a float cos(90 deg) tilts a member by 6e-17 rad)
    d = tuple(v if isinstance(v, (str, mp.mpf)) else float(v) for v in d)
    return (a, b, d, float(L), float(EA), float(GJ), float(EIy),
            float(EIz), float(rhoA), float(rhoIp), float(roll))


def _inertia_tensor(node):
    J = node.get("inertia", 0.0)
    if isinstance(J, (int, float)):
        return [[mp.mpf(J) if i == j else mp.mpf(0) for j in range(3)] for i in range(3)]
    J = [mp.mpf(v) for v in J]
    axes = node.get("axes")
    if axes is None:
        return [[J[i] if i == j else mp.mpf(0) for j in range(3)] for i in range(3)]
    A = [[mp.mpf(v) for v in row] for row in axes]
    return [[mp.fsum(J[k] * A[k][i] * A[k][j] for k in range(3)) for j in range(3)]
            for i in range(3)]


def _freeze(structure):
    nodes = []
    for n, d in structure["nodes"].items():
        J = d.get("inertia", 0.0)
        J = float(J) if isinstance(J, (int, float)) else tuple(float(v) for v in J)
        axes = d.get("axes")
        axes = None if axes is None else tuple(
            tuple(v if isinstance(v, (str, mp.mpf)) else float(v) for v in r) for r in axes)
        nodes.append((n, float(d.get("mass", 0.0)), J, axes))
    members = tuple(_norm_member(m) for m in structure["members"])
    sup = []
    for n, k in sorted((structure.get("supports") or {}).items()):
        fixed = _FIXED[k] if isinstance(k, str) else tuple(k)
        bad = set(fixed) - set(DOF_NAMES)
        if bad:
            raise ValueError(f"unknown DOFs {bad} at {n!r}")
        sup.append((n, tuple(sorted(fixed, key=DOF_NAMES.index))))
    return tuple(nodes), members, tuple(sup)


def _dofs(frozen):
    nodes, members, sup = frozen
    sup = dict(sup)
    degree = {n[0]: 0 for n in nodes}
    for m in members:
        degree[m[0]] += 1
        degree[m[1]] += 1
    order = sorted(range(len(nodes)), key=lambda i: (degree[nodes[i][0]], i))
    index, labels = {}, []
    for i in order:
        n = nodes[i][0]
        for d in range(6):
            if DOF_NAMES[d] not in sup.get(n, ()):
                index[(n, d)] = len(labels)
                labels.append((n, DOF_NAMES[d]))
    return index, labels


@functools.lru_cache(maxsize=None)
def _axes_cached(direction, roll, prec):
    return member_axes(direction, roll)


def member_stiffness_local(L, EA, GJ, EIy, EIz, rhoA, rhoIp, omega):
    """12x12 local dynamic stiffness, DOFs ``(u, v, w, rx, ry, rz)`` at end 1 then end 2."""
    K = [[mp.mpf(0)] * 12 for _ in range(12)]
    parts = [((0, 6), G.rod_stiffness(L, EA, rhoA, omega)),
             ((3, 9), G.rod_stiffness(L, GJ, rhoIp, omega) if GJ else None),
             ((1, 5, 7, 11), G.beam_stiffness(L, EIz, rhoA, omega))]
    kb = G.beam_stiffness(L, EIy, rhoA, omega)
    sg = (1, -1, 1, -1)                                # (w, ry) = (w, -w')
    parts.append(((2, 4, 8, 10), [[sg[i] * sg[j] * kb[i][j] for j in range(4)]
                                  for i in range(4)]))
    for idx, k in parts:
        if k is None:
            continue
        for i, gi in enumerate(idx):
            for j, gj in enumerate(idx):
                K[gi][gj] = k[i][j]
    return K


def _assemble(frozen, omega):
    nodes, members, _ = frozen
    index, labels = _dofs(frozen)
    n = len(labels)
    K = [[mp.mpf(0)] * n for _ in range(n)]
    w2 = mp.mpf(omega) ** 2
    for name, mass, J, axes in nodes:
        for d in range(3):
            if (name, d) in index and mass:
                K[index[(name, d)]][index[(name, d)]] -= w2 * mp.mpf(mass)
        T = _inertia_tensor(dict(inertia=J, axes=axes))
        for i in range(3):
            for j in range(3):
                if T[i][j] and (name, 3 + i) in index and (name, 3 + j) in index:
                    K[index[(name, 3 + i)]][index[(name, 3 + j)]] -= w2 * T[i][j]
    for a, b, d, L, EA, GJ, EIy, EIz, rhoA, rhoIp, roll in members:
        k = member_stiffness_local(L, EA, GJ, EIy, EIz, rhoA, rhoIp, omega)
        R = _axes_cached(d, roll, mp.mp.prec)
        gd = [index.get((a, q)) for q in range(6)] + [index.get((b, q)) for q in range(6)]
        # global = T^T k T, T = blockdiag(R, R, R, R): per 3x3 block B -> R^T B R
        for I in range(4):
            for Jb in range(4):
                B = [[k[3 * I + i][3 * Jb + j] for j in range(3)] for i in range(3)]
                if not any(v for row in B for v in row):
                    continue
                BR = [[mp.fsum(B[i][p] * R[p][j] for p in range(3)) for j in range(3)]
                      for i in range(3)]
                for i in range(3):
                    gi = gd[3 * I + i]
                    if gi is None:
                        continue
                    for j in range(3):
                        gj = gd[3 * Jb + j]
                        if gj is not None:
                            K[gi][gj] += mp.fsum(R[p][i] * BR[p][j] for p in range(3))
    return K, labels


def dynamic_stiffness(structure, omega, dps=DPS):
    """Assembled spatial dynamic stiffness at ``omega``: (mp.matrix, DOF labels)."""
    with mp.workdps(dps):
        K, labels = _assemble(_freeze(structure), omega)
        return mp.matrix(K), labels


def _member_j0(m, omega):
    _, _, _, L, EA, GJ, EIy, EIz, rhoA, rhoIp, _ = m
    if mp.mpf(omega) <= 0:
        return 0
    j = G.rod_clamped_count(L, EA, rhoA, omega)
    if GJ:
        j += G.rod_clamped_count(L, GJ, rhoIp, omega)
    j += G.beam_clamped_count(G.beam_lambda(L, EIy, rhoA, omega))
    j += G.beam_clamped_count(G.beam_lambda(L, EIz, rhoA, omega))
    return j


def _pole_digits(frozen, omega):
    q = mp.mpf(1)
    for m in frozen[1]:
        _, _, _, L, EA, GJ, EIy, EIz, rhoA, rhoIp, _ = m
        q = min(q, G.pole_closeness(L, EA, EIy, rhoA, omega),
                G.pole_closeness(L, 0, EIz, rhoA, omega))
        if GJ:
            q = min(q, G.pole_closeness(L, GJ, 0, rhoIp, omega))
    return G.digits_for(q)


def _count_det(frozen, omega):
    omega = mp.mpf(omega)
    with mp.extradps(_pole_digits(frozen, omega)):
        try:
            K, _ = _assemble(frozen, omega)
        except ZeroDivisionError:
            return _count_det(frozen, omega * (1 + mp.mpf(10) ** (-mp.mp.dps + 5)))
        j0 = sum(_member_j0(m, omega) for m in frozen[1])
        neg, det = G.ldl_inertia(K)
    return j0 + neg, j0, +det


def count(structure, omega, dps=DPS):
    """Wittrick-Williams ``J(omega)`` of a spatial structure (rigid modes included)."""
    with mp.workdps(dps):
        return _count_det(_freeze(structure), omega)[0]


@functools.lru_cache(maxsize=None)
def _rigid(frozen, dps):
    with mp.workdps(dps):
        K, _ = _assemble(frozen, 0)
        if not K:
            return 0
        ev = mp.eigsy(mp.matrix(K), eigvals_only=True)
        big = max(abs(e) for e in ev)
        return sum(1 for e in ev if abs(e) <= mp.mpf(10) ** (-25) * big)


def rigid_modes(structure, dps=DPS):
    """Number of rigid-body modes (nullspace of the static stiffness)."""
    return _rigid(_freeze(structure), dps)


@functools.lru_cache(maxsize=None)
def _frequencies(frozen, n, rel, dps):
    with mp.workdps(dps):
        nr = _rigid(frozen, dps)

        def cd(w):
            j, j0, det = _count_det(frozen, w)
            return j - nr, j0, det

        return G.solve_frequencies(cd, n, rel)


def frequencies(structure, n=12, rel=1e-25, dps=DPS):
    """Lowest ``n`` elastic natural frequencies (rad/s, mpf) of a spatial frame graph."""
    return list(_frequencies(_freeze(structure), n, float(rel), dps))


def from_planar(structure, EI_out=None, GJ=None, rhoIp=None, inertia_out=None, plane="XZ"):
    """A planar :mod:`mp_graph` structure placed in the X-Z (or X-Y) plane as a spatial one.

    ``plane="XZ"``: planar (X, Z, psi) -> (UX, UZ, -RY); the members bend in plane with
    ``EIy`` (local z in the plane). ``plane="XY"``: planar (X, Z, psi) -> (UX, UY, +RZ);
    the members (all horizontal, up = Z, local y in the plane) bend in plane with ``EIz``.
    Out of plane: the other bending stiffness ``EI_out`` (default ``EI``), torsion ``GJ``
    (default ``EI``) with ``rhoIp`` (default ``rhoA / 100``); node rotary inertia ``J`` about
    the plane's normal, ``inertia_out`` (default ``J``) about the two in-plane axes.
    Supports keep their in-plane meaning (roller_x fixes UX; roller_z fixes the second
    in-plane translation) and fix the three out-of-plane DOFs (clamped: all six; free:
    none). The in-plane spectrum of the result is the planar one.
    """
    if plane not in ("XZ", "XY"):
        raise ValueError(plane)
    xy = plane == "XY"
    # DOF names of planar (U, W, psi) and of the out-of-plane set
    inplane = ("UX", "UY", "RZ") if xy else ("UX", "UZ", "RY")
    outplane = ("UZ", "RX", "RY") if xy else ("UY", "RX", "RZ")
    nodes = {}
    for n, d in structure["nodes"].items():
        J = float(d.get("inertia", 0.0))
        Jo = J if inertia_out is None else float(inertia_out)
        nodes[n] = dict(mass=float(d.get("mass", 0.0)),
                        inertia=(Jo, Jo, J) if xy else (Jo, J, Jo))
    members = []
    for a, b, th, L, EA, EI, rhoA in structure["members"]:
        with mp.workdps(60):
            c, s = G._dir(th)
            c, s = mp.nstr(c, 55), mp.nstr(s, 55)      # exact at multiples of 90 degrees
        d = (c, s, "0") if xy else (c, "0", s)
        EIo = EI if EI_out is None else EI_out
        EIy, EIz = (EIo, EI) if xy else (EI, EIo)
        members.append((a, b, d, L, EA, EI if GJ is None else GJ, EIy, EIz,
                        rhoA, rhoA / 100 if rhoIp is None else rhoIp, 0.0))
    conv = {"clamped": "clamped", "pinned": inplane[:2] + outplane,
            "roller_x": inplane[:1] + outplane, "roller_z": inplane[1:2] + outplane,
            "free": ()}
    supports = {n: conv[k] for n, k in (structure.get("supports") or {}).items()}
    return dict(nodes=nodes, members=members, supports=supports)


def case_frequencies(name, n=12):
    """:func:`frequencies` of the structure ``name`` of ``graph_cases.SPATIAL_CASES`` (cached)."""
    from tests.reference import graph_cases
    return frequencies(graph_cases.SPATIAL_CASES[name], n)


def case_rigid_modes(name):
    """:func:`rigid_modes` of the structure ``name`` of ``graph_cases.SPATIAL_CASES``."""
    from tests.reference import graph_cases
    return rigid_modes(graph_cases.SPATIAL_CASES[name])
