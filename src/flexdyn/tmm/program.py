r"""A chain as a program of primitive operations, and the chain-level sweeps on it.

A :class:`Program` is what a model compiles to: the state kind, the two boundary
conditions, the operations (:mod:`flexdyn.tmm.ops`) from left to right and, for every
station of the model, the node (position between operations) where it lies. Nothing
here knows about element classes.

Computational form (built in :mod:`flexdyn.tmm.forms`). For a band of frequencies
(``|s|^2`` within a factor of four) the program is re-expressed so that every sweep step is
well conditioned:

* runs of *short* consecutive members (phase below one) become one :class:`Group`, whose
  dynamic stiffness comes from the product of their exact transfer matrices (near the
  identity, so accurate) and which provably has no clamped-clamped frequency below the
  band (``J0 = 0``, :meth:`BendingField.group_bound`): a chain of many short stiff
  members in stiffness form would lose about ``(L/h)^4`` ulps;
* a count whose sign was not certain is re-evaluated with the meeting node at another
  fraction of the member (``level = 1``), then with every long member cut into pieces
  below its first clamped-clamped frequency (``level = 2``), so no member matrix is near
  a pole, then with every run of short members grouped from a shifted start
  (``level = 3``: its first group closed early), so that no pivot falls on a station
  where the chain on the sweep's side, held there, has a natural frequency next to the
  one sought (a near-singular pivot amid the sweep, whose error bound the later steps
  amplify: in a uniform cantilever of 400 pieces the clamped end's first 80 pieces, held
  at station 80, have a natural frequency within about 1e-6 of the 23rd mode);
* the two sweeps (from the left end and, on the mirrored program, from the right end)
  meet at a node inside the longest member, at its golden section, so the last pivot is
  not an end's condensed stiffness (whose poles crowd the high frequencies).

Certified counts (:func:`count_below` with ``certify=True``) carry rounding-error
bounds through every step (:mod:`flexdyn.tmm.bounds`); a count is *certain* when every
pivot's inertia and every member count is certain under its bound. An uncertain count
is re-evaluated once in the refined form; if it is still uncertain it is reported so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from flexdyn.tmm.bounds import gamma
from flexdyn.tmm.forms import (GOLDEN, SPLITS, Group, _meeting_split, _mirror, _plan_for,  # noqa: F401
                               _split_for, computational, form_plan, meeting_split)
from flexdyn.tmm.groups import GroupTransfers
from flexdyn.tmm.kinds import Kind, kind_of
from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.ops import Uniform
from flexdyn.tmm.short_parallel import with_short_parallels
from flexdyn.tmm.small import cmul, inv2, mul
from flexdyn.tmm.sweep import SweepState

__all__ = ["Program", "Group", "count_below", "count_and_value", "characteristic",
           "entire_characteristic", "station_states", "solve", "rigid_modes_of", "sweep_to",
           "GOLDEN", "rigid_rotation_inertia", "geometry"]

@dataclass(frozen=True, eq=False)
class Program:
    """Operations of a chain, left to right, and where its stations are.

    Attributes
    ----------
    kind : Kind
    left, right : str
        Boundary conditions.
    ops : tuple of Op
    nodes : tuple of int
        ``nodes[k]``: number of operations before station ``k`` (station 0 is node 0,
        the right end is node ``len(ops)``).
    """

    kind: Kind
    left: str
    right: str
    ops: tuple
    nodes: tuple

    @property
    def n_ops(self) -> int:
        return len(self.ops)

    @cached_property
    def damped(self) -> bool:
        return any(op.damped for op in self.ops)

    def mirrored(self) -> "Program":
        """The program seen from its right end (station ``k`` becomes ``n - k``)."""
        n = self.n_ops
        ops = tuple(op.mirrored(self.kind) for op in reversed(self.ops))
        nodes = tuple(n - k for k in reversed(self.nodes))
        return Program(self.kind, self.right, self.left, ops, nodes)

    def with_ops(self, ops, nodes=None) -> "Program":
        return Program(self.kind, self.left, self.right, tuple(ops),
                       self.nodes if nodes is None else tuple(nodes))

    def undamped(self) -> "Program":
        return self.with_ops([op.undamped() for op in self.ops])

    def rigid_body_modes(self) -> int:
        """Zero-frequency modes (rigid-body motions and mechanisms), from kinematics."""
        return rigid_modes_of(self.ops, self.kind, self.left, self.right)

    # the protocol the analyses use (shared with :class:`flexdyn.tmm.graph.GraphProgram`)
    def count_below(self, omega, **kw):
        """:func:`count_below` of this program."""
        return count_below(self, omega, **kw)

    def real_characteristic(self, omega):
        """:func:`real_characteristic` of this program."""
        return real_characteristic(self, omega)

    def count_and_value(self, omega):
        """:func:`count_and_value` of this program."""
        return count_and_value(self, omega)

    def entire_characteristic(self, lap, **kw):
        """:func:`entire_characteristic` of this program."""
        return entire_characteristic(self, lap, **kw)

    def frequency_scale(self) -> float:
        """A characteristic angular frequency (rad/s) used to scale searches."""
        L = sum(op.length for op in self.ops)
        cands = [s for op in self.ops for s in op.scale(L)]
        if not cands:
            # lumped chains: springs and masses of different operations
            k = [float(np.max(np.abs(op.P0))) for op in self.ops if getattr(op, "P0", None)
                 is not None]
            m = [float(np.max(np.abs(op.P2))) for op in self.ops if getattr(op, "P2", None)
                 is not None]
            k, m = [x for x in k if x > 0], [x for x in m if x > 0]
            if k and m:
                cands = [math.sqrt(min(k) / sum(m))]
        return float(min(cands)) if cands else 1.0


# ------------------------------------------------------------------ rigid-body modes
def rigid_modes_of(ops, kind, left, right) -> int:
    """Dimension of the zero-energy motions of ``ops`` between two boundary conditions.

    Zero-energy motions are rigid between releases: the station displacements are linear
    in the rigid motion of the first segment (``d`` parameters) and one parameter per
    released rotation without static stiffness; operations map or constrain them
    (:meth:`flexdyn.tmm.ops.Op.kinematics`). The count is the dimension of the null
    space of the constraints, with translation parameters in units of the chain's length.
    """
    kind = kind_of(kind)
    d = kind.d
    rows = []

    def fix(R):
        for r in np.atleast_2d(np.asarray(R, dtype=float)):
            rows.append(r)

    def new_parameter(X, dof):
        Xn = np.zeros((d, X.shape[1] + 1))
        Xn[:, :-1] = X
        if dof is not None:
            Xn[dof] = 0.0
            Xn[dof, -1] = 1.0
        return Xn

    X = np.eye(d)
    fix(X[list(kind.boundaries[left])])
    for op in ops:
        X = op.kinematics(kind, X, new_parameter, fix)
    fix(X[list(kind.boundaries[right])])
    npar = X.shape[1]
    if not rows:
        return npar
    M = np.zeros((len(rows), npar))
    for k, r in enumerate(rows):
        M[k, :r.size] = r
    L = sum(op.length for op in ops) or 1.0     # a chain of point elements: unscaled
    M[:, list(kind.translations)] *= L          # translations in units of the length
    nrm = np.max(np.abs(M), axis=1)             # (a 2-norm would underflow for tiny L)
    M = M[nrm > 0] / nrm[nrm > 0, None]
    if M.size == 0:
        return npar
    sv = np.linalg.svd(M, compute_uv=False)
    rank = int(np.sum(sv > 1e-10 * max(1.0, sv[0])))
    return npar - rank


def rigid_inertia(ops, kind, motion) -> float:
    """``2 T*`` of ``ops`` carried rigidly by the motion ``motion`` (a ``(d,)`` vector of
    their left end's displacements: a unit translation gives their mass, a unit rotation
    their moment of inertia about the left end), from the operations' own terms at zero
    frequency."""
    kind = kind_of(kind)
    X = np.asarray(motion, dtype=float).reshape(kind.d, 1)
    T = 0.0
    for op in ops:
        Xb = op.kinematics(kind, X, lambda Y, _dof: Y, lambda _rows: None)
        T += op.undamped().energies(kind, 0.0, X[:, 0], Xb[:, 0])[1]
        X = Xb
    return 2.0 * T


def rigid_rotation_inertia(ops, kind, dof) -> float:
    """Moment of inertia of ``ops`` turned rigidly by a unit angle about rotation ``dof``
    at their left end (:func:`rigid_inertia`)."""
    kind = kind_of(kind)
    return rigid_inertia(ops, kind, np.eye(kind.d)[dof])


def geometry(prog):
    """Per node: position (3,) and local frame ``Rg`` (3, 3; columns = local axes), global.

    Positions advance along the local x axis by each operation's length; maps that turn
    the axes (``rotation3``) turn the frame.
    """
    p = np.zeros(3)
    Rg = np.eye(3)
    out = [(p.copy(), Rg.copy())]
    for op in prog.ops:
        p = p + Rg[:, 0] * op.length
        r3 = getattr(op, "rotation3", None)
        if r3 is not None:
            Rg = Rg @ np.asarray(r3).T
        out.append((p.copy(), Rg.copy()))
    return out


# ------------------------------------------------------------------------------ sweeps
def sweep_to(prog, lap, *, stop=None, count=False, loads=None, nrhs=0, record=False,
             ops=False, bound=False, poles=None, ahead=None):
    """Sweep from the left end through operations ``0..stop-1`` (all if ``None``).

    Returns the state at node ``stop`` (before its own load), or with ``record`` the list
    of states at nodes ``0..stop``. With ``ops`` the state keeps its eliminations for
    :meth:`SweepState.back_substitute`. ``ahead(k)``: the group products computed ahead
    (:class:`flexdyn.tmm.groups.GroupTransfers`; by default for this sweep alone).
    """
    n = prog.n_ops
    stop = n if stop is None else stop
    state = SweepState(lap, prog.left, count=count, nrhs=nrhs, record=ops, kind=prog.kind,
                       bound=bound, poles=poles)
    states = []
    if ahead is None and lap.n and any(isinstance(op, Group) for op in prog.ops[:stop]):
        ahead = GroupTransfers([(prog.ops, stop)], lap, bound=bound).view(0)
    for k in range(0, stop + 1):
        if k > 0:
            pre = ahead(k - 1) if ahead is not None else None
            if pre is not None:
                prog.ops[k - 1].apply(state, lap, transfer=pre)
            else:
                prog.ops[k - 1].apply(state, lap)
        state.mark(k)
        if record:
            states.append(state.copy())
        if loads and k in loads and k < stop:
            state.add_load(loads[k])
    return states if record else state


def _intersection(left, right):
    """Coordinates of the meeting node seen from both sides: u = GL AL x = GR AR x."""
    return _intersection_of(left.G.tobytes(), left.G.shape, right.G.tobytes(), right.G.shape,
                            left.kind.name)


@lru_cache(maxsize=256)
def _intersection_of(gl, gl_shape, gr, gr_shape, kind):
    GL = np.frombuffer(gl).reshape(gl_shape)
    GR = kind_of(kind).Q @ np.frombuffer(gr).reshape(gr_shape)
    nL = GL.shape[1]
    Mt = np.hstack([GL, -GR])
    if Mt.shape[1]:
        _, sv, vt = np.linalg.svd(Mt)
        N = vt[int(np.sum(sv > 1e-12)):].T
    else:
        N = np.zeros((0, 0))
    return N[:nL], N[nL:]


def _bands(s2abs):
    """Band index of each ``|s|^2`` (factor-four bands) and the band's upper edge."""
    with np.errstate(divide="ignore"):
        b = np.floor(np.log(np.maximum(s2abs, 1e-300)) / np.log(4.0)).astype(int)
    b = np.where(s2abs > 0, b, -10**6)
    return b


