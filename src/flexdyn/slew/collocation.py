r"""Direct collocation (Radau IIA) transcription of a :class:`SlewProblem` on a mesh.

For interval ``i`` of length ``h_i`` with states ``x_{i,0..d}`` (``x_{i,0} = x_{i-1,d}``)
and a constant control ``u_i`` the defects are

.. math:: \sum_{r=0}^{d} C_{rj} x_{i,r} - h_i f(x_{i,j}, u_i) = 0,\quad j = 1..d,

the quadrature of the effort is :math:`\sum_i h_i u_i^T u_i`, and the path constraints
are imposed at every point. ``h_i = T_k \phi_i`` with the phase durations ``T_k``
decision variables. The dynamics are an SX ``Function`` mapped over the intervals
(dependencies.md: inline MX graphs were ~20x slower). IPOPT's ``bound_relax_factor``
is 0 so that bang-bang answers are not biased (dependencies.md).

Costates (Pontryagin, :math:`H = w_e u^Tu + \lambda^T f`) are estimated from the
defect multipliers :math:`\mu_{ij}` as :math:`\lambda_{ij} = -\mu_{ij} / b_j`
(quadrature-consistent discrete adjoint of the Radau scheme).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from flexdyn.errors import ConvergenceError, InfeasibleError
from flexdyn.slew.mesh import Mesh, RadauTables, radau_tables
from flexdyn.slew.problem import SlewProblem

__all__ = ["TranscriptionResult", "transcribe_and_solve"]

def variable_bounds(problem, mesh, phase_of, size, off, m, N):
    """Bounds on the NLP variables: controls free within their bounds, or fixed at a bound
    on bang arcs of a structured mesh; the trailing phase durations non-negative."""
    lbx = np.full(size, -np.inf)
    ubx = np.full(size, np.inf)
    ulo, uhi = problem.control_lower, problem.control_upper
    for i in range(N):
        modes = mesh.phases[phase_of[i]].modes
        for k in range(m):
            idx = off + i * m + k
            if modes[k] == "lower":
                lbx[idx] = ubx[idx] = ulo[k]
            elif modes[k] == "upper":
                lbx[idx] = ubx[idx] = uhi[k]
            else:
                lbx[idx], ubx[idx] = ulo[k], uhi[k]
    lbx[off + m * N:] = 0.0
    return lbx, ubx


def initial_vector(problem, guess, t_states, tmid, lbx, ubx, off, m, N, durations0):
    """Initial NLP vector: a warm start ``guess(t_states, tmid)`` or a straight line between
    the endpoint guesses with zero controls; controls clipped to their bounds."""
    if guess is not None:
        X0, U0 = guess(t_states, tmid)
    else:
        xa = problem.endpoint_guess("initial")
        xb = problem.endpoint_guess("final")
        s = t_states / max(t_states[-1], 1e-12)
        X0 = xa[:, None] * (1 - s) + xb[:, None] * s
        U0 = np.zeros((m, N))
    U0 = np.clip(np.asarray(U0, float), lbx[off: off + m * N].reshape(N, m).T,
                 ubx[off: off + m * N].reshape(N, m).T)
    return np.concatenate([np.asarray(X0, float).ravel(order="F"), U0.ravel(order="F"),
                           durations0])


def solver_options(*, tol, max_iter, verbose, ipopt_options, extra=None):
    """IPOPT options shared by the transcriptions (``bound_relax_factor`` 0: unbiased
    bang-bang answers; adaptive barrier), then ``extra`` and the user's overrides.

    The only budget is the iteration count ``max_iter``: no wall-clock limit, so an
    answer never depends on the machine's load."""
    opts = {"ipopt.print_level": 5 if verbose else 0, "print_time": False,
            "ipopt.sb": "yes", "ipopt.tol": tol, "ipopt.max_iter": max_iter,
            "ipopt.bound_relax_factor": 0.0, "ipopt.mu_strategy": "adaptive",
            "ipopt.acceptable_tol": max(tol * 100, 1e-8), "ipopt.acceptable_iter": 10}
    opts.update(extra or {})
    for key, val in (ipopt_options or {}).items():
        opts[key if "." in key else f"ipopt.{key}"] = val
    return opts


