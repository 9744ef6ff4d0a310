"""Independent high-precision reference for planar frame *graphs* (tests only).

Written from the field equations, sharing nothing with flexdyn (plain mpmath, 40 digits by
default). A structure is plain data::

    structure = dict(
        nodes={"hub": dict(mass=3.0, inertia=1.5), "a": {}, ...},   # every node named here
        members=[("hub", "a", theta_deg, L, EA, EI, rhoA), ...],
        supports={"base": "clamped", ...},                           # others are free
    )

Conventions
-----------
* Global axes X (right) and Z (up). Node DOFs ``(U, W, psi)``: translations along X and Z
  and the rotation ``psi``, positive from +X toward +Z (counterclockwise in a drawing with
  X right and Z up).
* A member ``(a, b, theta, L, EA, EI, rhoA)`` (or ``(a, b, theta, [(L, EA, EI, rhoA), ...])``
  for several elements end to end, see :func:`expand_segments`) runs from ``a`` to ``b`` along the
  axis ``e_x = (cos theta, sin theta)`` in (X, Z); node b sits at ``a + L e_x``. Its local
  transverse axis is ``e_z = (-sin theta, cos theta)`` (``e_x`` turned by +90 degrees), so
  the local slope ``dw/dx`` is a rotation from ``e_x`` toward ``e_z``: the same sense as
  ``psi`` for every ``theta``. Local ``u = c U + s W``, ``w = -s U + c W``, ``psi = psi``
  (``c, s = cos theta, sin theta``). Members are rigidly connected to both end nodes.
  :func:`positions` places the first node at the origin (or where ``origin=(name, (X, Z))``
  says) and checks that every closed loop closes (1e-9).
* Numbers are taken as given: a float input such as ``1.2`` is its binary value
  (``mpf(1.2)``, not ``mpf("1.2")``), so closed forms to compare with must use the same.
* A node may carry a point mass ``mass`` (both translations) and a rotary inertia
  ``inertia`` (about the out-of-plane axis).
* Supports: ``"clamped"`` fixes U, W, psi; ``"pinned"`` U, W; ``"roller_x"`` fixes the
  translation ALONG X (U = 0; W and psi free); ``"roller_z"`` fixes W (U and psi free);
  ``"free"`` (or absent) fixes nothing.

Member dynamic stiffness (exact)
--------------------------------
The end forces are the generalised forces conjugate to the end displacements (applied *to*
the member by the nodes), from the virtual-work identity of a member in harmonic motion
``exp(i omega t)``.

Rod, ``EA u'' + rhoA omega^2 u = 0``, ``k = omega sqrt(rhoA / EA)``::

    int (EA u' v' - rhoA omega^2 u v) dx = [EA u' v]_0^L
    [N1, N2] = EA k / sin(kL) [[cos kL, -1], [-1, cos kL]] [u1, u2]

Euler-Bernoulli beam, ``EI w'''' - rhoA omega^2 w = 0``, ``beta^4 = rhoA omega^2 / EI``,
``lambda = beta L``, ``c, s, C, S = cos, sin, cosh, sinh (lambda)``, ``Delta = 1 - c C``::

    int (EI w'' v'' - rhoA omega^2 w v) dx = [EI w'' v' - EI w''' v]_0^L
    forces on (w1, psi1, w2, psi2) = (EI w'''(0), -EI w''(0), -EI w'''(L), EI w''(L))

    K = EI / Delta *
        [[ b^3 (cS + sC),  b^2 sS,        -b^3 (S + s),   b^2 (C - c)  ],
         [ b^2 sS,         b (sC - cS),   -b^2 (C - c),   b (S - s)    ],
         [-b^3 (S + s),   -b^2 (C - c),    b^3 (cS + sC), -b^2 sS      ],
         [ b^2 (C - c),    b (S - s),     -b^2 sS,         b (sC - cS) ]]   (b = beta)

(``K -> 12, 6L, 4L^2, ...`` EI/L^3 as ``omega -> 0``; evaluated with about
``4 log10(1/lambda)`` extra digits for ``lambda < 1``, where ``1 - cC`` and the numerators
cancel; :func:`member_stiffness_local` is checked against ``B D^-1`` built from
``w = A cos + B sin + C cosh + D sinh`` in the self-tests.) Global member matrix ``T^T K T``, assembled by node; a node's point mass and
rotary inertia add ``-omega^2 diag(m, m, J)``; supports delete their DOFs.

Wittrick-Williams count
-----------------------
The number of natural frequencies below ``omega`` (rigid-body modes included, they sit at 0)
is ``J(omega) = J0(omega) + s{K(omega)}`` with ``s`` the number of negative eigenvalues of
the assembled ``K`` (Sylvester's inertia of a Bunch-Kaufman ``L D L^T``, 1x1 and 2x2
pivots, in mp) and ``J0`` the sum of the members' clamped-clamped counts:

* rod: the clamped-clamped frequencies are ``kL = n pi``: ``J_rod = floor(kL / pi)``;
* beam: the roots ``lambda_n`` of ``cos(lambda) cosh(lambda) = 1`` (4.7300, 7.8532, ...) lie
  one in each ``(i pi, (i+1) pi)``, ``i >= 1``, and ``f = 1 - c C`` changes sign only there
  (``f > 0`` on ``(0, lambda_1)``, ``f(i pi) = 1 - (-1)^i cosh(i pi)``). With
  ``i = floor(lambda / pi)`` the roots below ``lambda`` are the ``i - 1`` of the lower
  intervals plus one if ``lambda`` is past the root of its own interval, which is where
  ``(-1)^i f > 0``: ``J_beam = i - (1 - (-1)^i sgn f) / 2``. (Checked against the roots
  found one by one in the self-tests.)

Near a member pole the assembled ``K`` has entries of order ``1/Delta`` and the elimination
loses about ``log10(1/Delta)`` digits of the regular part; each evaluation adds that many
digits to the working precision (natural frequencies CAN sit on a member pole: a free-free
beam's roots are those of ``cos cosh = 1`` too).

Frequencies are found by bisection on ``J`` (each index separately, sharing evaluations),
so a double root is returned twice; once a bracket holds no member pole (equal ``J0`` at
its ends) and the count jumps by ``m`` across it, it is finished by Illinois regula falsi on
``side * |det K|^(1/m)`` (``side = -1`` below the root by the count, ``+1`` above), which
falls back to bisection the moment a count shows the ``m`` roots are not coincident.
The rigid-body count is the dimension of the nullspace of the static stiffness ``K(0)``
(its eigenvalues below ``1e-25 max|eig|``), not assumed; the elastic frequencies are the
roots of ``J(omega) - n_rigid``.

Relation to :mod:`mp_frame`: its corner ``+theta`` turns the next member's axis from its x
toward its z, i.e. adds ``+theta`` to ``direction_deg`` here (the self-tests check a U and
a Z frame, whose spectra differ); a frequency cannot see a global mirror, only the relative
signs of the corners.

API: :func:`frequencies`, :func:`rigid_modes`, :func:`count`, :func:`dynamic_stiffness`,
:func:`mode_shape`, :func:`positions`, :func:`case_frequencies` /
:func:`case_rigid_modes` (by name in ``graph_cases.CASES``); building blocks
:func:`rod_stiffness`, :func:`beam_stiffness`, :func:`member_stiffness_local`,
:func:`member_clamped_count`, :func:`beam_clamped_count`, :func:`ldl_inertia`,
:func:`solve_frequencies` (shared with :mod:`mp_graph3d`).
"""