def _edge(b):
    return 0.0 if b <= -10**6 else 4.0 ** (b + 1)


@lru_cache(maxsize=512)
def kernel_plan(prog, s2max, level):
    """The compiled kernel's description of the band's computational form, or ``None``
    when the kernel does not cover it (see :mod:`flexdyn.tmm.kernel`)."""
    from flexdyn.tmm import kernel

    comp, mirror, m, _ = _split_for(prog, s2max, level)
    if not kernel.enabled(comp.n_ops):
        return None
    try:
        encl, encr = kernel.encode(comp), kernel.encode(mirror)
    except kernel.Unsupported:
        return None
    if _ends_full(comp.ops[:m]) and _ends_full(mirror.ops[:comp.n_ops - m]):
        d = prog.kind.d             # both sweeps end in the station's displacements
        AL, AR = _intersection_of(np.eye(d).tobytes(), (d, d), np.eye(d).tobytes(), (d, d),
                                  prog.kind.name)
    else:
        lap = Laplace.from_omega(np.array([math.sqrt(max(s2max, 1e-300)) * 0.7]))
        with np.errstate(all="ignore"):
            left = sweep_to(comp, lap, stop=m)
            right = sweep_to(mirror, lap, stop=comp.n_ops - m)
        AL, AR = _intersection(left, right)
    K = prog.kind
    rows = lambda side: np.array(K.boundary_rows(side), dtype=float).reshape(-1, K.d)  # noqa
    return (K.d, encl, encr, m, comp.n_ops - m, rows(comp.left), rows(mirror.left),
            np.ascontiguousarray(AL), np.ascontiguousarray(AR))