def raise_failure(problem, status, iterations, gval, lb, ub, blocks):
    """Turn a failed IPOPT solve into :class:`InfeasibleError` (naming the most violated
    constraint block) or :class:`ConvergenceError`."""
    viol = np.maximum(np.maximum(lb - gval, gval - ub), 0.0)
    worst, worst_v = None, 0.0
    for name, kind, a, b in blocks:
        v = float(np.max(viol[a:b])) if b > a else 0.0
        if v > worst_v:
            worst, worst_v = (name, kind), v
    if status in _INFEASIBLE_STATUSES:
        where = f"'{worst[0]}' ({worst[1]}) violated by {worst_v:.3g}" if worst else \
            "no single constraint stands out"
        raise InfeasibleError(
            f"problem '{problem.name}' has no feasible solution: IPOPT {status}; "
            f"most violated constraint: {where}",
            advice="check that the bounds can reach the target (control/state "
                   "bounds, final-time limits) and that constraints do not contradict")
    raise ConvergenceError(f"IPOPT stopped with {status} after {iterations} "
                           f"iterations on problem '{problem.name}'",
                           advice="give a better final-time guess or more intervals")


_INFEASIBLE_STATUSES = {"Infeasible_Problem_Detected", "Restoration_Failed",
                        "Error_In_Step_Computation", "Not_Enough_Degrees_Of_Freedom"}


@dataclass(eq=False)
class TranscriptionResult:
    """Raw numbers of one NLP solve on one mesh (see :mod:`flexdyn.slew.solution`)."""

    problem: SlewProblem
    mesh: Mesh
    tables: RadauTables
    X: np.ndarray            # (n, N*d + 1) states at all points
    U: np.ndarray            # (m, N) piecewise-constant controls
    durations: np.ndarray    # (phases,)
    h: np.ndarray            # (N,)
    t_points: np.ndarray     # (N*d + 1,)
    costates: np.ndarray     # (n, N, d) at the collocation points
    status: str
    success: bool
    iterations: int
    solve_time: float
    objective: float
    blocks: list = field(default_factory=list)

    @property
    def t_final(self) -> float:
        return float(np.sum(self.durations))

    @property
    def t_nodes(self) -> np.ndarray:
        """Interval boundaries (shape ``(N+1,)``)."""
        return np.concatenate([[0.0], np.cumsum(self.h)])


def _point_times(h: np.ndarray, tau: np.ndarray) -> np.ndarray:
    d = tau.size - 1
    starts = np.concatenate([[0.0], np.cumsum(h)[:-1]])
    t = (starts[:, None] + h[:, None] * tau[None, 1:]).ravel()
    return np.concatenate([[0.0], t]) if d else t