from __future__ import annotations

import functools
import math

import mpmath as mp

DPS = 40

_FIXED = {"clamped": (0, 1, 2), "pinned": (0, 1), "roller_x": (0,), "roller_z": (1,),
          "free": ()}


# ---------------------------------------------------------------------------- members
def rod_stiffness(L, EA, rhoA, omega):
    """2x2 exact dynamic stiffness of a rod (or a shaft: GJ, polar mass per length), ends (1, 2)."""
    L, EA, rhoA, omega = (mp.mpf(v) for v in (L, EA, rhoA, omega))
    if omega == 0 or rhoA == 0:                  # static (or massless: quasi-static)
        return [[EA / L, -EA / L], [-EA / L, EA / L]]
    k = omega * mp.sqrt(rhoA / EA)
    kl = k * L
    f = EA * k / mp.sin(kl)
    return [[f * mp.cos(kl), -f], [-f, f * mp.cos(kl)]]


def beam_stiffness(L, EI, rhoA, omega):
    """4x4 exact dynamic stiffness of an Euler-Bernoulli beam, DOFs (w1, w1', w2, w2')."""
    L, EI, rhoA, omega = (mp.mpf(v) for v in (L, EI, rhoA, omega))
    if omega == 0:
        return [[12 * EI / L**3, 6 * EI / L**2, -12 * EI / L**3, 6 * EI / L**2],
                [6 * EI / L**2, 4 * EI / L, -6 * EI / L**2, 2 * EI / L],
                [-12 * EI / L**3, -6 * EI / L**2, 12 * EI / L**3, -6 * EI / L**2],
                [6 * EI / L**2, 2 * EI / L, -6 * EI / L**2, 4 * EI / L]]
    b = mp.sqrt(omega * mp.sqrt(rhoA / EI))
    lam = b * L
    # 1 - cC ~ lam^4 / 6 and its numerators cancel as lam -> 0: work with enough extra
    # digits that the result keeps the working precision (about 4 digits per decade)
    extra = 5 + (int(-4 * mp.log10(lam)) if lam < 1 else 0)
    with mp.extradps(extra):
        c, s, C, S = mp.cos(lam), mp.sin(lam), mp.cosh(lam), mp.sinh(lam)
        d = EI / (1 - c * C)
        k11 = d * b**3 * (c * S + s * C)
        k12 = d * b**2 * s * S
        k13 = -d * b**3 * (S + s)
        k14 = d * b**2 * (C - c)
        k22 = d * b * (s * C - c * S)
        k24 = d * b * (S - s)
    return [[+v for v in row] for row in
            [[k11, k12, k13, k14], [k12, k22, -k14, k24],
             [k13, -k14, k11, -k12], [k14, k24, -k12, k22]]]


