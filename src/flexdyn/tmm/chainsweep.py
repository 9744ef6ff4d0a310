"""Chain-level sweeps: counts, characteristic determinant, and exact station states.

Loads are given per station as generalized forces ``[F, C]`` (force along +z, couple
in the sense of ``psi``) of shape ``(n_s, 2, nrhs)``, applied at the junction after
element ``k`` (station ``k``). The state reported at station ``k`` is taken on the
left side of that junction (the right end of element ``k``), except at station 0
where it is taken on the right side (the left end of element 1); so the two ends
always report the state inside the structure, including reactions.

The state at a station is found from two sweeps that meet there -- one from the
left end, one from the right end (run on the mirrored chain) -- without ever
forming a product of transfer matrices, so it is exact at any frequency.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.segments import group_short_members
from flexdyn.tmm.small import cmul, inv2, mul
from flexdyn.tmm.kinds import kind_of
from flexdyn.tmm.sweep import SweepState

__all__ = ["sweep_to", "count_below", "characteristic", "entire_characteristic",
           "station_states", "solve", "meeting_split"]


def sweep_to(chain, lap: Laplace, *, stop: int | None = None, count: bool = False,
             loads: dict | None = None, nrhs: int = 0, record: bool = False,
             ops: bool = False):
    """Sweep from the left end through elements ``1..stop`` (all if ``None``).

    Returns the state at station ``stop`` (before its own load), or with ``record``
    the list of states at stations ``0..stop``. With ``ops`` the state keeps its
    eliminations for :meth:`SweepState.back_substitute`.
    """
    n = chain.n_elements
    stop = n if stop is None else stop
    state = SweepState(lap, chain.left, count=count, nrhs=nrhs, record=ops, kind=kind_of(chain))
    states = []
    for k in range(0, stop + 1):
        if k > 0:
            state.element_index = k - 1
            chain.elements[k - 1].sweep(state, lap)
        state.mark(k)
        if record:
            states.append(state.copy())
        if loads and k in loads and k < stop:
            state.add_load(loads[k])
    return states if record else state


_GOLDEN = 0.3819660112501051


def meeting_split(chain):
    """The chain with its longest member split at the golden section, the new node,
    and the map from the original stations to the split chain's stations.

    Sweeps from both ends meet at that interior node. Ending a sweep at a free or
    clamped *end* instead would make the last pivot the end's condensed stiffness,
    whose poles (the structure with that end clamped) lie exponentially close to
    the high natural frequencies of beams, so its sign would lose digits; an
    interior node at an irrational position has no such coincidence.
    """
    best, where = -1.0, None
    for i, el in enumerate(chain.elements):
        if getattr(el, "splittable", False) and el.length > best:
            best, where = el.length, i
    n = chain.n_elements
    if where is None:
        return chain, max(1, n // 2), np.arange(n + 1)
    elements = list(chain.elements)
    elements[where:where + 1] = list(elements[where].split(_GOLDEN))
    smap = np.arange(n + 1)
    smap[where + 1:] += 1
    return chain.with_elements(elements), where + 1, smap


def _intersection(left, right):
    """Coordinates of the meeting station seen from both sides: u = GL AL x = GR AR x."""
    return _intersection_of(left.G.tobytes(), left.G.shape, right.G.tobytes(), right.G.shape,
                            left.kind.name)


@lru_cache(maxsize=256)
def _intersection_of(gl, gl_shape, gr, gr_shape, kind):
    GL = np.frombuffer(gl).reshape(gl_shape)
    GR = kind_of(kind).mirror @ np.frombuffer(gr).reshape(gr_shape)
    nL = GL.shape[1]
    Mt = np.hstack([GL, -GR])
    if Mt.shape[1]:
        _, sv, vt = np.linalg.svd(Mt)
        N = vt[int(np.sum(sv > 1e-12)):].T
    else:
        N = np.zeros((0, 0))
    return N[:nL], N[nL:]


@lru_cache(maxsize=64)
def _computational(chain, s2max, count):
    """Meeting split and grouping of a chain for a frequency scale (cached per chain)."""
    split, m, _ = meeting_split(chain)
    if chain.state == "planar_bending":
        # transfer-matrix segments are written for the 4-state bending path
        grouped, gmap = group_short_members(split.elements, s2max, count=count, keep=(m,))
        split, m = split.with_elements(grouped), int(gmap[m])
    return split, split.mirrored(), m


def _meet(chain, lap, *, count, s2max=None):
    if s2max is None:
        s2max = float(np.max(np.abs(lap.s2))) if lap.n else 0.0
    # round the scale up to a power of two so that nearby batches share the grouping
    s2max = 2.0 ** np.ceil(np.log2(s2max)) if s2max > 0 else 0.0
    split, mirror, m = _computational(chain, s2max, count)
    n = split.n_elements
    left = sweep_to(split, lap, stop=m, count=count)
    right = sweep_to(mirror, lap, stop=n - m, count=count)
    AL, AR = _intersection(left, right)
    final = AL.T @ left.K @ AL + AR.T @ right.K @ AR
    total = left.copy()
    total.count = left.count + right.count if count else None
    total.logdet = left.logdet + right.logdet
    total.phase = left.phase * right.phase
    total.pole_logdet = left.pole_logdet + right.pole_logdet
    total.pole_phase = left.pole_phase * right.pole_phase
    total._pivot(final)          # adds the meeting block's negatives and log|det|
    total.K = final[:, :0, :0]
    total.G = np.zeros((2, 0))
    return total


def count_below(chain, omega) -> np.ndarray:
    """Wittrick-Williams count: number of natural frequencies strictly below each ``omega``.

    Computed by two sweeps meeting at an interior node (:func:`meeting_split`). A
    point where a pivot is exactly singular (the count is then undefined) is
    re-evaluated a few ulps away.
    """
    omega = np.asarray(omega, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        state = _meet(chain, Laplace.from_omega(omega), count=True)
        result = state.count
        bad = ~np.isfinite(state.logdet)
        nudge = 1.0
        while np.any(bad) and nudge < 1e6:
            nudge *= 4.0
            idx = np.flatnonzero(bad)
            w = omega[idx] * (1.0 + nudge * np.finfo(float).eps)
            st = _meet(chain, Laplace.from_omega(w), count=True)
            result[idx] = st.count
            bad[idx] = ~np.isfinite(st.logdet)
    return result


def characteristic(chain, lap: Laplace):
    """``(phase, log|det|)`` of the chain's global dynamic stiffness matrix at ``lap``.

    The determinant has the system's eigenvalues as zeros and the members'
    clamped-clamped eigenvalues as poles.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        state = _meet(chain, lap, count=False)
    return state.phase, state.logdet