def _ends_full(ops) -> bool:
    """Whether a sweep over ``ops`` ends with ``G = I`` whatever its start: point
    stiffnesses and members (without rigidly carried DOFs) only, at least one member
    (a member leaves the station's displacements as the coordinates)."""
    from flexdyn.tmm.ops import Point

    return any(op.is_member for op in ops) and all(
        (type(op) is Point) or (isinstance(op, (Uniform, Group)) and not (
            op.members[0].rigid if isinstance(op, Group) else op.rigid)) for op in ops)


def _meet(prog, lap, *, count, bound=False, level=0, s2max=None, poles=None):
    """Both sweeps to the meeting node of the band's computational form, combined."""
    comp, mirror, m, _ = _split_for(prog, s2max, level)
    n = comp.n_ops
    ahead = GroupTransfers([(comp.ops, m), (mirror.ops, n - m)], lap, bound=bound) \
        if lap.n else None          # one batch for the groups of both sweeps
    left = sweep_to(comp, lap, stop=m, count=count, bound=bound, poles=poles,
                    ahead=ahead.view(0) if ahead else None)
    right = sweep_to(mirror, lap, stop=n - m, count=count, bound=bound, poles=poles,
                     ahead=ahead.view(1) if ahead else None)
    AL, AR = _intersection(left, right)
    final = AL.T @ left.K @ AL + AR.T @ right.K @ AR
    total = left.copy()
    total.count = left.count + right.count if count else None
    total.certain = left.certain & right.certain
    total.ratio = np.maximum(left.ratio, right.ratio)
    total.logdet = left.logdet + right.logdet
    total.phase = left.phase * right.phase
    total.pole_logdet = left.pole_logdet + right.pole_logdet
    total.pole_phase = left.pole_phase * right.pole_phase
    if bound:
        aL, aR = np.abs(AL), np.abs(AR)
        EF = left.err.exact(AL.T, AL) + right.err.exact(AR.T, AR) + \
            gamma(AL.shape[0] + 2) * (aL.T @ np.abs(left.K) @ aL + aR.T @ np.abs(right.K) @ aR)
        total._account(final, np.maximum(EF, np.swapaxes(EF, -1, -2)))
    else:
        total._pivot(final)
    total.K = final[:, :0, :0]
    total.G = np.zeros((prog.kind.d, 0))
    return total