def member_stiffness_local(L, EA, EI, rhoA, omega):
    """6x6 exact dynamic stiffness (list of lists of mpf), local DOFs (u1, w1, psi1, u2, w2, psi2)."""
    K = [[mp.mpf(0)] * 6 for _ in range(6)]
    kr = rod_stiffness(L, EA, rhoA, omega)
    kb = beam_stiffness(L, EI, rhoA, omega)
    ia, ib = (0, 3), (1, 2, 4, 5)
    for i in range(2):
        for j in range(2):
            K[ia[i]][ia[j]] = kr[i][j]
    for i in range(4):
        for j in range(4):
            K[ib[i]][ib[j]] = kb[i][j]
    return K


def rod_clamped_count(L, EA, rhoA, omega):
    """Clamped-clamped rod frequencies below ``omega``: ``floor(kL / pi)``."""
    L, EA, rhoA, omega = (mp.mpf(v) for v in (L, EA, rhoA, omega))
    return int(mp.floor(omega * mp.sqrt(rhoA / EA) * L / mp.pi)) if omega > 0 and rhoA else 0


def beam_lambda(L, EI, rhoA, omega):
    """``beta L`` with ``beta^4 = rhoA omega^2 / EI``."""
    L, EI, rhoA, omega = (mp.mpf(v) for v in (L, EI, rhoA, omega))
    return mp.sqrt(omega * mp.sqrt(rhoA / EI)) * L


def pole_closeness(L, EA, EI, rhoA, omega):
    """Smallest relative distance to a clamped-clamped pole: ``|sin kL|`` (rod, if ``EA``)
    and ``|1 - cC| / max(1, |cC|)`` (beam, if ``EI``); 1 at most."""
    q = mp.mpf(1)
    if EA and rhoA:
        q = min(q, abs(mp.sin(mp.mpf(omega) * mp.sqrt(mp.mpf(rhoA) / mp.mpf(EA)) * mp.mpf(L))))
    if EI:
        lam = beam_lambda(L, EI, rhoA, omega)
        cC = mp.cos(lam) * mp.cosh(lam)
        q = min(q, abs(1 - cC) / max(1, abs(cC)))
    return q


def digits_for(q):
    """Extra digits for a pole closeness ``q`` (see :func:`pole_closeness`)."""
    return int(-mp.log10(q)) + 1 if 0 < q < 1 else (0 if q else mp.mp.dps)


