r"""Exact-discretization multiple shooting for linear slew problems.

For :math:`\dot x = A x + B u` with a control held constant on each interval of
length :math:`h_i`, the state at the end of the interval is exact:

.. math::

    x_{i+1} = \Phi(h_i)\, x_i + \Gamma(h_i)\, u_i, \qquad
    \begin{bmatrix}\Phi(h) & \Gamma(h)\\ 0 & I\end{bmatrix}
    = \exp\left(\begin{bmatrix}A & B\\ 0 & 0\end{bmatrix} h\right)

(Van Loan 1978). The defects :math:`x_{i+1} - \Phi x_i - \Gamma u_i` are linear in
the node states and controls; only the interval lengths :math:`h_i = T_k \phi_i`
(phase durations :math:`T_k`, the switching times) enter nonlinearly, through a few
distinct exponentials: one per distinct ``(phase, fraction)`` pair, not one per
interval. The exponential is an SX expression of the scalar ``h`` (Taylor series of
degree 18 with scaling and squaring, :math:`\|A_{aug} h/2^s\|_1 \le 1` at four times
the guessed length, truncation below 1e-17 there), built separately for each
connected block of ``A`` (modal models are block diagonal, so the exponentials are
2x2 plus the inputs), so IPOPT gets exact first and second derivatives.

Path constraints are imposed at the nodes and at ``samples`` fractions inside each
interval, :math:`x(t_i + \theta h_i) = \Phi(\theta h_i) x_i + \Gamma(\theta h_i) u_i`
(exact too), so the trajectory between nodes is constrained where it bulges.

Costates: with CasADi's Lagrangian :math:`J + \mu^T g`, stationarity in
:math:`x_i` gives :math:`\mu_{i-1} = \Phi(h_i)^T \mu_i`, the exact adjoint
:math:`\lambda(t_i) = \Phi^T\lambda(t_{i+1})`; stationarity in :math:`T_k` gives
:math:`w_t + \sum_i \phi_i \lambda_{i+1}^T f(x_{i+1}, u_i) = 0` with
:math:`\lambda(t_{i+1}) = -\mu_i`, so :math:`H = \lambda^T f` equals
:math:`-w_t` on minimum-time problems (reported at the interval ends).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.slew.collocation import TranscriptionResult
from flexdyn.slew.mesh import Mesh, RadauTables
from flexdyn.slew.nlp import (ConstraintStack, Scaling, add_endpoint_constraints,
                              add_path_constraint, add_time_constraint, decision_variables,
                              initial_vector, interval_row, objective, raise_failure,
                              row_scales, run_ipopt, solver_options, variable_bounds)
from flexdyn.slew.problem import SlewProblem

__all__ = ["ShootingResult", "shoot_and_solve", "exponential_function", "blocks_of",
           "tangency_rows"]

_TAYLOR = 18
# implicit Euler ("Radau degree 1"): one point per interval, at its end
_NODE_TABLE = RadauTables(degree=1, tau=np.array([0.0, 1.0]), C=np.array([[-1.0, -1.0], [1.0, 1.0]]),
                          b=np.array([1.0]))


def blocks_of(A: np.ndarray) -> list[np.ndarray]:
    """Index sets of the connected blocks of ``A`` (``i ~ j`` when ``A_ij`` or ``A_ji`` != 0)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    S = (np.abs(A) > 0) | (np.abs(A.T) > 0)
    k, lab = connected_components(csr_matrix(S), directed=False)
    return [np.nonzero(lab == c)[0] for c in range(k)]


def exponential_function(A: np.ndarray, *, B: np.ndarray, h_max: float):
    r"""SX ``Function('zoh', [h], [Phi, Gamma])`` of the exact zero-order hold (module docstring).

    Parameters
    ----------
    A, B : ndarray
        ``(n, n)`` and ``(n, m)``.
    h_max : float
        Largest step for which the series is sized (accuracy degrades slowly beyond).
    """
    import casadi as ca

    n, m = B.shape
    h = ca.SX.sym("h")
    Phi = ca.SX(n, n)
    Gam = ca.SX(n, m)
    for idx in blocks_of(A):
        nb = idx.size
        aug = np.zeros((nb + m, nb + m))
        aug[:nb, :nb] = A[np.ix_(idx, idx)]
        aug[:nb, nb:] = B[idx]
        if not np.any(aug):
            E = ca.SX.eye(nb + m)
        else:
            norm = float(np.max(np.sum(np.abs(aug), axis=0))) * max(h_max, 1e-12)
            s = max(0, int(np.ceil(np.log2(max(norm, 1e-300)))))
            M = ca.sparsify(ca.DM(aug / 2.0 ** s)) * h
            I = ca.SX.eye(nb + m)
            E = I
            for k in range(_TAYLOR, 0, -1):  # Horner: I + M/1 (I + M/2 (I + ...))
                E = I + ca.mtimes(M, E) / k
            for _ in range(s):
                E = ca.mtimes(E, E)
        Phi[idx.tolist(), idx.tolist()] = E[:nb, :nb]
        Gam[idx.tolist(), :] = E[:nb, nb:]
    return ca.Function("zoh", [h], [Phi, Gam])