def transcribe_and_solve(problem: SlewProblem, *, mesh: Mesh, degree: int,
                         guess: Callable | None = None, tol: float = 1e-10,
                         max_iter: int = 3000, ipopt_options: dict | None = None,
                         verbose: bool = False) -> TranscriptionResult:
    """Build the NLP for ``mesh`` and solve it with IPOPT.

    Parameters
    ----------
    guess : callable, optional
        ``guess(t_points, t_mid) -> (X, U)`` giving state guesses at the points and
        control guesses at the interval midpoints (warm start).

    Raises
    ------
    InfeasibleError
        IPOPT reports local infeasibility; the message names the most violated
        constraint at the returned point.
    ConvergenceError
        Any other failure.
    """
    import casadi as ca

    dyn = problem.dynamics
    n, m = problem.n_states, problem.n_controls
    tab = radau_tables(degree)
    d = degree
    N = mesh.n_intervals
    P = N * d + 1
    n_ph = len(mesh.phases)

    Xs = ca.MX.sym("X", n, P)
    Us = ca.MX.sym("U", m, N)
    Ts = ca.MX.sym("T", n_ph)
    w = ca.vertcat(ca.vec(Xs), ca.vec(Us), Ts)

    # interval lengths as a row (1 x N): h_i = T_k * fraction_i
    frac = np.concatenate([p.fractions for p in mesh.phases])
    phase_of = mesh.interval_phase()
    sel = np.zeros((n_ph, N))
    sel[phase_of, np.arange(N)] = frac
    h = ca.mtimes(Ts.T, ca.DM(sel))  # 1 x N

    f = dyn.casadi_function()
    fmap = f.map(N)
    g, lbg, ubg, blocks = [], [], [], []

    def add(name, expr, lo, hi, kind):
        expr = ca.vec(expr)
        k = expr.numel()
        start = sum(e.numel() for e in g)
        g.append(expr)
        lbg.append(np.broadcast_to(np.asarray(lo, dtype=float).ravel(), (k,)).copy())
        ubg.append(np.broadcast_to(np.asarray(hi, dtype=float).ravel(), (k,)).copy())
        blocks.append((name, kind, start, start + k))

    for j in range(1, d + 1):
        acc = 0
        for r in range(d + 1):
            cols = Xs[:, r: r + (N - 1) * d + 1: d]
            acc = acc + tab.C[r, j] * cols
        xj = Xs[:, j: j + (N - 1) * d + 1: d]
        defect = acc - ca.repmat(h, n, 1) * fmap(xj, Us)
        add(f"dynamics (collocation point {j})", defect, 0.0, 0.0, "defect")

    for c in problem.initial:
        add(c.name, ca.mtimes(ca.DM(c.G), Xs[:, 0]), c.lower, c.upper, "initial")
    for c in problem.final:
        add(c.name, ca.mtimes(ca.DM(c.G), Xs[:, P - 1]), c.lower, c.upper, "final")
    for c in problem.path:
        add(c.name, ca.mtimes(ca.DM(c.G), Xs), np.tile(c.lower, P), np.tile(c.upper, P),
            "path")
    if problem.nonlinear_path:
        xs_ = ca.SX.sym("x", n)
        us_ = ca.SX.sym("u", m)
        Upts = ca.mtimes(Us, ca.DM(np.kron(np.eye(N), np.ones((1, d)))))  # u at each point
    for c in problem.nonlinear_path:
        cf = ca.Function("c", [xs_, us_], [ca.vertcat(c.builder(xs_, us_))]).map(N * d)
        add(c.name, cf(Xs[:, 1:], Upts), np.tile(c.lower, N * d), np.tile(c.upper, N * d),
            "nonlinear path")
    tl, tu = problem.time.lower, problem.time.upper
    add("final time", ca.sum1(Ts), tl, tu, "time")

    ob = problem.objective
    J = ob.time * ca.sum1(Ts)
    if ob.effort > 0:
        J = J + ob.effort * ca.sum2(h * ca.sum1(Us ** 2))

    # bounds on variables
    off = n * P
    lbx, ubx = variable_bounds(problem, mesh, phase_of, w.numel(), off, m, N)

    # initial guess
    durations0 = np.array([p.duration_guess for p in mesh.phases], dtype=float)
    h0 = mesh.interval_lengths(durations0)
    t0 = _point_times(h0, tab.tau)
    tmid = np.concatenate([[0.0], np.cumsum(h0)[:-1]]) + 0.5 * h0
    x0 = initial_vector(problem, guess, t0, tmid, lbx, ubx, off, m, N, durations0)

    opts = solver_options(tol=tol, max_iter=max_iter, verbose=verbose,
                          ipopt_options=ipopt_options)
    G = ca.vertcat(*g)
    solver = ca.nlpsol("slew", "ipopt", {"x": w, "f": J, "g": G}, opts)
    t_start = _time.perf_counter()
    res = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=np.concatenate(lbg), ubg=np.concatenate(ubg))
    elapsed = _time.perf_counter() - t_start
    stats = solver.stats()
    status = str(stats.get("return_status", "unknown"))
    wopt = np.asarray(res["x"]).ravel()
    X = wopt[:n * P].reshape(P, n).T
    U = wopt[off: off + m * N].reshape(N, m).T
    T = wopt[off + m * N:]
    lam = np.asarray(res["lam_g"]).ravel()
    gval = np.asarray(res["g"]).ravel()
    lb_all, ub_all = np.concatenate(lbg), np.concatenate(ubg)
    mu = np.zeros((n, N, d))
    for j in range(1, d + 1):
        _, _, a, b = blocks[j - 1]
        mu[:, :, j - 1] = lam[a:b].reshape(N, n).T
    costates = -mu / tab.b[None, None, :]
    hh = mesh.interval_lengths(T)
    result = TranscriptionResult(
        problem=problem, mesh=mesh, tables=tab, X=X, U=U, durations=T, h=hh,
        t_points=_point_times(hh, tab.tau), costates=costates, status=status,
        success=bool(stats.get("success", False)) or status == "Solved_To_Acceptable_Level",
        iterations=int(stats.get("iter_count", -1)), solve_time=elapsed,
        objective=float(res["f"]), blocks=blocks)
    if not result.success:
        raise_failure(problem, status, result.iterations, gval, lb_all, ub_all, blocks)
    return result
