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

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from flexdyn.slew.mesh import Mesh, RadauTables, radau_tables
from flexdyn.slew.nlp import (ConstraintStack, Scaling, add_endpoint_constraints,
                              add_path_constraint, add_time_constraint, decision_variables,
                              initial_vector, interval_row, objective, raise_failure,
                              run_ipopt, solver_options, variable_bounds)
from flexdyn.slew.problem import SlewProblem

__all__ = ["TranscriptionResult", "transcribe_and_solve"]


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
    warnings: tuple = ()     # CasADi's warnings during the solve (captured)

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
                         verbose: bool = False,
                         scaling: Scaling | None = None) -> TranscriptionResult:
    """Build the NLP for ``mesh`` and solve it with IPOPT.

    Parameters
    ----------
    guess : callable, optional
        ``guess(t_points, t_mid) -> (X, U)`` giving state guesses at the points and
        control guesses at the interval midpoints (warm start).
    scaling : Scaling, optional
        Variable and constraint scaling (:mod:`flexdyn.slew.nlp`); default none.

    Raises
    ------
    InfeasibleError
        IPOPT reports local infeasibility; the message names the most violated
        constraint at the returned point.
    ConvergenceError
        Any other failure.
    """
    n, m = problem.n_states, problem.n_controls
    tab = radau_tables(degree)
    N = mesh.n_intervals
    P = N * degree + 1
    n_ph = len(mesh.phases)
    scaling = scaling or Scaling.identity(n, m)
    w, Xs, Us, Ts = decision_variables(n, P, m, N, n_ph, scaling)
    h, phase_of = interval_row(mesh, Ts)
    stack = ConstraintStack()
    _collocation_defects(stack, problem, tab=tab, X=Xs, U=Us, h=h, N=N, sx=scaling.x)
    add_endpoint_constraints(stack, problem, x_first=Xs[:, 0], x_last=Xs[:, P - 1],
                             sx=scaling.rows)
    for c in problem.path:
        add_path_constraint(stack, c, Xs, P, sx=scaling.rows)
    _nonlinear_path(stack, problem, X=Xs, U=Us, N=N, degree=degree)
    add_time_constraint(stack, problem, Ts, scaling)
    J = objective(problem, Ts, h, Us, scaling)

    off = n * P
    lbx, ubx = variable_bounds(problem, mesh, phase_of, w.numel(), off, m, N)
    durations0 = np.array([p.duration_guess for p in mesh.phases], dtype=float)
    h0 = mesh.interval_lengths(durations0)
    tmid = np.concatenate([[0.0], np.cumsum(h0)[:-1]]) + 0.5 * h0
    x0 = initial_vector(problem, guess, _point_times(h0, tab.tau), tmid, lbx, ubx, off, m,
                        N, durations0)
    opts = solver_options(tol=tol, max_iter=max_iter, verbose=verbose,
                          ipopt_options=ipopt_options)
    out = run_ipopt("slew", w=w, J=J, stack=stack, x0=x0, lbx=lbx, ubx=ubx, opts=opts,
                    scaling=scaling, n_points=P, N=N, n_phases=n_ph)
    result = _collocation_result(problem, mesh, tab, out, stack)
    if not result.success:
        raise_failure(problem, out.status, out.iterations, out.g, stack.lower, stack.upper,
                      stack.blocks)
    return result


def _collocation_defects(stack, problem, *, tab, X, U, h, N, sx):
    r"""Radau defects :math:`\sum_r C_{rj} x_{i,r} - h_i f(x_{i,j}, u_i)`, one block per point ``j``."""
    import casadi as ca

    n, d = problem.n_states, tab.degree
    fmap = problem.dynamics.casadi_function().map(N)
    for j in range(1, d + 1):
        acc = 0
        for r in range(d + 1):
            acc = acc + tab.C[r, j] * X[:, r: r + (N - 1) * d + 1: d]
        xj = X[:, j: j + (N - 1) * d + 1: d]
        defect = acc - ca.repmat(h, n, 1) * fmap(xj, U)
        stack.add(f"dynamics (collocation point {j})", defect, 0.0, 0.0, "defect",
                  scale=np.tile(sx, N))


def _nonlinear_path(stack, problem, *, X, U, N, degree):
    """Nonlinear path constraints ``c(x, u)`` at every collocation point (unscaled)."""
    import casadi as ca

    if not problem.nonlinear_path:
        return
    n, m, d = problem.n_states, problem.n_controls, degree
    xs_ = ca.SX.sym("x", n)
    us_ = ca.SX.sym("u", m)
    Upts = ca.mtimes(U, ca.DM(np.kron(np.eye(N), np.ones((1, d)))))  # u at each point
    for c in problem.nonlinear_path:
        cf = ca.Function("c", [xs_, us_], [ca.vertcat(c.builder(xs_, us_))]).map(N * d)
        stack.add(c.name, cf(X[:, 1:], Upts), np.tile(c.lower, N * d),
                  np.tile(c.upper, N * d), "nonlinear path")


def _collocation_result(problem, mesh, tab, out, stack) -> TranscriptionResult:
    r"""Unpack an IPOPT outcome; costates :math:`\lambda_{ij} = -\mu_{ij} / b_j`."""
    n, m = problem.n_states, problem.n_controls
    N, d = mesh.n_intervals, tab.degree
    P = N * d + 1
    off = n * P
    X = out.w[:off].reshape(P, n).T
    U = out.w[off: off + m * N].reshape(N, m).T
    T = out.w[off + m * N:]
    mu = np.zeros((n, N, d))
    for j in range(1, d + 1):
        _, _, a, b = stack.blocks[j - 1]
        mu[:, :, j - 1] = out.lam_g[a:b].reshape(N, n).T
    hh = mesh.interval_lengths(T)
    return TranscriptionResult(
        problem=problem, mesh=mesh, tables=tab, X=X, U=U, durations=T, h=hh,
        t_points=_point_times(hh, tab.tau), costates=-mu / tab.b[None, None, :],
        status=out.status, success=out.success, iterations=out.iterations,
        solve_time=out.solve_time, objective=out.objective, blocks=stack.blocks,
        warnings=out.warnings)
