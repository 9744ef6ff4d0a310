"""OpenSees (OpenSeesPy 3.7.1.2) as a peer for planar frame graphs (tests only).

An independent finite-element code, driven from the plain structures of
:mod:`graph_cases` (conventions of :mod:`mp_graph`), sharing nothing with flexdyn:

* OpenSees's 2-D frame (``ndm=2, ndf=3``) has coordinates ``(x, y)`` and DOFs
  ``(ux, uy, rz)``, ``rz`` counterclockwise from x toward y. The structures' (X, Z, psi)
  with psi from +X toward +Z map one to one onto (x, y, rz); no sign changes.
* Every member is cut into ``per_member`` ``elasticBeamColumn`` elements (``E = 1``,
  ``A = EA``, ``Iz = EI``, ``-mass rhoA -cMass``: consistent mass, linear axial and cubic
  Hermite bending shape functions), ``geomTransf Linear``. Node point masses and rotary
  inertias go in with ``mass(node, m, m, J)``; supports with ``fix`` (clamped 1 1 1,
  pinned 1 1 0, roller_x 1 0 0 -- U fixed --, roller_z 0 1 0).
* Eigenvalues: ``eigen('-fullGenLapack', n)`` (dense generalized QZ: copes with the
  singular stiffness of free structures) for structures with rigid-body modes, the default
  ARPACK solver otherwise. The rigid-body modes (``|omega^2|`` below ``1e-8`` of the
  ``n_modes``-th positive eigenvalue) are counted and dropped. The dense solver reports the
  real parts of all generalized eigenvalues of the (numerically unsymmetric) QZ: on the
  free spacecraft (hub mass and inertia) it returns a few large NEGATIVE pairs
  (about ``-4e6`` rad^2/s^2 at 8 elements per member, spurious: the pencil is symmetric
  definite up to its rigid modes); every eigenvalue is requested and those are dropped.

The Linux wheel (``openseespylinux``) needs its own ``lib`` folder on ``LD_LIBRARY_PATH``
before the process starts, so OpenSees runs in a child process (``sys.executable``) with
that environment: the models go in as JSON on stdin, the eigenvalues come back as one JSON
line on stdout (OpenSees's own chatter, e.g. "Process 0 Terminating", is ignored).

:func:`converged_frequencies` refines 8, 16, 32, 64 elements per member and
Richardson-extrapolates each mode with the order observed on the finest three levels
(cubic Hermite bending converges as ``h^4``, the linear rod as ``h^2``; a frame mode mixes
them), reporting the estimated error.
"""

from __future__ import annotations

import functools
import importlib.util
import json
import math
import os
import subprocess
import sys
from typing import NamedTuple

_FIX = {"clamped": (1, 1, 1), "pinned": (1, 1, 0), "roller_x": (1, 0, 0),
        "roller_z": (0, 1, 0), "free": (0, 0, 0)}

_CHILD = r"""
import json, sys
import openseespy.opensees as ops
req = json.load(sys.stdin)
out = []
for m in req["models"]:
    ops.wipe()
    if m.get("ndm", 2) == 2:
        ops.model("basic", "-ndm", 2, "-ndf", 3)
    else:
        ops.model("basic", "-ndm", 3, "-ndf", 6)
    for tag, *xyz in m["nodes"]:
        ops.node(tag, *xyz)
    for tag, *mm in m["masses"]:
        ops.mass(tag, *mm)
    for tag, *ff in m["fix"]:
        ops.fix(tag, *ff)
    if m.get("ndm", 2) == 2:
        ops.geomTransf("Linear", 1)
        for tag, i, j, EA, EI, rhoA in m["elements"]:
            ops.element("elasticBeamColumn", tag, i, j, EA, 1.0, EI, 1, "-mass", rhoA, "-cMass")
    else:
        for tag, i, j, A, G, J, Iy, Iz, rhoA, vecxz in m["elements"]:
            ops.geomTransf("Linear", tag, *vecxz)
            ops.element("elasticBeamColumn", tag, i, j, A, 1.0, G, J, Iy, Iz, tag,
                        "-mass", rhoA, "-cMass")
    args = [m["solver"]] if m["solver"] else []
    out.append([float(v) for v in ops.eigen(*args, m["n"])])
ops.wipe()
sys.stdout.write("\nFLEXDYN_EIGEN " + json.dumps(out) + "\n")
sys.stdout.flush()
"""