@dataclass(eq=False)
class ShootingResult(TranscriptionResult):
    """:class:`TranscriptionResult` of a shooting solve: ``X`` at the nodes, states between
    nodes by exact propagation (:meth:`state_at`)."""

    def state_at(self, t) -> np.ndarray:
        """Exact states at times ``t`` -> ``(n, len(t))``: propagated from the left node
        through the earlier samples of the same interval, one exponential per distinct
        step length (a few on a uniform grid, instead of one per sample)."""
        lin = self.problem.dynamics
        t = np.atleast_1d(np.asarray(t, dtype=float))
        nodes = self.t_nodes
        tc = np.clip(t, 0.0, nodes[-1])
        idx = np.clip(np.searchsorted(nodes, tc, side="right") - 1, 0, len(nodes) - 2)
        out = np.empty((self.X.shape[0], t.size))
        steps = {}     # exact steps by their exact length (a uniform grid has a few)
        order = np.argsort(tc, kind="stable")
        for i in np.unique(idx):
            x, u, t_prev = self.X[:, i], self.U[:, i], nodes[i]
            for j in order[idx[order] == i]:      # propagated sample to sample, in order
                d = float(tc[j] - t_prev)
                if d > 0:
                    if d not in steps:
                        steps[d] = lin.step(d)
                    Ad, Bd = steps[d]
                    x, t_prev = Ad @ x + Bd @ u, tc[j]
                out[:, j] = x
        return out


def tangency_rows(c: np.ndarray, *, A: np.ndarray, B: np.ndarray) -> list[np.ndarray]:
    r"""Rows :math:`c^T A^k`, ``k = 1..p-1``, with ``p`` the relative degree of :math:`c^T x`.

    ``p`` is the first ``k`` with :math:`c^T A^{k-1} B \ne 0` (the control appears in
    the ``p``-th derivative); on a boundary arc the lower derivatives vanish.
    """
    rows, r = [], np.asarray(c, float)
    scale = max(np.max(np.abs(r)), 1e-300)
    for _ in range(A.shape[0]):
        if np.max(np.abs(r @ B)) > 1e-12 * scale * max(1.0, np.max(np.abs(B))):
            break
        r = r @ A
        if not np.any(r):
            break
        rows.append(r.copy())
    return rows


def _take(M, idx: np.ndarray):
    """Columns ``idx`` of an MX matrix: one slice when contiguous, else one gather."""
    idx = np.asarray(idx, dtype=int)
    if idx.size and np.all(np.diff(idx) == 1):
        return M[:, int(idx[0]): int(idx[-1]) + 1]
    return M[:, idx.tolist()]


def _groups(mesh: Mesh, samples):
    """Distinct ``(phase, fraction)`` pairs -> list of (phase, fraction, interval indices)."""
    out = {}
    i = 0
    for k, p in enumerate(mesh.phases):
        for f in p.fractions:
            key = (k, round(float(f), 14))
            out.setdefault(key, []).append(i)
            i += 1
    return [(k, f, np.array(ii)) for (k, f), ii in out.items()]


def shoot_and_solve(problem: SlewProblem, *, mesh: Mesh, guess=None, tol: float = 1e-10,
                    max_iter: int = 3000, ipopt_options: dict | None = None,
                    verbose: bool = False, samples=(0.5,),
                    scaling: Scaling | None = None) -> ShootingResult:
    """Build the exact-discretization NLP for ``mesh`` and solve it with IPOPT.

    Parameters
    ----------
    problem : SlewProblem
        With :class:`~flexdyn.slew.dynamics.LinearDynamics` (``dynamics.linear``).
    mesh : Mesh
    guess : callable, optional
        ``guess(t_nodes, t_mid) -> (X, U)`` (states at the nodes, controls at midpoints).
    samples : sequence of float
        Fractions in ``(0, 1)`` of each interval where path constraints are also imposed.
    scaling : Scaling, optional
        Variable and constraint scaling (:mod:`flexdyn.slew.nlp`); default none.

    Raises
    ------
    InfeasibleError, ConvergenceError
        As :func:`flexdyn.slew.collocation.transcribe_and_solve`.
    """
    A, B = problem.dynamics.linear
    n, m = problem.n_states, problem.n_controls
    N = mesh.n_intervals
    n_ph = len(mesh.phases)
    scaling = scaling or Scaling.identity(n, m)
    durations0 = np.array([p.duration_guess for p in mesh.phases], dtype=float)
    h0 = mesh.interval_lengths(durations0)
    zoh = exponential_function(A, B=B, h_max=4.0 * float(np.max(h0)))
    w, Xs, Us, Ts = decision_variables(n, N + 1, m, N, n_ph, scaling)
    stack = ConstraintStack()
    order, inner = _zoh_defects(stack, problem, mesh, X=Xs, U=Us, T=Ts, zoh=zoh,
                                samples=samples, sx=scaling.x)
    add_endpoint_constraints(stack, problem, x_first=Xs[:, 0], x_last=Xs[:, N],
                             sx=scaling.rows)
    for c in problem.path:
        add_path_constraint(stack, c, Xs, N + 1, sx=scaling.rows)
        for th, ii, Xin in inner:
            add_path_constraint(stack, c, Xin, ii.size, sx=scaling.rows)
    _boundary_arcs(stack, problem, mesh, X=Xs, A=A, B=B, sx=scaling.rows)
    for c in problem.nonlinear_path:  # pragma: no cover - linear problems only
        raise ValueError("nonlinear path constraints need the collocation transcription")
    add_time_constraint(stack, problem, Ts, scaling)
    h, phase_of = interval_row(mesh, Ts)
    J = objective(problem, Ts, h, Us, scaling)

    off = n * (N + 1)
    lbx, ubx = variable_bounds(problem, mesh, phase_of, w.numel(), off, m, N)
    tn0 = np.concatenate([[0.0], np.cumsum(h0)])
    x0 = initial_vector(problem, guess, tn0, tn0[:-1] + 0.5 * h0, lbx, ubx, off, m, N,
                        durations0)
    # approximate minimum fill: ~1.6x faster than the default on these KKT systems
    opts = solver_options(tol=tol, max_iter=max_iter, verbose=verbose,
                          ipopt_options=ipopt_options, extra={"ipopt.mumps_pivot_order": 2})
    out = run_ipopt("slew_zoh", w=w, J=J, stack=stack, x0=x0, lbx=lbx, ubx=ubx, opts=opts,
                    scaling=scaling, n_points=N + 1, N=N, n_phases=n_ph)
    result = _shooting_result(problem, mesh, out, stack, order)
    if not result.success:
        raise_failure(problem, out.status, out.iterations, out.g, stack.lower, stack.upper,
                      stack.blocks)
    return result