def _by_band(prog, lap, fn, level=0):
    """Apply ``fn(sub_lap, s2max, index)`` per frequency band of ``lap``.

    Bands whose computational forms are the same (:func:`form_plan`: the same decisions,
    hence the same program object) are swept together. (A form with finer groups would
    serve lower bands too -- its groups are short and without clamped-clamped frequencies
    there -- but its extra steps cost the last digits of low modes.)
    """
    s2abs = np.abs(lap.s2) if lap.n else np.zeros(0)
    bands = _bands(s2abs)
    merged = {}             # plan -> [edge, [bands]]
    for b in sorted(set(bands.tolist()), reverse=True):   # (np.unique imports numpy.ma)
        edge = _edge(int(b))
        merged.setdefault(_plan_for(prog, edge, level), [edge, []])[1].append(b)
    for edge, bs in merged.values():
        idx = np.flatnonzero(bands == bs[0])
        if len(bs) > 1:
            idx = np.flatnonzero(np.any(bands[:, None] == np.array(bs)[None, :], axis=1))
        fn(lap.take(idx), edge, idx)


def count_below(prog, omega, *, certify=False, ratio=False, reevaluate=True):
    """Wittrick-Williams count: number of natural frequencies strictly below each ``omega``.

    With ``certify`` also return, per ``omega``, whether the count is certain (every
    pivot's sign certain under its rounding-error bound, after one re-evaluation in the
    refined form for those that were not); with ``ratio`` also the largest ratio of a
    pivot's error margin to its smallest eigenvalue (above one: not certain). Without
    ``certify``, a point where a pivot is exactly singular (the count is then undefined)
    is re-evaluated a few ulps away. ``reevaluate=False`` skips the re-evaluation of
    uncertain counts (a cheap screen: what it calls certain is certain).
    """
    omega = np.asarray(omega, dtype=float)
    out = np.zeros(omega.shape, dtype=np.int64)
    ok = np.ones(omega.shape, dtype=bool)
    rat = np.zeros(omega.shape)
    lap = Laplace.from_omega(omega)
    # short parallel elements by their transfer matrices, where their branches' stiffness
    # form would cancel (:mod:`flexdyn.tmm.short_parallel`)
    base = with_short_parallels(prog) or prog

    def run(sub, s2max, idx, level=0):
        if level >= 2 and _plan_for(base, s2max, level) == _plan_for(base, s2max, level - 1):
            return None         # the same form as the level before (nothing to cut or shift)
        plan = kernel_plan(base, s2max, level) if not base.damped else None
        if plan is not None:
            from flexdyn.tmm.kernel import count_batch

            with np.errstate(all="ignore"):
                c, okk, r, _, fl = count_batch(plan, sub.s.imag, bound=certify)
            good = np.isfinite(fl)
            out[idx] = c
            ok[idx] = okk & good
            rat[idx] = np.where(good, r, np.inf)
            return good
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            st = _meet(base, sub, count=True, bound=certify, level=level, s2max=s2max)
        good = np.isfinite(st.logdet)
        out[idx] = st.count
        ok[idx] = st.certain & good
        rat[idx] = np.where(good, st.ratio, np.inf)
        return good

    def band(sub, s2max, idx):
        good = run(sub, s2max, idx)
        if certify:
            # re-evaluate what is not certain in better-conditioned forms (each point in
            # its own band's); keep the best
            for level in ((1, 2, 3) if reevaluate else ()):
                redo = idx[~ok[idx]]
                if not redo.size:
                    break
                old = (out[redo].copy(), rat[redo].copy())
                _by_band(base, lap.take(redo),
                         lambda sub2, e2, i2: run(sub2, e2, redo[i2], level=level), level)
                worse = ~ok[redo] & (rat[redo] > old[1])
                out[redo[worse]], rat[redo[worse]] = old[0][worse], old[1][worse]
            return
        bad = ~good
        nudge = 1.0
        while np.any(bad) and nudge < 1e6:
            nudge *= 4.0
            j = np.flatnonzero(bad)
            w = sub.s[j].imag * (1.0 + nudge * np.finfo(float).eps)
            sub2 = Laplace.from_omega(w)
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                st = _meet(base, sub2, count=True, s2max=s2max)
            out[idx[j]] = st.count
            bad[j] = ~np.isfinite(st.logdet)

    _by_band(base, lap, band)
    if certify:
        return (out, ok, rat) if ratio else (out, ok)
    return out


