"""Switch-time and mesh refinement.

*Switch-time refinement* reads the control structure of a solve on a uniform mesh
(bang arcs at a bound, and interior arcs: singular or state-constrained), estimates
each switching time from the impulse of the interval that straddles it
(:math:`u_L \\tau + u_U (h - \\tau) = u_i h`), and builds a mesh of phases whose
durations are decision variables and whose bang controls are fixed at the bound.
The bang-bang solution is then represented exactly and converges to the analytic
optimum (the collocation error on each smooth arc is :math:`O(h^{2d-1})`).

*Mesh refinement* splits the intervals where the propagated trajectory violates a
path constraint between the nodes.
"""

from __future__ import annotations

import numpy as np

from flexdyn.slew.mesh import Mesh, Phase

__all__ = ["control_arcs", "structure_mesh", "split_intervals"]


def _runs(labels):
    runs = []
    start = 0
    for i in range(1, len(labels) + 1):
        if i == len(labels) or labels[i] != labels[start]:
            runs.append([labels[start], start, i])
            start = i
    return runs


def control_arcs(*, U_k, lo, hi, t_nodes, tol=1e-4, short=2):
    """Arcs ``[(mode, t_start, t_end), ...]`` of one control component.

    Parameters
    ----------
    U_k : ndarray, shape (N,)
        Piecewise-constant values per interval.
    lo, hi : float
        Bounds.
    short : int
        Interior runs of at most this many intervals between bang arcs are switches.
    """
    N = U_k.size
    rng = hi - lo if np.isfinite(hi - lo) else 1.0
    lab = np.full(N, "free", dtype=object)
    if np.isfinite(lo):
        lab[np.abs(U_k - lo) <= tol * rng] = "lower"
    if np.isfinite(hi):
        lab[np.abs(U_k - hi) <= tol * rng] = "upper"
    runs = _runs(list(lab))
    level = {"lower": lo, "upper": hi}
    other = {"lower": "upper", "upper": "lower"}
    arcs = []  # (mode, ta, tb)
    for k, (mode, a, b) in enumerate(runs):
        ta, tb = t_nodes[a], t_nodes[b]
        if mode != "free" or (b - a) > short or not (np.isfinite(lo) and np.isfinite(hi)):
            arcs.append([mode, ta, tb])
            continue
        prev = runs[k - 1][0] if k > 0 else None
        nxt = runs[k + 1][0] if k + 1 < len(runs) else None
        H = tb - ta
        impulse = float(np.sum(U_k[a:b] * np.diff(t_nodes[a:b + 1])))
        if prev in level and nxt in level and prev != nxt:
            tau = (impulse - level[nxt] * H) / (level[prev] - level[nxt])
            tau = min(max(tau, 0.0), H)
            arcs.append([prev, ta, ta + tau])
            arcs.append([nxt, ta + tau, tb])
        elif prev in level or nxt in level:
            base = prev if prev in level else nxt
            opp = other[base]
            delta = (level[base] * H - impulse) / (level[base] - level[opp])
            delta = min(max(delta, 0.0), H)
            if prev in level and nxt in level:  # same level both sides: centred pulse
                arcs += [[base, ta, ta + 0.5 * (H - delta)],
                         [opp, ta + 0.5 * (H - delta), ta + 0.5 * (H + delta)],
                         [base, ta + 0.5 * (H + delta), tb]]
            elif prev is None:  # pulse at the start
                arcs += [[opp, ta, ta + delta], [base, ta + delta, tb]]
            else:  # pulse at the end
                arcs += [[base, ta, tb - delta], [opp, tb - delta, tb]]
        else:
            arcs.append([mode, ta, tb])
    # drop empty arcs and merge neighbours with the same mode
    out = []
    for mode, ta, tb in arcs:
        if tb - ta <= 1e-12 * max(t_nodes[-1], 1.0):
            continue
        if out and out[-1][0] == mode:
            out[-1][2] = tb
        else:
            out.append([mode, ta, tb])
    return [tuple(a) for a in out]


def structure_mesh(*, arcs_per_control, t_final, intervals, min_intervals=2,
                   max_phases=24):
    """Mesh of phases from the union of every control's arcs (``None`` if too many)."""
    bounds = {0.0, float(t_final)}
    for arcs in arcs_per_control:
        for _, ta, tb in arcs:
            bounds.update((float(ta), float(tb)))
    b = np.array(sorted(bounds))
    keep = [b[0]]
    for x in b[1:]:
        if x - keep[-1] > 1e-9 * max(t_final, 1.0):
            keep.append(x)
    keep[-1] = float(t_final)
    b = np.array(keep)
    if len(b) - 1 > max_phases:
        return None
    phases = []
    for ta, tb in zip(b[:-1], b[1:]):
        mid = 0.5 * (ta + tb)
        modes = []
        for arcs in arcs_per_control:
            mode = "free"
            for m_, a_, b_ in arcs:
                if a_ <= mid <= b_:
                    mode = m_
                    break
            modes.append(mode)
        dur = tb - ta
        k = max(min_intervals, int(round(intervals * dur / t_final)))
        if phases and phases[-1][0] == tuple(modes):
            phases[-1][1] += dur
            phases[-1][2] += k
        else:
            phases.append([tuple(modes), dur, k])
    return Mesh(tuple(Phase(np.ones(k), modes, dur) for modes, dur, k in phases))


def split_intervals(mesh: Mesh, bad: np.ndarray, *, parts: int = 4) -> Mesh:
    """Split the intervals flagged in ``bad`` (shape ``(N,)``) into ``parts`` each."""
    phases = []
    i = 0
    for p in mesh.phases:
        fr = []
        for f in p.fractions:
            fr.extend([f / parts] * parts if bad[i] else [f])
            i += 1
        phases.append(Phase(np.array(fr), p.modes, p.duration_guess, p.boundary))
    return Mesh(tuple(phases))