def _zoh_defects(stack, problem, mesh, *, X, U, T, zoh, samples, sx):
    """Defects :math:`x_{i+1} - \\Phi x_i - \\Gamma u_i`, one exponential per group of
    intervals sharing ``(phase, fraction)``; returns ``order`` (interval of each stacked
    defect column, for the multipliers) and the states at the ``samples`` inside the
    intervals (``(theta, interval indices, states)``, for path constraints)."""
    import casadi as ca

    defects, order, inner = [], [], []
    for k, f, ii in _groups(mesh, samples):
        h = T[k] * f
        Phi, Gam = zoh(h)
        cols, ucol, nxt_cols = _take(X, ii), _take(U, ii), _take(X, ii + 1)
        defects.append(nxt_cols - ca.mtimes(Phi, cols) - ca.mtimes(Gam, ucol))
        order.extend(int(i) for i in ii)
        if problem.path:
            for th in samples:
                Pt, Gt = zoh(h * th)
                inner.append((th, ii, ca.mtimes(Pt, cols) + ca.mtimes(Gt, ucol)))
    stack.add("dynamics (exact zero-order hold)", ca.horzcat(*defects), 0.0, 0.0, "defect",
              scale=np.tile(sx, mesh.n_intervals))
    return np.asarray(order), inner


def _boundary_arcs(stack, problem, mesh, *, X, A, B, sx):
    """Boundary arcs: the row held at its bound at every node of the phase, and the
    derivatives below its relative degree zero at the entry node (tangency)."""
    import casadi as ca

    start = 0
    for p in mesh.phases:
        for ci, row, value in p.boundary:
            c = problem.path[ci].G[row]
            nodes = list(range(start, start + p.intervals + 1))
            name = problem.path[ci].name
            stack.add(f"{name} (boundary arc, row {row})",
                      ca.mtimes(ca.DM(c[None, :]), X[:, nodes]), value, value, "path",
                      scale=row_scales(c[None, :], sx))
            for deriv, row_k in enumerate(tangency_rows(c, A=A, B=B), start=1):
                stack.add(f"{name} (boundary-arc entry, derivative {deriv})",
                          ca.mtimes(ca.DM(row_k[None, :]), X[:, start]), 0.0, 0.0, "path",
                          scale=row_scales(row_k[None, :], sx))
        start += p.intervals


def _shooting_result(problem, mesh, out, stack, order) -> ShootingResult:
    """Unpack an IPOPT outcome; costates :math:`\\lambda(t_{i+1}) = -\\mu_i`."""
    n, m = problem.n_states, problem.n_controls
    N = mesh.n_intervals
    off = n * (N + 1)
    X = out.w[:off].reshape(N + 1, n).T
    U = out.w[off: off + m * N].reshape(N, m).T
    T = out.w[off + m * N:]
    _, _, a, b = stack.blocks[0]
    mu = np.empty((n, N))
    mu[:, order] = out.lam_g[a:b].reshape(N, n).T
    hh = mesh.interval_lengths(T)
    return ShootingResult(
        problem=problem, mesh=mesh, tables=_NODE_TABLE, X=X, U=U, durations=T, h=hh,
        t_points=np.concatenate([[0.0], np.cumsum(hh)]), costates=(-mu)[:, :, None],
        status=out.status, success=out.success, iterations=out.iterations,
        solve_time=out.solve_time, objective=out.objective, blocks=stack.blocks,
        warnings=out.warnings)