def real_characteristic(prog, omega):
    """``(sign, log|F|)`` of the entire characteristic function on the undamped path at
    ``omega`` (the compiled kernel where it applies, else :func:`entire_characteristic`)."""
    omega = np.asarray(omega, dtype=float)
    sg = np.ones(omega.shape)
    la = np.zeros(omega.shape)
    lap = Laplace.from_omega(omega)
    base = with_short_parallels(prog) or prog

    def band(sub, s2max, idx):
        plan = kernel_plan(base, s2max, 0) if not base.damped else None
        if plan is not None:
            from flexdyn.tmm.kernel import count_batch

            with np.errstate(all="ignore"):
                _, _, _, fs, fl = count_batch(plan, sub.s.imag, bound=False)
            sg[idx], la[idx] = fs, fl
            return
        ph, lg = entire_characteristic(base, sub, s2max=s2max)
        sg[idx], la[idx] = np.real(ph), lg

    _by_band(base, lap, band)
    return sg, la


def count_and_value(prog, omega):
    """The count (uncertified, as :func:`count_below`) and ``(sign, log|F|)`` of the entire
    characteristic function (as :func:`real_characteristic`) at every ``omega``, from one
    sweep each: ``(count, sign, log|F|)``. A point where a pivot is exactly singular has
    ``F = 0`` there (sign 0) and its count is taken a few ulps away."""
    omega = np.asarray(omega, dtype=float)
    cnt = np.zeros(omega.shape, dtype=np.int64)
    sg = np.ones(omega.shape)
    la = np.zeros(omega.shape)
    lap = Laplace.from_omega(omega)
    base = with_short_parallels(prog) or prog

    def band(sub, s2max, idx):
        plan = kernel_plan(base, s2max, 0) if not base.damped else None
        if plan is not None:
            from flexdyn.tmm.kernel import count_batch

            with np.errstate(all="ignore"):
                c, _, _, fs, fl = count_batch(plan, sub.s.imag, bound=False)
            cnt[idx], sg[idx], la[idx] = c, fs, fl
            return
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            st = _meet(base, sub, count=True, s2max=s2max, poles=True)
            ph, lg = entire_value(st, base.ops, sub)
        cnt[idx], sg[idx], la[idx] = st.count, np.real(ph), lg

    _by_band(base, lap, band)
    bad = ~np.isfinite(la)
    if np.any(bad):
        sg[bad], la[bad] = 0.0, -np.inf
        cnt[bad] = count_below(prog, omega[bad])
    return cnt, sg, la


def characteristic(prog, lap: Laplace, *, level=0):
    """``(phase, log|det|)`` of the chain's global dynamic stiffness matrix at ``lap``.

    The determinant has the system's eigenvalues as zeros and the members'
    clamped-clamped eigenvalues as poles. On the real path the value is real (phase
    +-1).
    """
    ph = np.ones(lap.n, dtype=lap.dtype)
    la = np.zeros(lap.n)

    def band(sub, s2max, idx):
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            st = _meet(prog, sub, count=False, level=level, s2max=s2max)
        ph[idx] = st.phase
        la[idx] = st.logdet

    _by_band(prog, lap, band, level)
    return ph, la


