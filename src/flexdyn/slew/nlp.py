r"""The pieces of an NLP shared by the shooting and collocation transcriptions.

Both transcriptions have the same decision vector ``w = [vec(X), vec(U), T]`` (states at
the points, piecewise-constant controls per interval, phase durations) and differ only in
their defects. This module holds what they share: the named constraint stack, the
interval lengths :math:`h_i = T_k \phi_i`, endpoint, path and final-time constraints, the
objective :math:`w_t t_f + w_e \sum_i h_i u_i^T u_i`, variable bounds and the initial
point, the IPOPT options, the solve itself (CasADi warnings captured, never printed) and
the failure report.

**Scaling.** With :class:`Scaling` ``(s_x, s_u, s_t)`` the NLP's variables are
:math:`\tilde x = x / s_x`, :math:`\tilde u = u / s_u`, :math:`\tilde T = T / s_t`;
each constraint row is divided by its magnitude in those variables (defects by
:math:`s_x`, a row :math:`G_r x` by :math:`\max_j |G_{rj}| s_{x,j}`) and the objective
by :math:`s_t`. IPOPT then sees the same numbers for a problem and for its
nondimensional form. Multipliers are mapped back, :math:`\mu_r = s_t\tilde\mu_r / s_r`
(from :math:`s_t \tilde L = J + \sum_r (s_t \tilde\mu_r / s_r) g_r`), so costates are in
the problem's units.
"""

from __future__ import annotations

import contextlib
import io
import re
import time as _time
from dataclasses import dataclass

import numpy as np

from flexdyn.errors import ConvergenceError, InfeasibleError

__all__ = ["Scaling", "ConstraintStack", "NlpOutcome", "decision_variables",
           "interval_row", "add_endpoint_constraints", "add_time_constraint", "objective",
           "variable_bounds", "initial_vector", "solver_options", "run_ipopt",
           "raise_failure", "row_scales"]


@dataclass(frozen=True, eq=False)
class Scaling:
    """Magnitudes of the states ``x`` (n,), controls ``u`` (m,) and time ``t`` (module docstring)."""

    x: np.ndarray
    u: np.ndarray
    t: float = 1.0

    def __post_init__(self):
        for name in ("x", "u"):
            v = np.asarray(getattr(self, name), dtype=float).ravel()
            if np.any(~np.isfinite(v)) or np.any(v <= 0):
                raise ValueError(f"scales of {name} must be positive and finite")
            object.__setattr__(self, name, v)
        if not (np.isfinite(self.t) and self.t > 0):
            raise ValueError("time scale must be positive and finite")

    @classmethod
    def identity(cls, n: int, m: int) -> "Scaling":
        return cls(x=np.ones(n), u=np.ones(m), t=1.0)

    @property
    def is_identity(self) -> bool:
        return bool(np.all(self.x == 1.0) and np.all(self.u == 1.0) and self.t == 1.0)

    @property
    def rows(self) -> np.ndarray | None:
        """State scales for constraint rows (``None``: no row scaling, the identity)."""
        return None if self.is_identity else self.x

    def variables(self, P: int, N: int, n_phases: int) -> np.ndarray:
        """Scale of every entry of ``w = [vec(X) (P points), vec(U) (N), T (n_phases)]``."""
        return np.concatenate([np.tile(self.x, P), np.tile(self.u, N),
                               np.full(n_phases, self.t)])


def row_scales(G: np.ndarray, sx: np.ndarray | None) -> np.ndarray:
    """Magnitude ``max_j |G_rj| s_x,j`` of each row of ``G`` in scaled variables (1 if 0);
    all ones when ``sx`` is ``None`` (no scaling)."""
    G = np.atleast_2d(G)
    if sx is None:
        return np.ones(G.shape[0])
    s = np.max(np.abs(G) * sx[None, :], axis=1)
    return np.where(s > 0, s, 1.0)


class ConstraintStack:
    """Named blocks of constraints ``lo <= g <= hi``, each row divided by its scale.

    ``blocks`` lists ``(name, kind, start, stop)``; ``lower``/``upper`` and the values
    returned by :meth:`unscale` are in the problem's units.
    """

    def __init__(self):
        self.exprs, self.lo, self.hi, self.scales, self.blocks = [], [], [], [], []
        self.size = 0

    def add(self, name, expr, lo, hi, kind, scale=1.0):
        import casadi as ca

        expr = ca.vec(expr)
        k = expr.numel()
        s = np.broadcast_to(np.asarray(scale, dtype=float).ravel(), (k,)).copy()
        if np.any(s != 1.0):
            expr = expr / ca.DM(s)
        self.exprs.append(expr)
        self.lo.append(np.broadcast_to(np.asarray(lo, dtype=float).ravel(), (k,)).copy())
        self.hi.append(np.broadcast_to(np.asarray(hi, dtype=float).ravel(), (k,)).copy())
        self.scales.append(s)
        self.blocks.append((name, kind, self.size, self.size + k))
        self.size += k

    @property
    def lower(self) -> np.ndarray:
        return np.concatenate(self.lo)

    @property
    def upper(self) -> np.ndarray:
        return np.concatenate(self.hi)

    @property
    def scale(self) -> np.ndarray:
        return np.concatenate(self.scales)

    def expression(self):
        import casadi as ca

        return ca.vertcat(*self.exprs)