def beam_clamped_count(lam):
    """Number of roots of ``cos x cosh x = 1`` in ``(0, lam)`` (clamped-clamped EB beam)."""
    lam = mp.mpf(lam)
    i = int(mp.floor(lam / mp.pi))
    if i == 0:
        return 0
    f = 1 - mp.cos(lam) * mp.cosh(lam)
    sg = 1 if f > 0 else (-1 if f < 0 else 0)
    if sg == 0:                                   # exactly on a root: strictly below
        return i - 1
    return i - (1 - (-1) ** i * sg) // 2


def member_clamped_count(L, EA, EI, rhoA, omega):
    """J0 of one member: its clamped-clamped natural frequencies below ``omega`` (rod + beam)."""
    if mp.mpf(omega) <= 0:
        return 0
    return rod_clamped_count(L, EA, rhoA, omega) + beam_clamped_count(beam_lambda(L, EI, rhoA, omega))


# ---------------------------------------------------------------------------- geometry
def _dir(theta_deg):
    return _dir_cached(theta_deg, mp.mp.prec)


@functools.lru_cache(maxsize=None)
def _dir_cached(theta_deg, prec):
    t = mp.radians(mp.mpf(theta_deg))
    c, s = mp.cos(t), mp.sin(t)
    # exact values at multiples of 90 degrees (keeps zero entries exactly zero)
    q = mp.mpf(theta_deg) / 90
    if q == int(q):
        c, s = [(1, 0), (0, 1), (-1, 0), (0, -1)][int(q) % 4]
        c, s = mp.mpf(c), mp.mpf(s)
    return c, s


def positions(structure, tol=1e-9):
    """Node coordinates ``{name: (X, Z)}`` (floats) implied by the members; checks loops close."""
    structure = expand_segments(structure)
    nodes = list(structure["nodes"])
    origin = structure.get("origin")
    adj = {n: [] for n in nodes}
    for m in structure["members"]:
        a, b, th, L = m[0], m[1], m[2], m[3]
        c, s = math.cos(math.radians(th)), math.sin(math.radians(th))
        adj[a].append((b, L * c, L * s))
        adj[b].append((a, -L * c, -L * s))
    pos = {}
    starts = ([origin[0]] if origin else []) + nodes
    for start in starts:
        if start in pos:
            continue
        pos[start] = tuple(float(v) for v in origin[1]) if origin and start == origin[0] else (0.0, 0.0)
        stack = [start]
        while stack:
            n = stack.pop()
            for o, dx, dz in adj[n]:
                p = (pos[n][0] + dx, pos[n][1] + dz)
                if o in pos:
                    if abs(pos[o][0] - p[0]) > tol * (1 + abs(p[0])) or \
                            abs(pos[o][1] - p[1]) > tol * (1 + abs(p[1])):
                        raise ValueError(f"loop through node {o!r} does not close: {pos[o]} vs {p}")
                else:
                    pos[o] = p
                    stack.append(o)
    return pos


# ---------------------------------------------------------------------------- assembly
def expand_segments(structure):
    """The structure with every multi-element member split at internal free nodes.

    A member may be ``(a, b, theta, [(L, EA, EI, rhoA), ...])``: a straight member made of
    several elements end to end (its length is their sum); it becomes single-element members
    through new massless free nodes ``"a->b#1"``, ``"a->b#2"``, ... (the same exact
    dynamics: the internal nodes are ordinary rigid joints). Other members are kept.
    """
    if all(not isinstance(m[3], (list, tuple)) for m in structure["members"]):
        return structure
    nodes = dict(structure["nodes"])
    members = []
    for m in structure["members"]:
        if not isinstance(m[3], (list, tuple)):
            members.append(tuple(m))
            continue
        a, b, th, segs = m[0], m[1], m[2], list(m[3])
        names = [a] + [f"{a}->{b}#{i}" for i in range(1, len(segs))] + [b]
        for nm in names[1:-1]:
            nodes[nm] = {}
        for (L, EA, EI, rhoA), p, q in zip(segs, names, names[1:]):
            members.append((p, q, th, L, EA, EI, rhoA))
    out = dict(structure)
    out["nodes"], out["members"] = nodes, members
    return out