def entire_characteristic(prog, lap: Laplace, *, s2max: float | None = None, level=0):
    """``(phase, log|F|)`` of the entire characteristic function of the chain.

    ``F(s) = det K(s) / prod_members det D_ab(s) * prod_joints D_Z(s)``. ``det K`` (the
    global dynamic stiffness) is meromorphic: its poles are the members'
    clamped-clamped eigenvalues, where ``D_ab = -T_uf^-1`` has poles too (so dividing
    by ``det D_ab = 1 / det T_uf`` removes them and adds no zero), and the poles of the
    joints' impedances ``Z = N_Z / D_Z``. ``F`` is entire and its zeros are exactly the
    chain's eigenvalues. It does not depend on how members are split or grouped
    (``det T_uf`` of a product factors through the condensed middle block), so
    ``s2max`` (the scale of the computational form) only needs to be fixed for a
    contour (one form for every point of it, so the phase is continuous).
    """
    ph = np.ones(lap.n, dtype=lap.dtype)
    la = np.zeros(lap.n)

    def band(sub, edge, idx):
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            st = _meet(prog, sub, count=False, level=level, s2max=edge, poles=True)
            phase, logabs = entire_value(st, prog.ops, sub)
        ph[idx] = phase
        la[idx] = logabs

    if s2max is not None:
        band(lap, _edge(int(_bands(np.array([float(s2max)]))[0])), np.arange(lap.n))
    else:
        _by_band(prog, lap, band, level)
    return ph, la


def entire_value(st, ops, lap):
    """``(phase, log|F|)`` of the entire characteristic function from a finished sweep
    ``st`` (its pivots' determinant and the members' pole factors, with ``poles=True``)
    and the pole factors of the operations ``ops`` (joints' impedance denominators)."""
    logabs = st.logdet - st.pole_logdet
    phase = st.phase * np.conj(st.pole_phase)
    for op in ops:
        v = op.pole_factor(lap)
        if v is not None:
            v = v.real if lap.real else v
            a = np.abs(v)
            logabs = logabs + np.log(a)
            phase = phase * np.where(a > 0, v / np.where(a > 0, a, 1.0), 0.0)
    return phase, logabs


# -------------------------------------------------------------------- solves (forced)
def _mirror_loads(loads, n, kind):
    if not loads:
        return None
    Q = kind_of(kind).Q
    return {n - k: Q @ f for k, f in loads.items()}


def _combine(left, right, f_here, nrhs, node):
    """Solve at the meeting node; returns u (n_s, d, nrhs) and f (n_s, d, nrhs)."""
    GL = left.G
    GR = right.kind.Q @ right.G
    ns = left.K.shape[0]
    dtype = np.result_type(left.K, right.K)
    AL, AR = _intersection(left, right)
    m = AL.shape[1]
    d = left.d
    W = GL @ AL if m else np.zeros((d, 0))
    fj = f_here
    if m:
        Kw = cmul(AL.T, left.K, AL) + cmul(AR.T, right.K, AR)
        rw = None
        for A, r in ((AL, left.r), (AR, right.r), (W, fj)):
            if r is not None:
                term = cmul(A.T, r)
                rw = term if rw is None else rw + term
        if rw is None:
            rw = np.zeros((ns, m, nrhs), dtype)
        x = mul(inv2(Kw), rw) if m == 2 else np.linalg.solve(Kw, rw)
    else:
        x = np.zeros((ns, 0, nrhs), dtype)
    u = cmul(W, x)
    gL = mul(left.K, cmul(AL, x))      # generalized force applied on the left part
    if left.r is not None:
        gL = gL - left.r
    gR = mul(right.K, cmul(AR, x))     # ... on the right part (left end)
    if right.r is not None:
        gR = gR - right.r
    # f_L (internal force left of the junction) from G_L^T f_L = g_L and
    # G_R^T (f_j - f_L) = g_R
    A = np.vstack([GL.T, GR.T])
    rhs = np.concatenate([gL, (cmul(GR.T, fj) if fj is not None else 0.0) - gR], axis=1)
    if A.shape[0] and np.linalg.matrix_rank(A, tol=1e-12) == d:
        p = cmul(np.linalg.pinv(A), rhs)
    else:
        p = np.full((ns, d, nrhs), np.nan, dtype=dtype)
        if A.shape[0]:
            # determined combinations only; report the rest as undetermined (NaN)
            _, sv, vt = np.linalg.svd(A)
            rk = int(np.sum(sv > 1e-12))
            full = cmul(np.linalg.pinv(A), rhs)
            for comp in range(d):
                e = np.zeros(d)
                e[comp] = 1.0
                if np.linalg.norm(e - vt[:rk].T @ (vt[:rk] @ e)) < 1e-9:
                    p[:, comp] = full[:, comp]
    if node == 0 and fj is not None:
        p = p - fj                     # report the state inside the structure
    return u, p