def _lib_dir():
    spec = importlib.util.find_spec("openseespylinux")
    if spec is None or not spec.submodule_search_locations:
        return None
    return os.path.join(list(spec.submodule_search_locations)[0], "lib")


def _env():
    env = dict(os.environ)
    lib = _lib_dir()
    if lib:
        env["LD_LIBRARY_PATH"] = lib + (os.pathsep + env["LD_LIBRARY_PATH"]
                                        if env.get("LD_LIBRARY_PATH") else "")
    return env


def _run(models, timeout=600):
    p = subprocess.run([sys.executable, "-c", _CHILD], input=json.dumps({"models": models}),
                       capture_output=True, text=True, env=_env(), timeout=timeout)
    for line in p.stdout.splitlines():
        if line.startswith("FLEXDYN_EIGEN "):
            return json.loads(line[len("FLEXDYN_EIGEN "):])
    raise RuntimeError(f"OpenSees child failed (exit {p.returncode}):\n{p.stdout[-2000:]}\n"
                       f"{p.stderr[-2000:]}")


@functools.lru_cache(maxsize=1)
def why_unavailable():
    """``None`` if OpenSeesPy loads and solves a one-element model, else the reason (str)."""
    if importlib.util.find_spec("openseespy") is None:
        return "openseespy is not installed (pip install 'flexdyn[peers]')"
    if _lib_dir() is None and sys.platform.startswith("linux"):
        return "openseespylinux (the Linux wheel of openseespy) is not installed"
    try:
        model = dict(nodes=[[1, 0.0, 0.0], [2, 1.0, 0.0]], masses=[], fix=[[1, 1, 1, 1]],
                     elements=[[1, 1, 2, 1.0, 1.0, 1.0]], solver="-fullGenLapack", n=1)
        ev = _run([model], timeout=120)[0]
        if not ev or not ev[0] > 0:
            return f"OpenSees returned {ev}"
    except Exception as exc:                      # noqa: BLE001 -- any failure is a reason
        return f"OpenSees cannot run: {exc}"
    return None


def available():
    """Whether the OpenSees peer can run here (see :func:`why_unavailable` for why not)."""
    return why_unavailable() is None


def _positions(structure):
    nodes = list(structure["nodes"])
    adj = {n: [] for n in nodes}
    for a, b, th, L, *_ in structure["members"]:
        c, s = math.cos(math.radians(th)), math.sin(math.radians(th))
        adj[a].append((b, L * c, L * s))
        adj[b].append((a, -L * c, -L * s))
    origin = structure.get("origin")
    pos = {}
    for start in ([origin[0]] if origin else []) + nodes:
        if start in pos:
            continue
        pos[start] = tuple(origin[1]) if origin and start == origin[0] else (0.0, 0.0)
        stack = [start]
        while stack:
            n = stack.pop()
            for o, dx, dz in adj[n]:
                if o not in pos:
                    pos[o] = (pos[n][0] + dx, pos[n][1] + dz)
                    stack.append(o)
    return pos


def _expand(structure):
    # multi-element members (a, b, theta, [(L, EA, EI, rhoA), ...]) -> single-element members
    # through new free nodes (the same data transform as mp_graph.expand_segments)
    if all(not isinstance(m[3], (list, tuple)) for m in structure["members"]):
        return structure
    nodes, members = dict(structure["nodes"]), []
    for m in structure["members"]:
        if not isinstance(m[3], (list, tuple)):
            members.append(tuple(m))
            continue
        a, b, th, segs = m[0], m[1], m[2], list(m[3])
        names = [a] + [f"{a}->{b}#{i}" for i in range(1, len(segs))] + [b]
        for nm in names[1:-1]:
            nodes[nm] = {}
        members += [(p, q, th, *sg) for sg, p, q in zip(segs, names, names[1:])]
    return dict(structure, nodes=nodes, members=members)