def _freeze(structure):
    structure = expand_segments(structure)
    unknown = set(structure.get("supports") or {}) - set(structure["nodes"])
    if unknown:
        raise ValueError(f"supports at unknown nodes {sorted(unknown)}")
    nodes = tuple((n, float(d.get("mass", 0.0)), float(d.get("inertia", 0.0)))
                  for n, d in structure["nodes"].items())
    members = tuple((m[0], m[1]) + tuple(float(v) for v in m[2:7]) for m in structure["members"])
    supports = tuple(sorted((structure.get("supports") or {}).items()))
    return nodes, members, supports


def _dofs(frozen):
    nodes, members, supports = frozen
    sup = dict(supports)
    for n, kind in sup.items():
        if kind not in _FIXED:
            raise ValueError(f"unknown support {kind!r} at {n!r}")
    index = {}
    labels = []
    # nodes with fewer members first: less fill-in in the elimination (labels follow)
    degree = {n: 0 for n, _, _ in nodes}
    for m in members:
        degree[m[0]] += 1
        degree[m[1]] += 1
    order = sorted(range(len(nodes)), key=lambda i: (degree[nodes[i][0]], i))
    for n, _, _ in (nodes[i] for i in order):
        for d in range(3):
            if d not in _FIXED[sup.get(n, "free")]:
                index[(n, d)] = len(labels)
                labels.append((n, ("U", "W", "psi")[d]))
    return index, labels


def _assemble(frozen, omega):
    nodes, members, _ = frozen
    index, labels = _dofs(frozen)
    n = len(labels)
    K = [[mp.mpf(0)] * n for _ in range(n)]
    w2 = mp.mpf(omega) ** 2
    for name, mass, inertia in nodes:
        for d, val in ((0, mass), (1, mass), (2, inertia)):
            if (name, d) in index and val:
                K[index[(name, d)]][index[(name, d)]] -= w2 * mp.mpf(val)
    for a, b, th, L, EA, EI, rhoA in members:
        k = member_stiffness_local(L, EA, EI, rhoA, omega)
        c, s = _dir(th)
        cc, ss, cs = c * c, s * s, c * s
        gd = [index.get((a, d)) for d in range(3)] + [index.get((b, d)) for d in range(3)]
        for I in (0, 3):
            for Jn in (0, 3):
                # node block (I, Jn) in local (u, w, psi): [[r,0,0],[0,p,q],[0,q2,t]];
                # global = R^T (.) R with u = cU + sW, w = -sU + cW
                r, p, q = k[I][Jn], k[I + 1][Jn + 1], k[I + 1][Jn + 2]
                q2, t = k[I + 2][Jn + 1], k[I + 2][Jn + 2]
                blk = ((cc * r + ss * p, cs * (r - p), -s * q),
                       (cs * (r - p), ss * r + cc * p, c * q),
                       (-s * q2, c * q2, t))
                for i in range(3):
                    gi = gd[I + i]
                    if gi is None:
                        continue
                    row = K[gi]
                    for j in range(3):
                        gj = gd[Jn + j]
                        if gj is not None:
                            row[gj] += blk[i][j]
    return K, labels


def dynamic_stiffness(structure, omega, dps=DPS):
    """Assembled exact dynamic stiffness at ``omega``: (mp.matrix, DOF labels ``(node, 'U'|'W'|'psi')``)."""
    with mp.workdps(dps):
        K, labels = _assemble(_freeze(structure), omega)
        return mp.matrix(K), labels


def negative_eigenvalues(A):
    """Number of negative eigenvalues of a symmetric matrix (list of lists), Bunch-Kaufman LDL^T."""
    return ldl_inertia(A)[0]


