"""The transcription method object and the solve driver (problem -> method -> solution).

:class:`Collocation` holds the method's settings; :func:`solve` runs

1. feasibility pre-checks (contradictory bounds, endpoint states outside path
   constraints) that raise :class:`~flexdyn.errors.InfeasibleError` naming the
   constraint;
2. a solve on a uniform mesh (``intervals`` x Radau degree ``degree``);
3. switch-time refinement (:mod:`flexdyn.slew.refine`) repeated until the control
   structure is stable, warm-started from the previous solve;
4. mesh refinement where the propagated trajectory violates a path constraint
   between the nodes or the final-condition error exceeds ``verify_tol``;
5. verification (:func:`flexdyn.slew.verify.verify`), always attached.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass

import numpy as np

from flexdyn.errors import ConvergenceError, InfeasibleError
from flexdyn.errors import InputError
from flexdyn.slew.collocation import transcribe_and_solve as _collocation_solve
from flexdyn.slew.arcs import convergence_check, refine_structure
from flexdyn.slew.shooting import shoot_and_solve
from flexdyn.slew.mesh import Mesh
from flexdyn.slew.problem import SlewProblem
from flexdyn.slew.refine import control_arcs, split_intervals, structure_mesh
from flexdyn.slew.solution import SlewSolution
from flexdyn.slew.verify import propagate, verify

__all__ = ["Collocation", "solve", "check_consistency"]


@dataclass(frozen=True)
class Collocation:
    """Radau collocation with switch-time and mesh refinement.

    Parameters
    ----------
    intervals : int
        Intervals of the first (uniform) mesh.
    degree : int
        Radau degree of the first solve.
    refine : bool
        Run switch-time refinement.
    refine_degree : int
        Radau degree after refinement.
    refine_intervals : int or None
        Intervals distributed over the refined phases (default: ``intervals``).
    max_rounds : int
        Maximum switch-time refinement rounds.
    jump_rounds, jump_split : int
        Before reading the structure, intervals where a control jumps are split into
        ``jump_split`` parts, ``jump_rounds`` times.
    mesh_rounds : int
        Maximum path-constraint mesh-refinement rounds.
    verify_tol : float
        Relative tolerance of final-condition error and path violation.
    tol : float
        IPOPT tolerance.
    max_iter : int
        IPOPT iteration limit (first solve); ``refine_max_iter`` for refinement solves
        (a refinement that does not converge is discarded).
    transcription : {"auto", "shooting", "collocation"}
        ``"auto"``: exact-discretization shooting (:mod:`flexdyn.slew.shooting`) for
        linear dynamics, Radau collocation otherwise.
    path_samples : tuple of float
        Shooting: fractions of each interval where path constraints are also imposed.
    convergence_rounds, convergence_tol, convergence_budget : int, float, float
        Shooting: interval-halving rounds of the convergence check
        (:func:`flexdyn.slew.arcs.convergence_check`), its stopping tolerance on the
        relative change of ``t_f``, and the seconds within which up to three more
        rounds may run.
    optimal_tol : float
        Status ``"optimal"`` needs the last observed relative change of ``t_f`` below
        this; otherwise ``"optimal-unconverged"`` (the change is in ``convergence``).
    """

    intervals: int = 60
    degree: int = 3
    refine: bool = True
    refine_degree: int = 5
    refine_intervals: int | None = None
    max_rounds: int = 3
    jump_rounds: int = 2
    jump_split: int = 4
    mesh_rounds: int = 4
    verify_tol: float = 5e-7
    tol: float = 1e-10
    max_iter: int = 3000
    refine_max_iter: int = 300
    verbose: bool = False
    transcription: str = "auto"
    path_samples: tuple = (0.5,)
    convergence_rounds: int = 2
    convergence_tol: float = 1e-9
    optimal_tol: float = 1e-7
    convergence_budget: float = 2.0


def check_consistency(problem: SlewProblem) -> None:
    """Raise :class:`InfeasibleError` for contradictory constraints (names the constraint)."""
    lo, hi = problem.control_lower, problem.control_upper
    for k in range(problem.n_controls):
        if lo[k] > hi[k]:
            raise InfeasibleError(f"controls: lower bound {lo[k]} > upper bound {hi[k]} for "
                                  f"'{problem.dynamics.control_names[k]}'")
    for c in problem.initial + problem.final + problem.path:
        bad = np.nonzero(c.lower > c.upper)[0]
        if bad.size:
            raise InfeasibleError(f"constraint '{c.name}' row {bad[0]}: lower "
                                  f"{c.lower[bad[0]]} > upper {c.upper[bad[0]]}")
    if problem.time.upper < problem.time.lower:
        raise InfeasibleError("final time: lower > upper")
    for which, x in (("initial", problem.fixed_initial_state()),
                     ("final", problem.fixed_final_state())):
        if x is None:
            continue
        for c in problem.path:
            v = c.violation(x[:, None])[:, 0]
            if np.any(v > 1e-12 * c.scale()):
                i = int(np.argmax(v))
                raise InfeasibleError(
                    f"the {which} state violates path constraint '{c.name}' (row {i}: "
                    f"{float((c.G @ x)[i]):.6g} outside [{c.lower[i]:.6g}, {c.upper[i]:.6g}])",
                    advice="the endpoint conditions and the path constraints contradict")


def _guess_from(sol_raw):
    """Warm-start function from a previous transcription result."""
    from flexdyn.slew.solution import SlewSolution as _S

    prev = _S(raw=sol_raw)

    def guess(t_points, t_mid):
        return prev.state(t_points), prev.raw.U[:, prev._locate(t_mid)[0]]

    return guess


def _history(raw, label):
    return {"step": label, "intervals": int(raw.U.shape[1]), "degree": raw.tables.degree,
            "phases": len(raw.mesh.phases), "t_final": raw.t_final, "objective": raw.objective,
            "ipopt_status": raw.status, "iterations": raw.iterations,
            "time": raw.solve_time}


def _time_guess(problem: SlewProblem) -> float:
    if problem.time.guess is not None:
        return float(problem.time.guess)
    if problem.time.fixed:
        return float(problem.time.lower)
    g = 10.0
    return float(min(max(g, problem.time.lower), problem.time.upper))


def solve(problem: SlewProblem, *, method: Collocation | None = None,
          warm_start: SlewSolution | None = None) -> SlewSolution:
    """Solve ``problem`` with ``method`` (default :class:`Collocation`); always verified.

    Raises
    ------
    InfeasibleError
        Contradictory constraints or no feasible trajectory (names the constraint).
    ConvergenceError
        IPOPT failed for another reason.
    """
    method = method or Collocation()
    if problem.arm is not None:      # a model-file arm: also verified on the exact arm
        from flexdyn.slew.chain import solve_on_arm

        return solve_on_arm(problem, method=method, warm_start=warm_start)
    check_consistency(problem)
    if problem.has_rate_bounds:
        from flexdyn.slew.rates import augment_rates

        t_start = _time.perf_counter()
        sol = solve(augment_rates(problem), method=method, warm_start=warm_start)
        sol.original = problem
        sol.solve_time = _time.perf_counter() - t_start
        return sol
    transcribe_and_solve = _transcriber(problem, method)
    shooting = transcribe_and_solve is not _collocation_solve
    t0 = _time.perf_counter()
    m = problem.n_controls
    kw = dict(tol=method.tol, max_iter=method.max_iter, verbose=method.verbose)
    history = []
    if warm_start is not None:
        mesh = warm_start.raw.mesh
        raw = transcribe_and_solve(problem, mesh=mesh, degree=warm_start.raw.tables.degree,
                                   guess=_guess_from(warm_start.raw), **kw)
    else:
        tg = _time_guess(problem)
        mesh = Mesh.uniform(intervals=method.intervals, n_controls=m, t_final=tg)
        raw = transcribe_and_solve(problem, mesh=mesh, degree=method.degree, **kw)
    history.append(_history(raw, "uniform"))
    refined = False
    if method.refine and not problem.time.fixed:
        for rnd in range(method.jump_rounds):
            bad = _jump_intervals(raw, problem)
            if not np.any(bad):
                break
            mesh = split_intervals(raw.mesh, bad, parts=method.jump_split)
            try:
                raw = transcribe_and_solve(problem, mesh=mesh, degree=raw.tables.degree,
                                           guess=_guess_from(raw), **kw)
            except (ConvergenceError, InfeasibleError):
                break
            history.append(_history(raw, f"mesh refinement at control jumps {rnd + 1}"))
        nref = method.refine_intervals or method.intervals
        if shooting:
            raw, refined = refine_structure(
                problem, raw=raw, solve_nlp=transcribe_and_solve, guess_from=_guess_from,
                history=history, record=_history, rounds=method.max_rounds, intervals=nref,
                kw=dict(kw, max_iter=method.refine_max_iter,
                        wall_time=max(1.0, 1.5 * max(h["time"] for h in history))))
        else:
            raw, refined = _collocation_structure(problem, raw, method, transcribe_and_solve,
                                                  history, kw, nref)
    solution = SlewSolution(raw=raw, history=history)
    ver = verify(solution)
    # mesh refinement for path violations between nodes / final-condition error; path
    # bounds are backed off by twice the measured violation (the verification always
    # uses the original bounds)
    design = problem
    for rnd in range(method.mesh_rounds):
        if ver.final_error_rel <= method.verify_tol and ver.path_violation_rel <= method.verify_tol:
            break
        bad = _bad_intervals(solution, tol=method.verify_tol)
        if ver.final_error_rel > method.verify_tol or not np.any(bad):
            bad[:] = True
        else:
            design = _backed_off(design, problem, solution)
        mesh = split_intervals(raw.mesh, bad, parts=2)
        try:
            raw_new = transcribe_and_solve(design, mesh=mesh, degree=raw.tables.degree,
                                           guess=_guess_from(raw),
                                           **dict(kw, max_iter=method.refine_max_iter,
                                                        wall_time=_budget(history)))
        except (ConvergenceError, InfeasibleError):
            break
        raw_new.problem = problem
        history.append(_history(raw_new, f"mesh refinement {rnd + 1}"))
        raw = raw_new
        solution = SlewSolution(raw=raw, history=history)
        ver = verify(solution)
    convergence = None
    if shooting and method.refine and method.convergence_rounds > 0:
        raw_c, convergence = convergence_check(
            design, raw=raw, solve_nlp=transcribe_and_solve, guess_from=_guess_from,
            history=history, record=_history,
            rounds=method.convergence_rounds if refined else 1,
            tol=method.convergence_tol,
            where=None if refined else (lambda r: _jump_intervals(r, problem)),
            extra_rounds=3 if refined else method.convergence_rounds - 1,
            budget=method.convergence_budget,
            kw=dict(kw, max_iter=method.refine_max_iter, wall_time=_budget(history)))
        raw_c.problem = problem
        sol_c = SlewSolution(raw=raw_c, history=history)
        ver_c = verify(sol_c)
        if ver_c.passed(max(method.verify_tol, 1e-6)) or not ver.passed(max(method.verify_tol, 1e-6)):
            raw, solution, ver = raw_c, sol_c, ver_c
    solution.verification = ver
    solution.convergence = convergence
    ok = ver.passed(max(method.verify_tol, 1e-6))
    if not ok:
        solution.status = "verification-failed"
    elif not (refined or problem.time.fixed or not method.refine):
        solution.status = "optimal-unrefined"
    elif convergence is not None and convergence["change_rel"] > method.optimal_tol:
        solution.status = "optimal-unconverged"
    else:
        solution.status = "optimal"
    solution.solve_time = _time.perf_counter() - t0
    return solution


def _transcriber(problem: SlewProblem, method: Collocation):
    """The NLP builder: exact shooting for linear dynamics (``"auto"``), else collocation."""
    kind = method.transcription
    if kind not in ("auto", "shooting", "collocation"):
        raise InputError("expected 'auto', 'shooting' or 'collocation'", item="method",
                         field="transcription")
    linear = problem.dynamics.linear is not None and not problem.nonlinear_path
    if kind == "shooting" and not linear:
        raise InputError("exact shooting needs linear dynamics without nonlinear path "
                         "constraints", item="method", field="transcription")
    if kind == "collocation" or not linear:
        return _collocation_solve

    def shooting(prob, *, mesh, degree=None, **kw):
        return shoot_and_solve(prob, mesh=mesh, samples=method.path_samples, **kw)

    return shooting


def _collocation_structure(problem, raw, method, transcribe_and_solve, history, kw, nref):
    """Switch-time refinement of the collocation transcription (reads the arcs, re-solves)."""
    m = problem.n_controls
    refined = False
    best = raw
    signature = None
    for rnd in range(method.max_rounds):
        arcs = [control_arcs(U_k=raw.U[k], lo=problem.control_lower[k],
                             hi=problem.control_upper[k], t_nodes=raw.t_nodes)
                for k in range(m)]
        new_mesh = structure_mesh(arcs_per_control=arcs, t_final=raw.t_final,
                                  intervals=nref)
        if new_mesh is None:
            break
        sig = tuple(p.modes for p in new_mesh.phases)
        if sig == signature:
            refined = True
            break
        signature = sig
        try:
            raw_new = transcribe_and_solve(problem, mesh=new_mesh, degree=method.refine_degree,
                                           guess=_guess_from(raw),
                                           **dict(kw, max_iter=method.refine_max_iter,
                                                    wall_time=_budget(history)))
        except (ConvergenceError, InfeasibleError):
            break
        history.append(_history(raw_new, f"switch-time refinement {rnd + 1}"))
        raw = raw_new
        if raw.objective <= best.objective * (1 + 1e-9):
            best = raw
        else:  # the structure read from the mesh did not improve: stop refining
            break
    else:
        refined = True
    if best.objective < raw.objective * (1 - 1e-9):
        raw = best  # a later structure was worse: keep the best verified candidate
        refined = False

    return raw, refined


def _budget(history) -> float:
    """Wall-time limit of a refinement solve: 5x the slowest solve so far, at least 2 s."""
    return max(2.0, 5.0 * max(h["time"] for h in history))


def _backed_off(design: SlewProblem, original: SlewProblem, solution) -> SlewProblem:
    """``design`` with each violated path bound tightened by twice its dense violation."""
    from flexdyn.slew.problem import LinearConstraint
    from flexdyn.slew.verify import propagate as _prop

    raw = solution.raw
    t, X = _prop(original.dynamics, x0=raw.X[:, 0], t_nodes=raw.t_nodes, U=raw.U, substeps=16)
    new = []
    for c_design, c in zip(design.path, original.path):
        Y = c.G @ X
        over_hi = np.maximum(np.max(Y, axis=1) - c.upper, 0.0)
        over_lo = np.maximum(c.lower - np.min(Y, axis=1), 0.0)
        new.append(LinearConstraint(name=c.name, G=c.G, lower=c_design.lower + 2 * over_lo,
                                    upper=c_design.upper - 2 * over_hi))
    return design.with_changes(path=tuple(new))


def _jump_intervals(raw, problem) -> np.ndarray:
    """Intervals next to a control jump (> 2 % of the control's range) or partly at a bound."""
    U = raw.U
    N = U.shape[1]
    bad = np.zeros(N, dtype=bool)
    lo, hi = problem.control_lower, problem.control_upper
    for k in range(U.shape[0]):
        rng = hi[k] - lo[k] if np.isfinite(hi[k] - lo[k]) else max(np.ptp(U[k]), 1e-12)
        jump = np.abs(np.diff(U[k])) > 0.02 * rng
        bad[:-1] |= jump
        bad[1:] |= jump
    return bad


def _bad_intervals(solution: SlewSolution, *, tol: float) -> np.ndarray:
    """Intervals whose dense propagated states violate a path constraint by > ``tol`` (rel)."""
    raw = solution.raw
    prob = solution.problem
    N = raw.U.shape[1]
    bad = np.zeros(N, dtype=bool)
    if not prob.path:
        return bad
    dyn = prob.dynamics
    sub = 16
    t, X = propagate(dyn if prob.plant is None else dyn, x0=raw.X[:, 0], t_nodes=raw.t_nodes,
                     U=raw.U, substeps=sub)
    for c in prob.path:
        v = c.violation(X) / c.scale()[:, None]
        worst = np.max(v, axis=0)
        hit = np.nonzero(worst > tol)[0]
        for j in hit:
            i = min(max((j - 1) // sub, 0), N - 1)
            bad[i] = True
            if i + 1 < N:
                bad[i + 1] = bad[i + 1] or (j % sub == 0)
    return bad