def model(structure, per_member, n_eig, solver=None):
    """The OpenSees model (JSON-able dict) of ``structure`` with ``per_member`` elements each."""
    structure = _expand(structure)
    pos = _positions(structure)
    tags = {name: i + 1 for i, name in enumerate(structure["nodes"])}
    nodes = [[tags[n], float(pos[n][0]), float(pos[n][1])] for n in structure["nodes"]]
    elements = []
    nxt = len(nodes) + 1
    for a, b, th, L, EA, EI, rhoA in structure["members"]:
        c, s = math.cos(math.radians(th)), math.sin(math.radians(th))
        chain = [tags[a]]
        for k in range(1, per_member):
            x = pos[a][0] + L * c * k / per_member
            y = pos[a][1] + L * s * k / per_member
            nodes.append([nxt, x, y])
            chain.append(nxt)
            nxt += 1
        chain.append(tags[b])
        for i, j in zip(chain, chain[1:]):
            elements.append([len(elements) + 1, i, j, float(EA), float(EI), float(rhoA)])
    masses = [[tags[n], float(d.get("mass", 0.0)), float(d.get("mass", 0.0)),
               float(d.get("inertia", 0.0))]
              for n, d in structure["nodes"].items() if d.get("mass") or d.get("inertia")]
    fix = [[tags[n], *_FIX[k]] for n, k in (structure.get("supports") or {}).items()
           if any(_FIX[k])]
    return dict(nodes=nodes, masses=masses, fix=fix, elements=elements, solver=solver,
                n=int(n_eig))


def _fixed_dofs(structure):
    return sum(sum(_FIX[k]) for k in (structure.get("supports") or {}).values())


def _may_have_rigid(structure):
    # fewer than 3 fixed DOFs certainly leave rigid modes (ARPACK's shift-invert at 0 would
    # fail); then the dense solver, which also counts them
    return _fixed_dofs(structure) < 3


def _split_rigid(omega2, n_modes):
    """``(rigid count, elastic frequencies)``: ``omega^2`` below ``1e-8`` of the ``n_modes``-th
    positive one are rigid; large negative values (spurious, see the module docstring) go."""
    vals = sorted(omega2)
    pos = [v for v in vals if v > 0]
    scale = pos[min(len(pos), n_modes + 3) - 1]
    tol = 1e-8 * scale
    rigid = [v for v in vals if abs(v) <= tol]
    rest = [v for v in vals if v > tol]
    return len(rigid), [math.sqrt(v) for v in rest[:n_modes]]


def frequencies(structure, n_modes=12, per_member=16, solver=None):
    """``(n_rigid, lowest n_modes elastic frequencies in rad/s)`` of one mesh."""
    return _levels(json.dumps(structure, sort_keys=True), n_modes, (per_member,), solver)[0]


@functools.lru_cache(maxsize=None)
def _levels(key, n_modes, levels, solver):
    structure = json.loads(key)
    if solver is None:
        solver = "-fullGenLapack" if _may_have_rigid(structure) else ""
    models = []
    for n in levels:
        m = model(structure, n, n_modes, solver)
        if solver == "-fullGenLapack":          # dense: all eigenvalues cost the same
            m["n"] = 3 * len(m["nodes"]) - _fixed_dofs(structure) - 1
        models.append(m)
    res = _run(models)
    return [_split_rigid(ev, n_modes) for ev in res]


class Converged(NamedTuple):
    frequencies: list        # extrapolated (or finest) frequencies, rad/s
    errors: list             # estimated absolute errors, rad/s
    levels: dict             # {elements per member: frequencies}
    n_rigid: int             # rigid-body modes found (and dropped)