def decision_variables(n: int, P: int, m: int, N: int, n_phases: int, scaling: Scaling):
    """Scaled symbols ``w`` and the physical expressions ``X`` (n x P), ``U`` (m x N), ``T``."""
    import casadi as ca

    Xs = ca.MX.sym("X", n, P)
    Us = ca.MX.sym("U", m, N)
    Ts = ca.MX.sym("T", n_phases)
    w = ca.vertcat(ca.vec(Xs), ca.vec(Us), Ts)
    if scaling.is_identity:
        return w, Xs, Us, Ts
    X = ca.mtimes(ca.diag(ca.DM(scaling.x)), Xs)
    U = ca.mtimes(ca.diag(ca.DM(scaling.u)), Us)
    return w, X, U, scaling.t * Ts


def interval_row(mesh, T):
    """``h`` (1 x N) with :math:`h_i = T_k \\phi_i`, and the phase of each interval."""
    import casadi as ca

    n_ph, N = len(mesh.phases), mesh.n_intervals
    frac = np.concatenate([p.fractions for p in mesh.phases])
    phase_of = mesh.interval_phase()
    sel = np.zeros((n_ph, N))
    sel[phase_of, np.arange(N)] = frac
    return ca.mtimes(T.T, ca.DM(sel)), phase_of


def add_endpoint_constraints(stack: ConstraintStack, problem, *, x_first, x_last, sx):
    """``initial`` rows on the first state, ``final`` rows on the last one."""
    import casadi as ca

    for cons, x, kind in ((problem.initial, x_first, "initial"), (problem.final, x_last, "final")):
        for c in cons:
            stack.add(c.name, ca.mtimes(ca.DM(c.G), x), c.lower, c.upper, kind,
                      scale=row_scales(c.G, sx))


def add_path_constraint(stack: ConstraintStack, c, X, points: int, *, sx, name=None):
    """Linear path constraint ``c`` at ``points`` columns ``X``."""
    import casadi as ca

    stack.add(name or c.name, ca.mtimes(ca.DM(c.G), X), np.tile(c.lower, points),
              np.tile(c.upper, points), "path", scale=np.tile(row_scales(c.G, sx), points))


def add_time_constraint(stack: ConstraintStack, problem, T, scaling: Scaling):
    import casadi as ca

    stack.add("final time", ca.sum1(T), problem.time.lower, problem.time.upper, "time",
              scale=scaling.t)


def objective(problem, T, h, U, scaling: Scaling):
    r""":math:`(w_t t_f + w_e \sum_i h_i u_i^T u_i) / s_t`."""
    import casadi as ca

    ob = problem.objective
    J = ob.time * ca.sum1(T)
    if ob.effort > 0:
        J = J + ob.effort * ca.sum2(h * ca.sum1(U ** 2))
    return J if scaling.t == 1.0 else J / scaling.t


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


@dataclass(frozen=True, eq=False)
class NlpOutcome:
    """One IPOPT solve, in the problem's units (variables, constraint values, multipliers)."""

    w: np.ndarray
    g: np.ndarray
    lam_g: np.ndarray
    objective: float
    status: str
    success: bool
    iterations: int
    solve_time: float
    warnings: tuple


_WARNING = re.compile(r'WARNING\("(.*)"\)')


def _warnings(text: str) -> tuple:
    """CasADi's warning lines, as their messages (timestamp and source location dropped)."""
    out = []
    for line in text.splitlines():
        if line.strip():
            hit = _WARNING.search(line)
            out.append(hit.group(1) if hit else line.strip())
    return tuple(out)


def run_ipopt(name: str, *, w, J, stack: ConstraintStack, x0, lbx, ubx, opts,
              scaling: Scaling, n_points: int, N: int, n_phases: int) -> NlpOutcome:
    """Build and solve the NLP; CasADi's warnings (e.g. "NLP is overconstrained") are
    captured from stderr (and, unless IPOPT is verbose, stdout, where ``--json`` goes)
    into :attr:`NlpOutcome.warnings`, never printed."""
    import casadi as ca

    ws = scaling.variables(n_points, N, n_phases)
    sg = stack.scale
    sJ = scaling.t
    buf, out = io.StringIO(), io.StringIO()
    quiet = opts.get("ipopt.print_level", 0) == 0  # verbose: IPOPT's log stays on stdout
    with contextlib.redirect_stderr(buf), \
            (contextlib.redirect_stdout(out) if quiet else contextlib.nullcontext()):
        solver = ca.nlpsol(name, "ipopt", {"x": w, "f": J, "g": stack.expression()}, opts)
        t_start = _time.perf_counter()
        res = solver(x0=x0 / ws, lbx=lbx / ws, ubx=ubx / ws, lbg=stack.lower / sg,
                     ubg=stack.upper / sg)
        elapsed = _time.perf_counter() - t_start
    stats = solver.stats()
    status = str(stats.get("return_status", "unknown"))
    return NlpOutcome(
        w=np.asarray(res["x"]).ravel() * ws, g=np.asarray(res["g"]).ravel() * sg,
        lam_g=np.asarray(res["lam_g"]).ravel() * sJ / sg, objective=float(res["f"]) * sJ,
        status=status,
        success=bool(stats.get("success", False)) or status == "Solved_To_Acceptable_Level",
        iterations=int(stats.get("iter_count", -1)), solve_time=elapsed,
        warnings=_warnings(buf.getvalue() + out.getvalue()))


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
