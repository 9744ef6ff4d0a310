r"""Arc-structure refinement and the convergence check of the exact-shooting solver.

On linear plants the exact zero-order hold makes every NLP solution an exactly
propagated, hence *feasible*, control (up to the path constraint between sample
points): its :math:`t_f` is an upper bound on the true minimum. What remains is to
make the control parametrization able to represent the optimum:

1. **Arc structure.** The controls of a fine-mesh solve are read as arcs (bang at a
   bound, or interior), switching times estimated from the impulse of the straddling
   interval (:func:`flexdyn.slew.refine.control_arcs`), and a mesh of phases with free
   durations is built (bang controls fixed at the bound: exact for any duration).
2. **Boundary arcs.** An interior arc on which a path-constraint row sits at its bound
   at every sampled point is a *boundary arc*: the row is imposed as an equality at
   the phase's nodes and its derivatives below the relative degree :math:`p` vanish
   at the entry node, :math:`c^T A^k x = 0`, ``k < p`` (a second-order state
   constraint such as the deflection :math:`x_1 - x_2` of issue 6 must be entered
   tangentially; Jacobson, Lele & Speyer 1971). Without it the optimizer exploits the
   gaps between sample points (short bang bursts at the junctions).
3. **Convergence check.** Every interval is split in two and the problem re-solved
   (warm start); the relative change of :math:`t_f` is the *observed* convergence,
   reported as ``convergence["change_rel"]``. Exact arcs give a change at round-off
   level; interior arcs whose exact control is not piecewise constant (smooth
   effort-optimal controls, curved boundary arcs) show :math:`O(h^2)` changes, and
   the solution is then reported ``optimal-unconverged`` with that number.
"""

from __future__ import annotations

import time as _time

import numpy as np

from flexdyn.errors import ConvergenceError, InfeasibleError
from flexdyn.slew.mesh import Mesh, Phase
from flexdyn.slew.refine import control_arcs, split_intervals, structure_mesh

__all__ = ["boundary_rows", "refine_structure", "convergence_check"]


def boundary_rows(problem, *, raw, ta: float, tb: float, tol: float = 1e-6,
                  min_nodes: int = 3) -> tuple:
    """Path-constraint rows at a bound at the nodes of ``raw`` inside ``(ta, tb)``.

    Returns ``((ci, row, value), ...)``. A row counts when ``|G_r x - bound| <= tol *
    scale`` at every node strictly inside the arc (at least ``min_nodes`` of them;
    ``scale``: :meth:`LinearConstraint.scale`). Nodes are where the fine-mesh solve
    imposed the constraint.
    """
    if not problem.path or tb <= ta:
        return ()
    tn = raw.t_nodes
    margin = 1e-9 * max(tn[-1], 1.0)
    inside = np.nonzero((tn > ta + margin) & (tn < tb - margin))[0]
    if inside.size < min_nodes:
        return ()
    X = raw.X[:, inside]
    out = []
    for ci, c in enumerate(problem.path):
        Y = c.G @ X
        sc = c.scale()
        for r in range(c.G.shape[0]):
            for value in (c.lower[r], c.upper[r]):
                if np.isfinite(value) and np.all(np.abs(Y[r] - value) <= tol * sc[r]):
                    out.append((ci, r, float(value)))
    return tuple(out)


def _structured_mesh(problem, raw, *, intervals: int, max_phases: int = 64):
    m = problem.n_controls
    arcs = [control_arcs(U_k=raw.U[k], lo=problem.control_lower[k],
                         hi=problem.control_upper[k], t_nodes=raw.t_nodes) for k in range(m)]
    mesh = structure_mesh(arcs_per_control=arcs, t_final=raw.t_final, intervals=intervals,
                          max_phases=max_phases)
    if mesh is None:
        return None
    tn = raw.t_nodes
    phases, t = [], 0.0
    for p in mesh.phases:
        bnd, fr = (), p.fractions
        if "free" in p.modes:
            # interior arcs keep (at least) the fine mesh's resolution: a free run may hide
            # quick switches that a coarse phase could not represent
            a, b = t, t + p.duration_guess
            if problem.path and fr.size >= 2:
                bnd = boundary_rows(problem, raw=raw, ta=a, tb=b)
            k_fine = int(np.sum((tn[1:] > a + 1e-12) & (tn[:-1] < b - 1e-12)))
            if not bnd and k_fine > p.intervals:  # boundary arcs are held: coarse is enough
                fr = np.ones(k_fine)
        phases.append(Phase(fr, p.modes, p.duration_guess, bnd))
        t += p.duration_guess
    return Mesh(tuple(phases))