def entire_characteristic(chain, lap: Laplace, *, s2max: float | None = None):
    """``(phase, log|F|)`` of the entire characteristic function of the chain.

    ``F(s) = det K(s) / prod_members det D_ab(s) * prod_joints D_Z(s)``. ``det K`` (the
    global dynamic stiffness) is meromorphic: its poles are the members'
    clamped-clamped eigenvalues, where ``D_ab = -T_uf^-1`` has poles too (so dividing
    by ``det D_ab = 1 / det T_uf`` removes them and adds no zero), and the poles of the
    joints' impedances ``Z = N_Z / D_Z``. ``F`` is entire and its zeros are exactly the
    chain's eigenvalues. It does not depend on how members are split or grouped
    (``det T_uf`` of a product factors through the condensed middle block), so
    ``s2max`` (the grouping scale) only needs to be fixed for efficiency.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        state = _meet(chain, lap, count=False, s2max=s2max)
        logabs = state.logdet - state.pole_logdet
        phase = state.phase * np.conj(state.pole_phase)
        for el in chain.elements:
            factor = getattr(el, "characteristic_factor", None)
            if factor is not None:
                v = factor(lap)
                a = np.abs(v)
                logabs = logabs + np.log(a)
                phase = phase * np.where(a > 0, v / np.where(a > 0, a, 1.0), 0.0)
    return phase, logabs


def _mirror_loads(loads, n, kind):
    if not loads:
        return None
    Q = kind_of(kind).mirror
    return {n - k: Q @ f for k, f in loads.items()}


def _combine(left: SweepState, right: SweepState, f_here, nrhs, station, n):
    """Solve at the meeting station; returns u (n_s, 2, nrhs) and f = [V, M] (n_s, 2, nrhs)."""
    GL = left.G
    GR = right.kind.mirror @ right.G   # right state's map in original coordinates
    ns = left.K.shape[0]
    dtype = np.result_type(left.K, right.K)
    AL, AR = _intersection(left, right)
    m = AL.shape[1]
    W = GL @ AL if m else np.zeros((2, 0))
    fj = f_here if f_here is not None else None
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
    # p_L (= internal [V, M] left of the junction) from G_L^T p_L = g_L and
    # G_R^T (f_j - p_L) = g_R
    d = left.d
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
    if station == 0 and fj is not None:
        p = p - fj                     # report the state inside the structure
    return u, p


def station_states(chain, lap: Laplace, *, loads: dict | None, nrhs: int, stations):
    """Exact displacements and forces at the given stations under harmonic loads.

    Parameters
    ----------
    chain : Chain
    lap : Laplace
        Batch of ``n_s`` values of ``s``.
    loads : dict {station: ndarray (n_s, 2, nrhs)}
        Generalized forces ``[F, C]``.
    nrhs : int
        Number of load cases.
    stations : sequence of int

    Returns
    -------
    dict {station: (u, f)}
        ``u = [w, psi]`` and ``f = [V, M]``, each of shape ``(n_s, 2, nrhs)``. A
        quantity that the model leaves undetermined (e.g. the shear between two
        supports at one station) is NaN.
    """
    n = chain.n_elements
    stations = sorted(set(int(s) for s in stations))
    out = {}
    mirror = chain.mirrored()
    mloads = _mirror_loads(loads, n, chain)
    if len(stations) == 1:
        j = stations[0]
        left = sweep_to(chain, lap, stop=j, loads=loads, nrhs=nrhs)
        right = sweep_to(mirror, lap, stop=n - j, loads=mloads, nrhs=nrhs)
        out[j] = _combine(left, right, loads.get(j) if loads else None, nrhs, j, n)
        return out
    lefts = sweep_to(chain, lap, stop=max(stations), loads=loads, nrhs=nrhs, record=True)
    rights = sweep_to(mirror, lap, stop=n - min(stations), loads=mloads, nrhs=nrhs,
                      record=True)
    for j in stations:
        out[j] = _combine(lefts[j], rights[n - j], loads.get(j) if loads else None, nrhs, j, n)
    return out


# --------------------------------------------------------------------------- solve
def _member_end_forces(el, lap, ua, ub, kind):
    """Internal forces at both ends of a member from its end displacements."""
    D = el.kind_stiffness(lap, kind)
    d = kind.d
    pa = mul(D[:, :d, :d], ua) + mul(D[:, :d, d:], ub)    # applied at a = -internal
    pb = mul(D[:, d:, :d], ua) + mul(D[:, d:, d:], ub)    # applied at b = +internal
    return -pa, pb


def _transfer_forces(el, lap, u_before, f_after_load, kind):
    """Forces after a point element / rigid body / hinge from the state before it."""
    T = el.transfer(lap, kind)
    zb = mul(T, kind.state_vector(u_before, f_after_load))
    return kind.split_state(zb)[1]


def _station_forces(chain, lap, u, loads, nrhs):
    """Internal [V, M] at every station (left side of each junction; inside at station 0)."""
    from flexdyn.model.elements import Member, Pin, Support

    kind = kind_of(chain)
    n = chain.n_elements
    ns = lap.n
    zero = np.zeros((ns, kind.d, nrhs), dtype=u[0].dtype)
    load = {k: (loads[k] if loads and k in loads else zero) for k in range(n + 1)}
    f = [None] * (n + 1)        # left side of junction k
    for k, el in enumerate(chain.elements, start=1):
        if isinstance(el, Member):
            fa, fb = _member_end_forces(el, lap, u[k - 1], u[k], kind)
            f[k] = fb
            if f[k - 1] is None:
                f[k - 1] = fa + load[k - 1]
    # boundary ends without members next to them
    if f[0] is None and chain.left == "free":
        f[0] = load[0].copy()
    # propagate through the other elements, both ways, until nothing changes
    changed = True
    while changed:
        changed = False
        for k, el in enumerate(chain.elements, start=1):
            if isinstance(el, (Member, Support)):
                continue
            if f[k] is None and f[k - 1] is not None:
                after = f[k - 1] - load[k - 1]
                f[k] = after if isinstance(el, Pin) else _transfer_forces(el, lap, u[k - 1],
                                                                         after, kind)
                changed = True
            elif f[k - 1] is None and f[k] is not None:
                if isinstance(el, Pin):
                    f[k - 1] = f[k] + load[k - 1]
                else:
                    T = el.transfer(lap, kind)
                    za = mul(np.linalg.inv(T), kind.state_vector(u[k], f[k]))
                    f[k - 1] = kind.split_state(za)[1] + load[k - 1]
                changed = True
        if f[n] is None and chain.right == "free" and not changed:
            f[n] = load[n].copy()      # right free end: internal force equals the load
            changed = True
        if f[0] is None and chain.left == "free" and not changed:
            f[0] = load[0].copy()
            changed = True
    nan = np.full((ns, kind.d, nrhs), np.nan, dtype=u[0].dtype)
    out = [x if x is not None else nan for x in f]
    # components fixed by the boundary conditions are exact: use them (a force is known
    # wherever its displacement is free)
    for station, side in ((0, chain.left), (n, chain.right)):
        fixed = kind.boundaries[side]
        for comp in (c for c in range(kind.d) if c not in fixed):
            out[station] = out[station].copy()
            out[station][:, comp] = load[station][:, comp] if station == n else 0.0
    out[0] = out[0] - load[0]            # station 0 reports the inside state
    return out


def solve(chain, lap: Laplace, *, loads: dict | None, nrhs: int, modes: int = 0):
    """Exact displacements and forces at every station of the chain.

    Two sweeps from the ends meet at an interior node (:func:`meeting_split`); the
    solution there is propagated back along both sweeps (block back-substitution).

    Parameters
    ----------
    chain : Chain
    lap : Laplace
    loads : dict {station: ndarray (n_s, 2, nrhs)} or None
        Generalized forces ``[F, C]``.
    nrhs : int
        Number of load cases.
    modes : int
        If positive, solve the *homogeneous* problem instead (single ``s``): the
        ``modes`` null vectors of the meeting block (mode shapes at an eigenvalue).

    Returns
    -------
    u, f : lists over stations ``0..n`` of ndarrays ``(n_s, 2, nrhs)``
        ``[w, psi]`` and ``[V, M]`` (conventions of the module docstring).
    """
    split, m, smap = meeting_split(chain)
    n_split = split.n_elements
    sloads = {int(smap[k]): v for k, v in loads.items()} if loads else None
    mloads = _mirror_loads(sloads, n_split, chain)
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
        u_split[n_split - k] = cmul(kind_of(chain).mirror, val)
    f_split = _station_forces(split, lap, u_split, None if modes else sloads, nr)
    u = [u_split[int(smap[k])] for k in range(chain.n_stations)]
    f = [f_split[int(smap[k])] for k in range(chain.n_stations)]
    return u, f