def converged_frequencies(structure, n_modes=12, levels=(8, 16, 32, 64), solver=None):
    """Mesh-converged elastic frequencies: Richardson on the finest three of ``levels``.

    Per mode, with ``d1 = f[-2] - f[-3]``, ``d2 = f[-1] - f[-2]`` and ``r = d1 / d2``: when
    ``r > 2`` (the asymptotic regime, ``r = 2^p``), ``f = f[-1] + d2 / (r - 1)`` and the error
    estimate is that correction's size plus the spread of the same extrapolation one level
    coarser; otherwise (round-off level differences or no clear order) the finest value and
    ``|d2| + |d1|`` as its error.
    """
    key = json.dumps(structure, sort_keys=True)
    return _richardson(_levels(key, n_modes, tuple(levels), solver), levels)


def _richardson(res, levels):
    rigid = {r for r, _ in res}
    if len(rigid) != 1:
        raise RuntimeError(f"rigid-body count differs between meshes: {[r for r, _ in res]}")
    f = [r[1] for r in res]
    m = min(len(x) for x in f)
    out, err = [], []
    for i in range(m):
        f1, f2, f3 = f[-3][i], f[-2][i], f[-1][i]
        d1, d2 = f2 - f1, f3 - f2
        if d2 != 0 and d1 / d2 > 2:
            r = d1 / d2
            x = f3 + d2 / (r - 1)
            e = abs(d2 / (r - 1))
            if len(f) >= 4:
                d0 = f1 - f[-4][i]
                if d1 != 0 and d0 / d1 > 2:
                    x_prev = f2 + d1 / (d0 / d1 - 1)
                    e += abs(x - x_prev)
            out.append(x)
            err.append(e + 1e-12 * abs(x))
        else:
            out.append(f3)
            err.append(abs(d2) + abs(d1) + 1e-12 * abs(f3))
    return Converged(out, err, {n: x for n, x in zip(levels, f)}, rigid.pop())


# ------------------------------------------------------------------------------ spatial
# Structures of mp_graph3d: members (a, b, direction, L, EA, GJ, EIy, EIz, rhoA, rhoIp,
# roll_deg). OpenSees's 3-D elasticBeamColumn takes (A, E, G, J, Iy, Iz) and a geomTransf
# vector in the local x-z plane: given the local z axis itself (computed here, in floats,
# from the same written convention: up = Z, or X within 1e-9 of vertical; z0 = up - (up.x)x;
# y0 = z0 x x; roll about x). Its consistent mass includes the torsional inertia as
# rhoA * J / A per length: with E = 1 (A = EA, Iy = EIy, Iz = EIz) the shear modulus is set
# to G = rhoA GJ / (EA rhoIp), so that J = GJ / G gives rhoA J / A = rhoIp. Node inertia:
# OpenSees's nodal mass is diagonal, so only inertias without ``axes`` (principal values
# about X, Y, Z) are accepted.
_FIX3 = {"clamped": ("UX", "UY", "UZ", "RX", "RY", "RZ"), "pinned": ("UX", "UY", "UZ"),
         "free": ()}
_DOF3 = ("UX", "UY", "UZ", "RX", "RY", "RZ")


def _axes3(direction, roll_deg):
    n = math.sqrt(sum(float(v) ** 2 for v in direction))
    x = [float(v) / n for v in direction]
    up = [1.0, 0.0, 0.0] if math.hypot(x[0], x[1]) < 1e-9 else [0.0, 0.0, 1.0]
    d = sum(u * v for u, v in zip(up, x))
    z0 = [u - d * v for u, v in zip(up, x)]
    nz = math.sqrt(sum(v * v for v in z0))
    z0 = [v / nz for v in z0]
    y0 = [z0[1] * x[2] - z0[2] * x[1], z0[2] * x[0] - z0[0] * x[2], z0[0] * x[1] - z0[1] * x[0]]
    r = math.radians(roll_deg)
    z = [-math.sin(r) * a + math.cos(r) * b for a, b in zip(y0, z0)]
    return x, z