def ldl_inertia(A):
    """``(negative eigenvalues, determinant)`` of a symmetric matrix by Bunch-Kaufman LDL^T.

    Symmetric row-and-column swaps keep the determinant; it is the product of the 1x1 pivots
    and of the 2x2 pivots' determinants.
    """
    A = [row[:] for row in A]
    n = len(A)
    alpha = (1 + mp.sqrt(17)) / 8
    neg = 0
    det = mp.mpf(1)
    k = 0

    def swap(i, j):
        if i == j:
            return
        A[i], A[j] = A[j], A[i]
        for row in A:
            row[i], row[j] = row[j], row[i]

    while k < n:
        akk = abs(A[k][k])
        r, lam = k, mp.mpf(0)
        for i in range(k + 1, n):
            if abs(A[i][k]) > lam:
                r, lam = i, abs(A[i][k])
        if akk == 0 and lam == 0:
            k += 1                              # zero eigenvalue of the remaining block
            det = mp.mpf(0)
            continue
        size = 1
        if akk < alpha * lam:
            sigma = max(abs(A[j][r]) for j in range(k, n) if j != r)
            if akk * sigma >= alpha * lam**2:
                pass
            elif abs(A[r][r]) >= alpha * sigma:
                swap(k, r)
            else:
                swap(k + 1, r)
                size = 2
        if size == 1:
            d = A[k][k]
            det *= d
            if d < 0:
                neg += 1
            row_k = A[k]
            nz = [j for j in range(k + 1, n) if row_k[j]]
            for i in nz:
                f = A[i][k] / d
                row_i = A[i]
                for j in nz:
                    row_i[j] -= f * row_k[j]
            k += 1
        else:
            a, b, c = A[k][k], A[k][k + 1], A[k + 1][k + 1]
            d2 = a * c - b * b
            det *= d2
            if d2 < 0:
                neg += 1
            elif d2 > 0 and a + c < 0:
                neg += 2
            # inverse of the 2x2 pivot
            ia, ib, ic = c / d2, -b / d2, a / d2
            r0, r1 = A[k], A[k + 1]
            nz = [j for j in range(k + 2, n) if r0[j] or r1[j]]
            for i in nz:
                x, y = A[i][k], A[i][k + 1]
                f1, f2 = x * ia + y * ib, x * ib + y * ic
                row_i = A[i]
                for j in nz:
                    row_i[j] -= f1 * r0[j] + f2 * r1[j]
            k += 2
    return neg, det


def _pole_digits(frozen, omega):
    """Digits lost near a member pole (0 away from the poles)."""
    return digits_for(min([pole_closeness(*m[3:7], omega) for m in frozen[1]] or [1]))


def _count_det(frozen, omega):
    """``(J, J0, det K)`` at ``omega``.

    Close to a member's clamped-clamped frequency its stiffness grows like ``1/Delta`` and the
    elimination loses ``log10(1/Delta)`` digits of the rest: those are added to the working
    precision (a natural frequency can coincide with a member pole, e.g. the free-free beam,
    whose roots are those of ``cos cosh = 1`` too).
    """
    omega = mp.mpf(omega)
    with mp.extradps(_pole_digits(frozen, omega)):
        try:
            K, _ = _assemble(frozen, omega)
        except ZeroDivisionError:                     # exactly on a member pole: nudge
            return _count_det(frozen, omega * (1 + mp.mpf(10) ** (-mp.mp.dps + 5)))
        j0 = sum(member_clamped_count(*m[3:7], omega) for m in frozen[1])
        neg, det = ldl_inertia(K)
    return j0 + neg, j0, +det


def _count(frozen, omega):
    return _count_det(frozen, omega)[0]


def count(structure, omega, dps=DPS):
    """Wittrick-Williams ``J(omega)``: natural frequencies below ``omega`` (rigid modes included)."""
    with mp.workdps(dps):
        return _count(_freeze(structure), omega)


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
    """Number of rigid-body modes: dimension of the nullspace of the static stiffness."""
    return _rigid(_freeze(structure), dps)


def _cluster(ev, a, b, k, m, rel):
    """Shrink ``[a, b]`` around ``m`` coincident roots (indices ``k .. k+m-1``), or give up.

    With no member pole in ``[a, b]`` (equal ``J0`` at both ends) ``det K`` is continuous
    there and vanishes to order ``m`` at a root of multiplicity ``m``; the count says on
    which side of the root a point lies, so ``phi = side * |det K|^(1/m)`` changes sign
    there like ``(omega - omega_0)``: Illinois regula falsi on ``phi``. Returns the final
    bracket, or ``None`` as soon as a point's count lies strictly between (the roots are
    not coincident after all: the caller bisects on).
    """
    def phi(w):
        j, _, det = ev(w)
        if j == k - 1:
            return -abs(det) ** (mp.mpf(1) / m)
        if j == k - 1 + m:
            return abs(det) ** (mp.mpf(1) / m)
        return None

    fa, fb = phi(a), phi(b)
    side = 0
    for _ in range(400):
        if b - a <= rel * b:
            return a, b
        x = (a * fb - b * fa) / (fb - fa) if fb != fa else (a + b) / 2
        if not a < x < b:
            x = (a + b) / 2
        fx = phi(x)
        if fx is None:
            return None
        if fx >= 0:
            b, fb = x, fx
            if side == -1:
                fa /= 2
            side = -1
        else:
            a, fa = x, fx
            if side == 1:
                fb /= 2
            side = 1
    return None


