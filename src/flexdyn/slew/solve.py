r"""The transcription method object and the solve driver (problem -> method -> solution).

:class:`Collocation` holds the method's settings; :func:`solve` runs

1. feasibility pre-checks (contradictory bounds, endpoint states outside path
   constraints, targets outside the reachable subspace, a final-time bound below the
   minimum-energy bound of :mod:`flexdyn.slew.reachability`) that raise
   :class:`~flexdyn.errors.InfeasibleError` naming the constraint;
2. a solve on a uniform mesh spanning the final-time guess (given, or derived from the
   problem), with the NLP scaled by the problem's magnitudes: ``intervals`` x Radau degree
   ``degree``, and at least ``intervals_per_period`` intervals per period of the fastest
   oscillatory mode of linear dynamics (:func:`first_intervals`). An interval that spans
   several periods of a stiff mode makes the exact zero-order hold
   :math:`\Gamma(h) = \int_0^h e^{As} B\, ds` wind round as ``h`` changes, the NLP turns
   oscillatory in the final time, and IPOPT can stop at a point of local infeasibility;
   a failure that IPOPT calls infeasible is then confirmed (:meth:`_Run.confirm_infeasible`)
   on the convex fixed-time problems before it is reported: when one of them has a
   solution, the minimum-time problem is re-solved from it and infeasibility is never
   claimed;
3. switch-time refinement (:mod:`flexdyn.slew.refine`) repeated until the control
   structure is stable, warm-started from the previous solve;
4. mesh refinement where the propagated trajectory violates a path constraint
   between the nodes or the final-condition error exceeds ``verify_tol``;
5. verification (:func:`flexdyn.slew.verify.verify`), always attached.

A failed solve with a finite ``time.upper`` is re-solved without it: if the minimum
time is above the bound, the error names the bound. Every budget is a count.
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
from flexdyn.slew.problem import SlewProblem, TimeSpec
from flexdyn.slew.reachability import (GUESS_FACTOR, check_reachable, problem_scaling,
                                       time_estimate, time_lower_bound)
from flexdyn.slew.refine import control_arcs, split_intervals, structure_mesh
from flexdyn.slew.solution import SlewSolution
from flexdyn.slew.verify import propagate, verify

__all__ = ["Collocation", "solve", "check_consistency", "check_time_bound"]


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
        IPOPT iteration limit (first solve); a refinement solve may take twice the
        iterations of the most demanding solve so far, at least 60 and at most
        ``refine_max_iter`` (one that does not converge is discarded and recorded). Budgets
        are counts, never wall-clock time, so the answer does not depend on machine load.
    transcription : {"auto", "shooting", "collocation"}
        ``"auto"``: exact-discretization shooting (:mod:`flexdyn.slew.shooting`) for
        linear dynamics, Radau collocation otherwise.
    path_samples : tuple of float
        Shooting: fractions of each interval where path constraints are also imposed.
    convergence_rounds, convergence_tol, convergence_max_intervals : int, float, int
        Shooting: interval-halving rounds of the convergence check
        (:func:`flexdyn.slew.arcs.convergence_check`), its stopping tolerance on the
        relative change of ``t_f``, and the largest mesh on which up to three more
        rounds may run (every budget is a count, never a wall-clock time, so that an
        answer does not depend on the machine's load).
    optimal_tol : float
        Status ``"optimal"`` needs the last observed relative change of ``t_f`` below
        this; otherwise ``"optimal-unconverged"`` (the change is in ``convergence``).
    scale : bool
        Scale the NLP's variables and constraints by the problem's own magnitudes
        (:func:`flexdyn.slew.reachability.problem_scaling`: the final-time guess, the
        control bounds, the states of the minimum-energy transfer), so that a problem
        and its nondimensional form are solved alike.
    intervals_per_period : float
        The first mesh has at least this many intervals per period of the fastest
        oscillatory mode of linear dynamics (:func:`first_intervals`; 0 switches it off).
    max_first_intervals : int
        Cap on the intervals of the first mesh.
    feasibility_rounds : int
        Fixed-time problems tried (at ``t_guess * 2^k``, within the time bounds) before an
        IPOPT infeasibility verdict on the first solve of linear dynamics is reported
        (:meth:`_Run.confirm_infeasible`).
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
    convergence_max_intervals: int = 1000
    scale: bool = True
    intervals_per_period: float = 2.0
    max_first_intervals: int = 2000
    feasibility_rounds: int = 3


def first_intervals(problem: SlewProblem, method: Collocation, t_final: float) -> int:
    r"""Intervals of the first uniform mesh over ``t_final``.

    ``max(intervals, ceil(intervals_per_period * omega_max * t_final / (2 pi)))`` with
    :math:`\omega_{max} = \max_k |\mathrm{Im}\,\lambda_k(A)|` for linear dynamics (the
    default of 2 per period keeps :math:`\omega_{max} h \le \pi`, where the zero-order
    hold of every mode is a rotation of less than half a turn), at most
    ``max_first_intervals``; ``intervals`` for nonlinear dynamics.
    """
    n = int(method.intervals)
    lin = problem.dynamics.linear
    if lin is None or method.intervals_per_period <= 0 or not np.isfinite(t_final):
        return n
    w = float(np.max(np.abs(np.linalg.eigvals(np.asarray(lin[0], float)).imag), initial=0.0))
    need = int(np.ceil(method.intervals_per_period * w * t_final / (2.0 * np.pi)))
    return max(n, min(need, int(method.max_first_intervals)))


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


def _discarded(label, mesh, exc):
    """History entry of a refinement solve that failed (the previous solve is kept)."""
    return {"step": f"{label} (discarded)", "intervals": mesh.n_intervals,
            "phases": len(mesh.phases), "error": str(exc).split(";")[0]}


def _history(raw, label):
    entry = {"step": label, "intervals": int(raw.U.shape[1]), "degree": raw.tables.degree,
             "phases": len(raw.mesh.phases), "t_final": raw.t_final,
             "objective": raw.objective, "ipopt_status": raw.status,
             "iterations": raw.iterations, "time": raw.solve_time}
    if getattr(raw, "warnings", ()):
        entry["warnings"] = list(raw.warnings)  # CasADi's, captured (never printed)
    return entry


def _time_guess(problem: SlewProblem) -> float:
    """``time.guess``; else the fixed time; else :data:`~flexdyn.slew.reachability.GUESS_FACTOR`
    x the minimum-energy time estimate (10 when there is none), within the time bounds."""
    if problem.time.guess is not None:
        return float(problem.time.guess)
    if problem.time.fixed:
        return float(problem.time.lower)
    est = time_estimate(problem)
    g = 10.0 if est is None else GUESS_FACTOR * est
    return float(min(max(g, problem.time.lower), problem.time.upper))


def check_time_bound(problem: SlewProblem) -> None:
    """Raise :class:`InfeasibleError` naming the final-time bound when it is below a
    proven lower bound on the minimum time (:func:`~flexdyn.slew.reachability.time_lower_bound`)."""
    if not np.isfinite(problem.time.upper):
        return
    lb = time_lower_bound(problem)
    if lb is None or problem.time.upper >= lb * (1 - 1e-6):
        return
    raise InfeasibleError(
        f"problem '{problem.name}': {_time_bound_words(problem)} is below the minimum "
        f"time: every control within the bounds needs t_f >= {_floor(lb)} "
        f"(minimum-energy bound)", advice="raise time.upper or the control bounds")


def _time_bound_words(problem: SlewProblem) -> str:
    t = problem.time
    return f"the fixed final time {t.upper:g}" if t.fixed else \
        f"the final-time upper bound {t.upper:g}"


def _floor(x: float, digits: int = 4) -> str:
    """``x`` rounded down to ``digits`` significant digits (a bound stays a bound)."""
    e = int(np.floor(np.log10(abs(x)))) - digits + 1
    return f"{np.floor(x / 10.0 ** e) * 10.0 ** e:.{max(-e, 0)}f}"


def _diagnose_time_bound(problem: SlewProblem, method, exc) -> None:
    """After a failed solve with a finite ``time.upper``: solve without it; if the minimum
    time exceeds the bound, raise an error naming the bound instead of ``exc``."""
    if not np.isfinite(problem.time.upper):
        return
    free = problem.with_changes(time=TimeSpec(guess=problem.time.guess, lower=0.0))
    try:
        t_min = solve(free, method=method).t_final
    except (ConvergenceError, InfeasibleError):
        return
    if t_min > problem.time.upper * (1 + 1e-9):
        raise InfeasibleError(
            f"problem '{problem.name}': {_time_bound_words(problem)} is below the minimum "
            f"time {t_min:.6g} (solved without the bound)",
            advice="raise time.upper or the control bounds") from exc


def solve(problem: SlewProblem, *, method: Collocation | None = None,
          warm_start: SlewSolution | None = None) -> SlewSolution:
    """Solve ``problem`` with ``method`` (default :class:`Collocation`); always verified.

    Raises
    ------
    InfeasibleError
        Contradictory constraints or no feasible trajectory (names the constraint or
        the time bound); status ``"uncontrollable"`` for a target the controls cannot
        reach (names the coordinates).
    ConvergenceError
        IPOPT failed for another reason.
    """
    method = method or Collocation()
    if problem.arm is not None:      # a model-file arm: also verified on the exact arm
        from flexdyn.slew.chain import solve_on_arm

        return solve_on_arm(problem, method=method, warm_start=warm_start)
    check_consistency(problem)
    check_reachable(problem)
    check_time_bound(problem)
    t0 = _time.perf_counter()
    try:
        if problem.has_rate_bounds:
            sol = _solve_rate_bounded(problem, method, warm_start)
        else:
            sol = _Run(problem, method, warm_start).solve()
    except (ConvergenceError, InfeasibleError) as exc:
        if warm_start is None:
            _diagnose_time_bound(problem, method, exc)
        raise
    sol.solve_time = _time.perf_counter() - t0
    return sol


def _solve_rate_bounded(problem, method, warm_start) -> SlewSolution:
    """Solve the augmented problem (:mod:`flexdyn.slew.rates`); the final-time guess comes
    from the original problem (its control bounds), which the augmentation keeps only as
    path constraints."""
    from dataclasses import replace

    from flexdyn.slew.rates import augment_rates

    aug = augment_rates(problem)
    if aug.time.guess is None and not aug.time.fixed:
        aug = aug.with_changes(time=replace(aug.time, guess=_time_guess(problem)))
    sol = _Run(aug, method, warm_start).solve()
    sol.original = problem
    return sol


class _Run:
    """One solve of a problem without rate bounds: the steps of :func:`solve` in order."""

    def __init__(self, problem: SlewProblem, method: Collocation, warm_start=None):
        self.problem, self.method, self.warm_start = problem, method, warm_start
        self.nlp = _transcriber(problem, method)
        self.shooting = self.nlp is not _collocation_solve
        self.t_guess = warm_start.t_final if warm_start is not None else _time_guess(problem)
        self.kw = dict(tol=method.tol, max_iter=method.max_iter, verbose=method.verbose)
        if method.scale:
            self.kw["scaling"] = problem_scaling(problem, self.t_guess)
        self.history = []

    @property
    def refine_kw(self) -> dict:
        """Solver options of a refinement solve: the iteration budget grows with the
        hardest solve so far (2x its iterations, 60 to ``refine_max_iter``)."""
        done = [h["iterations"] for h in self.history if h.get("iterations", -1) >= 0]
        budget = min(self.method.refine_max_iter, max(60, 2 * max(done, default=20)))
        return dict(self.kw, max_iter=budget)

    def solve(self) -> SlewSolution:
        problem, method = self.problem, self.method
        raw = self.first_solve(self.warm_start)
        refined = False
        if method.refine and not problem.time.fixed:
            raw = self.split_at_jumps(raw)
            raw, refined = self.arc_structure(raw)
        raw, design, solution, ver = self.refine_for_verification(raw)
        convergence = None
        if self.shooting and method.refine and method.convergence_rounds > 0:
            raw, solution, ver, convergence = self.check_convergence(raw, design, refined,
                                                                     solution, ver)
        solution.verification = ver
        solution.convergence = convergence
        solution.status = self.status(ver, refined, convergence)
        return solution

    def first_solve(self, warm_start):
        """A warm-started solve on the previous mesh, or one on a uniform mesh."""
        problem, method = self.problem, self.method
        if warm_start is not None:
            raw = self.nlp(problem, mesh=warm_start.raw.mesh,
                           degree=warm_start.raw.tables.degree,
                           guess=_guess_from(warm_start.raw), **self.kw)
        else:
            mesh = Mesh.uniform(intervals=first_intervals(problem, method, self.t_guess),
                                n_controls=problem.n_controls, t_final=self.t_guess)
            try:
                raw = self.nlp(problem, mesh=mesh, degree=method.degree, **self.kw)
            except InfeasibleError as exc:
                return self.confirm_infeasible(exc)
        self.history.append(_history(raw, "uniform"))
        return raw

    def confirm_infeasible(self, exc):
        r"""After IPOPT called the first solve infeasible: look for a feasible trajectory.

        IPOPT's verdict is local (its restoration phase stopped at a minimum of the
        constraint violation); on a nonconvex NLP it proves nothing. With linear dynamics
        and the final time fixed at :math:`T`, the minimum-effort problem
        (:math:`\min \int u^T u\,dt` under the same constraints) is convex, so its
        verdict is global for that mesh. It is solved at
        :math:`T = t_{guess} 2^k`, ``k < feasibility_rounds``, within the time bounds.
        The first one that has a solution warm-starts the minimum-time solve (history
        step ``uniform (from the fixed-time solve at t_f = T)``); if that solve still
        fails, the error is a :class:`ConvergenceError` saying that a feasible
        trajectory exists. When every fixed-time problem is infeasible too, ``exc`` is
        raised (the original verdict, now confirmed at those times).
        """
        from dataclasses import replace

        from flexdyn.slew.problem import Objective

        problem, method = self.problem, self.method
        if problem.dynamics.linear is None or problem.nonlinear_path:
            raise exc     # nonlinear: no convex fixed-time problem to confirm it on
        lo, hi = problem.time.lower, problem.time.upper
        times = []
        for k in range(max(int(method.feasibility_rounds), 0)):
            T = float(min(max(self.t_guess * 2.0 ** k, lo), hi))
            if T > 0 and T not in times:
                times.append(T)
        su = self.kw["scaling"].u if "scaling" in self.kw else np.ones(problem.n_controls)
        for T in times:
            fixed = problem.with_changes(
                time=TimeSpec(guess=T, lower=T, upper=T),
                objective=Objective(time=0.0, effort=1.0 / (T * float(np.sum(su ** 2)))))
            mesh = Mesh.uniform(intervals=first_intervals(problem, method, T),
                                n_controls=problem.n_controls, t_final=T)
            kw = dict(self.kw)
            if method.scale:
                kw["scaling"] = problem_scaling(problem, T)
            try:
                feas = self.nlp(fixed, mesh=mesh, degree=method.degree, **kw)
            except (ConvergenceError, InfeasibleError) as e2:
                self.history.append(_discarded(f"feasibility check at t_f = {T:.6g}", mesh, e2))
                continue
            self.history.append(_history(feas, f"feasibility check at t_f = {T:.6g}"))
            label = f"uniform (from the fixed-time solve at t_f = {T:.6g})"
            try:
                raw = self.nlp(problem, mesh=mesh, degree=method.degree,
                               guess=_guess_from(feas), **kw)
            except (ConvergenceError, InfeasibleError) as e3:
                raise ConvergenceError(
                    f"the minimum-time solve of problem '{problem.name}' failed ("
                    f"{e3.message.split(';')[0]}), but the problem is "
                    f"feasible: a trajectory meeting every constraint exists at t_f = {T:.6g}",
                    advice="give a better final-time guess or more intervals") from exc
            self.history.append(_history(raw, label))
            return raw
        raise exc

    def split_at_jumps(self, raw):
        """Split the intervals at control jumps, ``jump_rounds`` times (before reading arcs)."""
        method = self.method
        for rnd in range(method.jump_rounds):
            bad = _jump_intervals(raw, self.problem)
            if not np.any(bad):
                break
            mesh = split_intervals(raw.mesh, bad, parts=method.jump_split)
            label = f"mesh refinement at control jumps {rnd + 1}"
            try:
                raw = self.nlp(self.problem, mesh=mesh, degree=raw.tables.degree,
                               guess=_guess_from(raw), **self.kw)
            except (ConvergenceError, InfeasibleError) as exc:
                self.history.append(_discarded(label, mesh, exc))
                break
            self.history.append(_history(raw, label))
        return raw

    def arc_structure(self, raw):
        """Switch-time (arc-structure) refinement; returns ``(raw, refined)``."""
        method = self.method
        nref = method.refine_intervals or method.intervals
        if self.shooting:
            return refine_structure(
                self.problem, raw=raw, solve_nlp=self.nlp, guess_from=_guess_from,
                history=self.history, record=_history, rounds=method.max_rounds,
                intervals=nref, kw=self.refine_kw)
        return _collocation_structure(self.problem, raw, method, self.nlp, self.history,
                                      self.refine_kw, nref)

    def refine_for_verification(self, raw):
        """Mesh refinement for path violations between nodes / final-condition error.

        Path bounds are backed off by twice the measured violation (the verification
        always uses the original bounds). Returns ``(raw, design, solution, ver)``.
        """
        problem, method = self.problem, self.method
        tol = method.verify_tol
        solution = SlewSolution(raw=raw, history=self.history)
        ver = verify(solution)
        design = problem
        for rnd in range(method.mesh_rounds):
            if ver.final_error_rel <= tol and ver.path_violation_rel <= tol:
                break
            bad = _bad_intervals(solution, tol=tol)
            if ver.final_error_rel > tol or not np.any(bad):
                bad[:] = True
            else:
                design = _backed_off(design, problem, solution)
            mesh = split_intervals(raw.mesh, bad, parts=2)
            try:
                raw_new = self.nlp(design, mesh=mesh, degree=raw.tables.degree,
                                   guess=_guess_from(raw), **self.refine_kw)
            except (ConvergenceError, InfeasibleError) as exc:
                self.history.append(_discarded(f"mesh refinement {rnd + 1}", mesh, exc))
                break
            raw_new.problem = problem
            self.history.append(_history(raw_new, f"mesh refinement {rnd + 1}"))
            raw = raw_new
            solution = SlewSolution(raw=raw, history=self.history)
            ver = verify(solution)
        return raw, design, solution, ver

    def check_convergence(self, raw, design, refined, solution, ver):
        """Interval halving (:func:`~flexdyn.slew.arcs.convergence_check`); the finer
        solve is kept when it verifies (or the coarser one did not)."""
        problem, method = self.problem, self.method
        raw_c, convergence = convergence_check(
            design, raw=raw, solve_nlp=self.nlp, guess_from=_guess_from,
            history=self.history, record=_history,
            rounds=method.convergence_rounds if refined else 1,
            tol=method.convergence_tol,
            where=None if refined else (lambda r: _jump_intervals(r, problem)),
            extra_rounds=3 if refined else method.convergence_rounds - 1,
            max_intervals=method.convergence_max_intervals, kw=self.refine_kw)
        raw_c.problem = problem
        sol_c = SlewSolution(raw=raw_c, history=self.history)
        ver_c = verify(sol_c)
        tol = max(method.verify_tol, 1e-6)
        if ver_c.passed(tol) or not ver.passed(tol):
            return raw_c, sol_c, ver_c, convergence
        return raw, solution, ver, convergence

    def status(self, ver, refined, convergence) -> str:
        """``verification-failed``, ``optimal-unrefined``, ``optimal-unconverged`` or ``optimal``."""
        method = self.method
        if not ver.passed(max(method.verify_tol, 1e-6)):
            return "verification-failed"
        if not (refined or self.problem.time.fixed or not method.refine):
            return "optimal-unrefined"
        if convergence is not None and convergence["change_rel"] > method.optimal_tol:
            return "optimal-unconverged"
        return "optimal"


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
                                           guess=_guess_from(raw), **kw)
        except (ConvergenceError, InfeasibleError) as exc:
            history.append(_discarded(f"switch-time refinement {rnd + 1}", new_mesh, exc))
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