def station_states(prog, lap: Laplace, *, loads: dict | None, nrhs: int, stations):
    """Exact displacements and forces at the given stations under harmonic loads.

    Parameters
    ----------
    prog : Program
    lap : Laplace
        Batch of ``n_s`` values of ``s``.
    loads : dict {station: ndarray (n_s, d, nrhs)}
        Applied generalized forces at stations.
    nrhs : int
        Number of load cases.
    stations : sequence of int

    Returns
    -------
    dict {station: (u, f)}
        ``u`` and ``f`` (internal force on the left side of the junction, inside the
        structure at station 0), each of shape ``(n_s, d, nrhs)``. A quantity that the
        model leaves undetermined (e.g. the reaction between two supports at one station)
        is NaN.
    """
    n = prog.n_ops
    stations = sorted(set(int(s) for s in stations))
    node_loads = {prog.nodes[k]: v for k, v in loads.items()} if loads else None
    out = {}
    mirror = prog.mirrored()
    mloads = _mirror_loads(node_loads, n, prog.kind)
    nodes = [prog.nodes[j] for j in stations]
    if len(stations) == 1:
        j, node = stations[0], nodes[0]
        left = sweep_to(prog, lap, stop=node, loads=node_loads, nrhs=nrhs)
        right = sweep_to(mirror, lap, stop=n - node, loads=mloads, nrhs=nrhs)
        out[j] = _combine(left, right, node_loads.get(node) if node_loads else None, nrhs,
                          node)
        return out
    lefts = sweep_to(prog, lap, stop=max(nodes), loads=node_loads, nrhs=nrhs, record=True)
    rights = sweep_to(mirror, lap, stop=n - min(nodes), loads=mloads, nrhs=nrhs, record=True)
    for j, node in zip(stations, nodes):
        out[j] = _combine(lefts[node], rights[n - node],
                          node_loads.get(node) if node_loads else None, nrhs, node)
    return out


# --------------------------------------------------------------------------- full solve
def _node_forces(prog, lap, u, loads, nrhs):
    """Internal forces at every node (left side of each junction; inside at node 0)."""
    kind = prog.kind
    n = prog.n_ops
    d = kind.d
    ns = lap.n
    zero = np.zeros((ns, d, nrhs), dtype=u[0].dtype)
    load = {k: (loads[k] if loads and k in loads else zero) for k in range(n + 1)}
    f = [None] * (n + 1)        # left side of junction k
    for k, op in enumerate(prog.ops, start=1):
        D = _two_port_of(op, lap, kind)
        if D is not None:
            pa = mul(D[:, :d, :d], u[k - 1]) + mul(D[:, :d, d:], u[k])
            pb = mul(D[:, d:, :d], u[k - 1]) + mul(D[:, d:, d:], u[k])
            f[k] = pb
            if f[k - 1] is None:
                f[k - 1] = -pa + load[k - 1]
    if f[0] is None and prog.left == "free":
        f[0] = load[0].copy()
    changed = True
    while changed:
        changed = False
        for k, op in enumerate(prog.ops, start=1):
            if _two_port_of(op, lap, kind) is not None:
                continue
            fm = _force_map(op, lap, kind)
            if fm is None:
                continue
            A, B = fm
            if f[k] is None and f[k - 1] is not None:
                after = f[k - 1] - load[k - 1]
                f[k] = mul(A, u[k - 1]) + mul(B, after)
                changed = True
            elif f[k - 1] is None and f[k] is not None:
                f[k - 1] = mul(np.linalg.inv(B), f[k] - mul(A, u[k - 1])) + load[k - 1]
                changed = True
        if f[n] is None and prog.right == "free" and not changed:
            f[n] = load[n].copy()      # right free end: internal force equals the load
            changed = True
        if f[0] is None and prog.left == "free" and not changed:
            f[0] = load[0].copy()
            changed = True
    nan = np.full((ns, d, nrhs), np.nan, dtype=u[0].dtype)
    out = [x if x is not None else nan for x in f]
    # components fixed by the boundary conditions are exact: use them (a force is known
    # wherever its displacement is free)
    for node, side in ((0, prog.left), (n, prog.right)):
        fixed = kind.boundaries[side]
        for comp in (c for c in range(d) if c not in fixed):
            out[node] = out[node].copy()
            out[node][:, comp] = load[node][:, comp] if node == n else 0.0
    out[0] = out[0] - load[0]            # node 0 reports the inside state
    return out


def _two_port_of(op, lap, kind):
    """Dynamic stiffness over ``[u_a; u_b]`` of distributed operations (else ``None``)."""
    if not op.is_member:
        return None
    return op.dynamic(lap, kind) if not isinstance(op, Group) else _group_dynamic(op, lap, kind)