def _positions3(structure):
    nodes = list(structure["nodes"])
    adj = {n: [] for n in nodes}
    for m in structure["members"]:
        a, b, d, L = m[0], m[1], m[2], m[3]
        n = math.sqrt(sum(float(v) ** 2 for v in d))
        e = [float(v) / n * L for v in d]
        adj[a].append((b, e))
        adj[b].append((a, [-v for v in e]))
    pos = {}
    for start in nodes:
        if start in pos:
            continue
        pos[start] = (0.0, 0.0, 0.0)
        stack = [start]
        while stack:
            n = stack.pop()
            for o, e in adj[n]:
                if o not in pos:
                    pos[o] = tuple(p + v for p, v in zip(pos[n], e))
                    stack.append(o)
    return pos


def model3d(structure, per_member, n_eig, solver=None):
    """The OpenSees 3-D model (JSON-able dict) of an :mod:`mp_graph3d` structure."""
    pos = _positions3(structure)
    tags = {name: i + 1 for i, name in enumerate(structure["nodes"])}
    nodes = [[tags[n], *map(float, pos[n])] for n in structure["nodes"]]
    elements = []
    nxt = len(nodes) + 1
    for m in structure["members"]:
        m = tuple(m) + ((0.0,) if len(m) == 10 else ())
        a, b, d, L, EA, GJ, EIy, EIz, rhoA, rhoIp, roll = m
        x, z = _axes3(d, roll)
        chain = [tags[a]]
        for k in range(1, per_member):
            nodes.append([nxt, *(pos[a][i] + L * x[i] * k / per_member for i in range(3))])
            chain.append(nxt)
            nxt += 1
        chain.append(tags[b])
        if not rhoIp:
            raise ValueError("the OpenSees peer needs rhoIp > 0 (its torsional mass is rhoA J/A)")
        G = rhoA * GJ / (EA * rhoIp)
        for i, j in zip(chain, chain[1:]):
            elements.append([len(elements) + 1, i, j, float(EA), float(G), float(GJ / G),
                             float(EIy), float(EIz), float(rhoA), z])
    masses = []
    for n, dct in structure["nodes"].items():
        if dct.get("axes") is not None:
            raise ValueError("the OpenSees peer takes node inertias about X, Y, Z only (no axes)")
        J = dct.get("inertia", 0.0)
        J = (J, J, J) if isinstance(J, (int, float)) else tuple(J)
        mm = float(dct.get("mass", 0.0))
        if mm or any(J):
            masses.append([tags[n], mm, mm, mm, *map(float, J)])
    fix = []
    for n, k in (structure.get("supports") or {}).items():
        fixed = _FIX3[k] if isinstance(k, str) else tuple(k)
        if fixed:
            fix.append([tags[n], *(1 if q in fixed else 0 for q in _DOF3)])
    return dict(ndm=3, nodes=nodes, masses=masses, fix=fix, elements=elements,
                solver=solver, n=int(n_eig))


def _fixed3(structure):
    return sum(len(_FIX3[k] if isinstance(k, str) else tuple(k))
               for k in (structure.get("supports") or {}).values())


@functools.lru_cache(maxsize=None)
def _levels3(key, n_modes, levels, solver):
    structure = json.loads(key)
    if solver is None:
        solver = "-fullGenLapack" if _fixed3(structure) < 6 else ""
    models = []
    for n in levels:
        m = model3d(structure, n, n_modes, solver)
        if solver == "-fullGenLapack":
            m["n"] = 6 * len(m["nodes"]) - _fixed3(structure) - 1
        models.append(m)
    return [_split_rigid(ev, n_modes) for ev in _run(models)]


def converged_frequencies3d(structure, n_modes=12, levels=(8, 16, 32, 64), solver=None):
    """:func:`converged_frequencies` for a spatial (:mod:`mp_graph3d`) structure."""
    key = json.dumps(structure, sort_keys=True)
    return _richardson(_levels3(key, n_modes, tuple(levels), solver), levels)