def solve_frequencies(count_det, n, rel):
    """The lowest ``n`` roots of a counting function (shared by the planar and spatial code).

    ``count_det(omega) -> (J, J0, det)`` with ``J`` the number of (elastic) frequencies below
    ``omega``, ``J0`` the members' pole count, ``det`` the assembled determinant. Bisection on
    ``J``, then :func:`_cluster` once a bracket has no pole; repeated roots are repeated.
    """
    memo = {}

    def ev(w):
        if w not in memo:
            memo[w] = count_det(w)
        return memo[w]

    def J(w):
        return ev(w)[0]

    hi = mp.mpf(1)
    while J(hi) < n:
        hi *= 2
    lo = hi
    while J(lo) > 0 and lo > mp.mpf(10) ** -20:
        lo /= 2
    out = []
    rel = mp.mpf(rel)
    while len(out) < n:
        k = len(out) + 1
        a = max([w for w, e in memo.items() if e[0] < k], default=lo)
        b = min(w for w, e in memo.items() if e[0] >= k)
        m = 1
        while b - a > rel * b:
            ea, eb = ev(a), ev(b)
            if ea[0] == k - 1 and ea[1] == eb[1]:
                m = eb[0] - ea[0]
                got = _cluster(ev, a, b, k, m, rel)
                if got:
                    a, b = got
                    break
                m = 1
                a = max(w for w, e in memo.items() if e[0] < k)
                b = min(w for w, e in memo.items() if e[0] >= k)
                if b - a <= rel * b:
                    break
            mid = (a + b) / 2
            if J(mid) >= k:
                b = mid
            else:
                a = mid
        out.extend([(a + b) / 2] * min(m, n - len(out)))
    return tuple(out)


@functools.lru_cache(maxsize=None)
def _frequencies(frozen, n, rel, dps):
    with mp.workdps(dps):
        nr = _rigid(frozen, dps)

        def cd(w):
            j, j0, det = _count_det(frozen, w)
            return j - nr, j0, det

        return solve_frequencies(cd, n, rel)


def frequencies(structure, n=12, rel=1e-25, dps=DPS):
    """Lowest ``n`` elastic natural frequencies (rad/s, mpf, ascending, repeated by multiplicity).

    Rigid-body modes (see :func:`rigid_modes`) are not in the list. Cached per structure.
    """
    return list(_frequencies(_freeze(structure), n, float(rel), dps))


def mode_shape(structure, omega, dps=DPS):
    """Nodal DOF vector ``{(node, dof): value}`` at a (simple) natural frequency ``omega``.

    The eigenvector of ``K(omega)`` with the smallest ``|eigenvalue|``, scaled so its largest
    component is +1. Useful to check sign conventions (psi, roller directions).
    """
    with mp.workdps(dps):
        K, labels = _assemble(_freeze(structure), omega)
        ev, Q = mp.eigsy(mp.matrix(K))
        i = min(range(len(ev)), key=lambda j: abs(ev[j]))
        v = [Q[r, i] for r in range(len(labels))]
        big = max(v, key=abs)
        return {lab: x / big for lab, x in zip(labels, v)}


def case_frequencies(name, n=12):
    """:func:`frequencies` of the structure ``name`` of ``graph_cases.CASES`` (cached)."""
    from tests.reference import graph_cases
    return frequencies(graph_cases.CASES[name], n)


def case_rigid_modes(name):
    """:func:`rigid_modes` of the structure ``name`` of ``graph_cases.CASES``."""
    from tests.reference import graph_cases
    return rigid_modes(graph_cases.CASES[name])