def _path_bad(raw, *, tol: float = 5e-7, sub: int = 16) -> np.ndarray:
    """Intervals of ``raw`` whose exactly propagated states violate a path row by > ``tol`` (rel)."""
    from flexdyn.slew.verify import propagate

    prob = raw.problem
    N = raw.U.shape[1]
    bad = np.zeros(N, dtype=bool)
    _, X = propagate(prob.dynamics, x0=raw.X[:, 0], t_nodes=raw.t_nodes, U=raw.U, substeps=sub)
    for c in prob.path:
        worst = np.max(c.violation(X) / c.scale()[:, None], axis=0)
        for j in np.nonzero(worst > tol)[0]:
            i = min(max((j - 1) // sub, 0), N - 1)
            bad[i] = True
    return bad


def refine_structure(problem, *, raw, solve_nlp, guess_from, history, record, rounds: int,
                     intervals: int, kw: dict, path_rounds: int = 2):
    """Switch-time (arc-structure) refinement, keeping the best verified candidate.

    Returns ``(raw, refined)``; ``refined`` is true when a structured mesh was solved
    and is no worse than the fine-mesh solution.
    """
    from flexdyn.slew.solution import SlewSolution
    from flexdyn.slew.verify import verify

    def ok(r):
        v = verify(SlewSolution(raw=r))
        return v.passed(1e-6)

    best, best_ok = raw, ok(raw)
    refined = False
    signature = None
    for rnd in range(rounds):
        mesh = _structured_mesh(problem, raw, intervals=intervals)
        if mesh is None:
            break
        sig = tuple((p.modes, tuple(b[:2] for b in p.boundary)) for p in mesh.phases)
        if sig == signature:
            break
        signature = sig
        t_try = _time.perf_counter()
        try:
            new = solve_nlp(problem, mesh=mesh, guess=guess_from(raw), **kw)
        except (ConvergenceError, InfeasibleError) as exc:
            history.append({"step": f"switch-time refinement {rnd + 1} (discarded)",
                            "intervals": mesh.n_intervals, "phases": len(mesh.phases),
                            "error": str(exc).split(";")[0],
                            "time": _time.perf_counter() - t_try})
            break
        history.append(record(new, f"switch-time refinement {rnd + 1}"))
        new_ok = ok(new)
        for sub in range(path_rounds):  # the structure may only bulge between samples
            if new_ok or new.objective > best.objective * (1 + 1e-6):
                break
            bad = _path_bad(new)
            if not np.any(bad):
                break
            mesh_s = split_intervals(new.mesh, bad, parts=2)
            try:
                new = solve_nlp(problem, mesh=mesh_s, guess=guess_from(new), **kw)
            except (ConvergenceError, InfeasibleError) as exc:
                history.append({"step": f"switch-time refinement {rnd + 1}, path split "
                                        f"{sub + 1} (discarded)",
                                "intervals": mesh_s.n_intervals, "phases": len(mesh_s.phases),
                                "error": str(exc).split(";")[0]})
                break
            history.append(record(new, f"switch-time refinement {rnd + 1}, path split {sub + 1}"))
            new_ok = ok(new)
        if new_ok and (not best_ok or new.objective <= best.objective * (1 + 1e-9)):
            best, best_ok, refined = new, True, True
            raw = new
        else:
            break
    return best, refined


def convergence_check(problem, *, raw, solve_nlp, guess_from, history, record, kw: dict,
                      rounds: int = 2, tol: float = 1e-9, where=None,
                      extra_rounds: int = 0, max_intervals: int = 0):
    """Split intervals in two and re-solve until ``t_f`` changes by < ``tol`` (relative).

    ``where(raw) -> bool array`` selects the intervals to split (default: all; the
    solver passes the intervals next to control jumps for unstructured meshes, where
    the discretization error of a bang-bang control sits). Up to ``extra_rounds``
    more rounds run while the check has taken less than ``budget`` seconds (smooth,
    effort-weighted controls converge as :math:`O(h^2)` and need them).

    Returns ``(raw, info)`` with ``info = {"t_final": [...], "change_rel": float,
    "converged": bool}``; the finest solve is returned (each is exactly propagated).
    """
    seq = [raw.t_final]
    change = np.inf
    for rnd in range(rounds + extra_rounds):
        sel = np.ones(raw.mesh.n_intervals, dtype=bool) if where is None else where(raw)
        if not np.any(sel):
            sel[:] = True
        mesh = split_intervals(raw.mesh, sel, parts=2)
        if rnd >= rounds and mesh.n_intervals > max_intervals:
            break  # the extra rounds only while the mesh stays small
        what = "all intervals" if where is None else "intervals at control jumps"
        label = f"convergence check {rnd + 1} ({what} split in two)"
        try:
            new = solve_nlp(problem, mesh=mesh, guess=guess_from(raw), **kw)
        except (ConvergenceError, InfeasibleError) as exc:
            history.append({"step": f"{label} (discarded)", "intervals": mesh.n_intervals,
                            "phases": len(mesh.phases), "error": str(exc).split(";")[0]})
            break
        history.append(record(new, label))
        seq.append(new.t_final)
        change = abs(seq[-1] - seq[-2]) / max(abs(seq[-2]), 1e-300)
        raw = new
        if change <= tol:
            break
    return raw, {"t_final": seq, "change_rel": float(change), "converged": bool(change <= tol)}