def _group_dynamic(g, lap, kind):
    d = kind.d
    el = g.elastic
    De = g.stiffness(lap)
    D = np.zeros((lap.n, 2 * d, 2 * d), dtype=De.dtype)
    idx = list(el) + [d + i for i in el]
    r, c = np.ix_(idx, idx)
    D[:, r, c] = De
    for m in g.members:
        for i, mm in zip(m.rigid, m.rigid_inertia):
            D[:, i, i] += mm * lap.s2
    return D


def _force_map(op, lap, kind):
    """``(A, B)`` with ``f_b = A u_a + B f_a`` across a point operation, or ``None``."""
    from flexdyn.tmm.ops import Constrain, NoTransfer, Release

    d = kind.d
    if isinstance(op, Constrain):
        return None
    if isinstance(op, Release):
        I = np.broadcast_to(np.eye(d), (lap.n, d, d))
        return np.zeros((lap.n, d, d), dtype=lap.dtype), I
    try:
        T = op.transfer(lap, kind)
    except NoTransfer:
        return None
    return T[:, d:, :d], T[:, d:, d:]


def solve(prog, lap: Laplace, *, loads: dict | None, nrhs: int, modes: int = 0):
    """Exact displacements and forces at every node of the program.

    Two sweeps from the ends meet at an interior node (:func:`meeting_split`); the
    solution there is propagated back along both sweeps (block back-substitution).

    Parameters
    ----------
    prog : Program
    lap : Laplace
    loads : dict {node: ndarray (n_s, d, nrhs)} or None
        Applied generalized forces at nodes.
    nrhs : int
        Number of load cases.
    modes : int
        If positive, solve the *homogeneous* problem instead (single ``s``): the
        ``modes`` null vectors of the meeting block (mode shapes at an eigenvalue).

    Returns
    -------
    u, f : lists over nodes ``0..n_ops`` of ndarrays ``(n_s, d, nrhs)``
    """
    split, m, smap = meeting_split(prog)
    n_split = split.n_ops
    sloads = {int(smap[k]): v for k, v in loads.items()} if loads else None
    mloads = _mirror_loads(sloads, n_split, prog.kind)
    nr = modes if modes else nrhs
    left = sweep_to(split, lap, stop=m, loads=sloads, nrhs=nrhs if not modes else 0, ops=True)
    right = sweep_to(split.mirrored(), lap, stop=n_split - m, loads=mloads,
                     nrhs=nrhs if not modes else 0, ops=True)
    AL, AR = _intersection(left, right)
    Kw = AL.T @ left.K @ AL + AR.T @ right.K @ AR
    mw = Kw.shape[-1]
    if modes:
        if mw < modes:
            raise ValueError("the meeting node cannot represent the requested modes")
        if lap.real:
            vals, vecs = np.linalg.eigh(0.5 * (Kw + np.swapaxes(Kw, -1, -2)))
            order = np.argsort(np.abs(vals), axis=-1)[:, :modes]
            x = np.take_along_axis(vecs, order[:, None, :], axis=2)
        else:
            _, _, vh = np.linalg.svd(Kw)
            x = np.conj(np.swapaxes(vh[:, -modes:, :], -1, -2))
    else:
        ns = lap.n
        dtype = np.result_type(left.K, right.K)
        rL = left.r if left.r is not None else np.zeros((ns, AL.shape[0], nrhs), dtype)
        rR = right.r if right.r is not None else np.zeros((ns, AR.shape[0], nrhs), dtype)
        fj = sloads.get(m) if sloads else None
        W = left.G @ AL
        rw = AL.T @ rL + AR.T @ rR
        if fj is not None:
            rw = rw + W.T @ fj
        x = np.linalg.solve(Kw, rw) if mw else np.zeros((lap.n, 0, nrhs), dtype)
    uL = left.back_substitute(AL @ x)
    uR = right.back_substitute(AR @ x)
    u_split = [None] * (n_split + 1)
    for k, val in uL.items():
        u_split[k] = val
    for k, val in uR.items():
        u_split[n_split - k] = cmul(prog.kind.Q, val)
    f_split = _node_forces(split, lap, u_split, None if modes else sloads, nr)
    u = [u_split[int(smap[k])] for k in range(prog.n_ops + 1)]
    f = [f_split[int(smap[k])] for k in range(prog.n_ops + 1)]
    return u, f


def replace_ops(prog, fn):
    """A program with every operation replaced by ``fn(op)`` (a list of operations);
    stations move with the operations they follow."""
    new, nodes_map = [], [0]
    for op in prog.ops:
        new.extend(fn(op))
        nodes_map.append(len(new))
    return prog.with_ops(new, tuple(nodes_map[k] for k in prog.nodes)), nodes_map


__all__ += ["replace_ops", "computational", "meeting_split", "real_characteristic",
            "kernel_plan"]
