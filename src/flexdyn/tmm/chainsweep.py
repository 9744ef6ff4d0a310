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

import numpy as np

from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.sweep import Q_MIRROR, SweepState

__all__ = ["sweep_to", "count_below", "characteristic", "station_states"]


def sweep_to(chain, lap: Laplace, *, stop: int | None = None, count: bool = False,
             loads: dict | None = None, nrhs: int = 0, record: bool = False):
    """Sweep from the left end through elements ``1..stop`` (all if ``None``).

    Returns the state at station ``stop`` (before its own load), or with ``record``
    the list of states at stations ``0..stop``.
    """
    n = chain.n_elements
    stop = n if stop is None else stop
    state = SweepState(lap, chain.left, count=count, nrhs=nrhs)
    states = []
    for k in range(0, stop + 1):
        if k > 0:
            state.element_index = k - 1
            chain.elements[k - 1].sweep(state, lap)
        if record:
            states.append(state.copy())
        if loads and k in loads and k < stop:
            state.add_load(loads[k])
    return states if record else state


_GOLDEN = 0.3819660112501051


def meeting_split(chain):
    """The chain with its longest member split at the golden section, and the new node.

    Sweeps from both ends meet at that interior node. Ending a sweep at a free or
    clamped *end* instead would make the last pivot the end's condensed stiffness,
    whose poles (the structure with that end clamped) lie exponentially close to
    the high natural frequencies of beams, so its sign would lose digits; an
    interior node at an irrational position has no such coincidence.
    """
    best, where = -1.0, None
    for i, el in enumerate(chain.elements):
        if hasattr(el, "split") and el.length > best:
            best, where = el.length, i
    if where is None:
        return chain, max(1, chain.n_elements // 2)
    elements = list(chain.elements)
    elements[where:where + 1] = list(elements[where].split(_GOLDEN))
    return chain.with_elements(elements), where + 1


def _meet(chain, lap, *, count):
    split, m = meeting_split(chain)
    n = split.n_elements
    left = sweep_to(split, lap, stop=m, count=count)
    right = sweep_to(split.mirrored(), lap, stop=n - m, count=count)
    GL, GR = left.G, Q_MIRROR @ right.G
    nL = GL.shape[1]
    Mt = np.hstack([GL, -GR])
    if Mt.shape[1]:
        _, sv, vt = np.linalg.svd(Mt)
        N = vt[int(np.sum(sv > 1e-12)):].T
    else:
        N = np.zeros((0, 0))
    AL, AR = N[:nL], N[nL:]
    final = AL.T @ left.K @ AL + AR.T @ right.K @ AR
    total = left.copy()
    total.count = left.count + right.count if count else None
    total.logdet = left.logdet + right.logdet
    total.phase = left.phase * right.phase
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


def _mirror_loads(loads, n):
    if not loads:
        return None
    return {n - k: Q_MIRROR @ f for k, f in loads.items()}


def _combine(left: SweepState, right: SweepState, f_here, nrhs, station, n):
    """Solve at the meeting station; returns u (n_s, 2, nrhs) and f = [V, M] (n_s, 2, nrhs)."""
    GL = left.G
    GR = Q_MIRROR @ right.G            # right state's map in original coordinates
    nL, nR = GL.shape[1], GR.shape[1]
    ns = left.K.shape[0]
    dtype = np.result_type(left.K, right.K)
    # intersection of range(GL) and range(GR): null space of [GL, -GR]
    Mt = np.hstack([GL, -GR])
    if Mt.shape[1]:
        _, sv, vt = np.linalg.svd(Mt)
        rank = int(np.sum(sv > 1e-12))
        N = vt[rank:].T
    else:
        N = np.zeros((0, 0))
    AL, AR = N[:nL], N[nL:]
    m = N.shape[1]
    W = GL @ AL if m else np.zeros((2, 0))
    rL = left.r if left.r is not None else np.zeros((ns, nL, nrhs), dtype)
    rR = right.r if right.r is not None else np.zeros((ns, nR, nrhs), dtype)
    fj = f_here if f_here is not None else np.zeros((ns, 2, nrhs), dtype)
    if m:
        Kw = AL.T @ left.K @ AL + AR.T @ right.K @ AR
        rw = AL.T @ rL + AR.T @ rR + W.T @ fj
        x = np.linalg.solve(Kw, rw)
    else:
        x = np.zeros((ns, 0, nrhs), dtype)
    u = W @ x
    qL, qR = AL @ x, AR @ x
    gL = left.K @ qL - rL              # generalized force applied on the left part
    gR = right.K @ qR - rR             # ... on the right part (left end)
    # p_L (= internal [V, M] left of the junction) from G_L^T p_L = g_L and
    # G_R^T (f_j - p_L) = g_R
    A = np.vstack([GL.T, GR.T])
    rhs = np.concatenate([gL, GR.T @ fj - gR], axis=1)
    if A.shape[0] and np.linalg.matrix_rank(A, tol=1e-12) == 2:
        p = np.linalg.pinv(A) @ rhs
    else:
        p = np.full((ns, 2, nrhs), np.nan, dtype=dtype)
        if A.shape[0]:
            # determined combinations only; report the rest as undetermined (NaN)
            _, sv, vt = np.linalg.svd(A)
            rk = int(np.sum(sv > 1e-12))
            for comp in range(2):
                e = np.zeros(2)
                e[comp] = 1.0
                if np.linalg.norm(e - vt[:rk].T @ (vt[:rk] @ e)) < 1e-9:
                    p[:, comp] = (np.linalg.pinv(A) @ rhs)[:, comp]
    if station == 0:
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
    mloads = _mirror_loads(loads, n)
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
