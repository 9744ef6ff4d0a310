"""The optimization loop: scipy SLSQP / trust-constr or IPOPT, on certified evaluations.

The solver sees scaled variables ``u = (x - lower) / (upper - lower)`` in ``[0, 1]``,
the objective divided by its starting magnitude and every requirement as components
``c >= 0`` divided by its bound (:mod:`flexdyn.optimize.constraints`). Every value it
sees comes from the certified analyses; every accepted iterate is recorded with its
objective, largest violation and the certificates' consistency (the re-check), and the
final design is written to a model file, read back and re-checked from scratch.

Statuses: ``optimal`` (converged, the re-checked optimum meets every requirement);
``infeasible`` (the least-violation design, found by minimizing the largest scaled
violation ``t`` subject to ``c_i + t >= 0``, still violates a requirement: the most
violated is named -- a local certificate, as for any local solver); ``not-converged``
(feasible but the iteration budget ended or the solver stopped early).

Multipliers come from the KKT conditions at the final design, solved by non-negative
least squares over the active components and bounds (``grad f = sum mu_i grad c_i``):
each requirement's multiplier is the rate at which the optimal objective worsens per
unit tightening of its bound, in the objective's units per the bound's units.
"""

from __future__ import annotations

import sys

import numpy as np

__all__ = ["optimize", "least_violation", "stderr_progress"]

_ACTIVE = 1e-6


class _Problem:
    """The scaled problem with a cache of evaluations (values and gradients)."""

    def __init__(self, study, progress):
        self.study = study
        self.d = study.design
        self.lo, self.hi = self.d.lower, self.d.upper
        self.span = self.hi - self.lo
        self.cache = {}
        self.progress = progress
        start = self.at(self.u_of(self.d.start))
        self.f_scale = abs(start.objective) if start.objective != 0 else 1.0
        self.sign = 1.0 if study.objective.sense == "minimize" else -1.0
        self.start = start
        self.history = []

    def u_of(self, x):
        return (np.asarray(x, float) - self.lo) / self.span

    def x_of(self, u):
        return self.lo + np.clip(np.asarray(u, float), 0.0, 1.0) * self.span

    def at(self, u):
        from flexdyn.optimize.study import Evaluation

        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        key = u.tobytes()
        ev = self.cache.get(key)
        if ev is None:
            if len(self.cache) > 64:
                self.cache.pop(next(iter(self.cache)))
            ev = Evaluation(self.study, self.x_of(u))
            self.cache[key] = ev
        return ev

    # scaled functions for the solvers
    def f(self, u):
        return self.sign * self.at(u).objective / self.f_scale

    def gf(self, u):
        return self.sign * self.at(u).objective_gradient() * self.span / self.f_scale

    def c(self, u):
        return self.at(u).components()

    def jc(self, u):
        return self.at(u).component_jacobian() * self.span[None, :]

    def record(self, u, label="iterate"):
        ev = self.at(u)
        worst = ev.most_violated
        entry = {"iteration": len(self.history), "objective": float(ev.objective),
                 "max_violation": float(ev.max_violation),
                 "most_violated": worst.name if worst else None,
                 "x": ev.x.tolist(), "recheck": _certificates_consistent(ev), "phase": label}
        self.history.append(entry)
        if self.progress:
            self.progress(entry)
        return ev


def _certificates_consistent(ev) -> bool:
    """Each eigenvalue certificate: the region's winding number equals the roots found."""
    ok = True
    for e in ev.entries:
        c = e.certificate
        if "winding_number" in c and "found" in c:
            ok = ok and int(c["winding_number"]) == int(c["found"])
    return ok


def _scipy(prob, u0, method, max_iter, tol, feas=None):
    from scipy.optimize import Bounds, NonlinearConstraint, minimize

    n = u0.size
    if feas is None:
        fun, jac = prob.f, prob.gf
        cfun, cjac = prob.c, prob.jc
        bounds = [(0.0, 1.0)] * n
        x0 = u0
        def cb(u, *a):
            prob.record(np.asarray(u if not hasattr(u, "x") else u.x))
    else:
        # phase 1: variables (u, t): minimize t subject to c(u) + t >= 0
        fun = lambda z: z[-1]  # noqa: E731
        jac = lambda z: np.r_[np.zeros(n), 1.0]  # noqa: E731
        cfun = lambda z: prob.c(z[:-1]) + z[-1]  # noqa: E731
        cjac = lambda z: np.hstack([prob.jc(z[:-1]), np.ones((prob.c(z[:-1]).size, 1))])  # noqa: E731
        bounds = [(0.0, 1.0)] * n + [(0.0, None)]
        x0 = np.r_[u0, max(0.0, -float(np.min(prob.c(u0), initial=0.0)))]
        def cb(z, *a):
            prob.record(np.asarray(z if not hasattr(z, "x") else z.x)[:-1], "feasibility")
    m = prob.c(u0).size
    if method == "slsqp":
        cons = [{"type": "ineq", "fun": cfun, "jac": cjac}] if m else []
        res = minimize(fun, x0, jac=jac, bounds=bounds, constraints=cons, method="SLSQP",
                       options={"maxiter": max_iter, "ftol": tol}, callback=cb)
    else:
        lo = np.array([b[0] for b in bounds], float)
        hi = np.array([np.inf if b[1] is None else b[1] for b in bounds], float)
        cons = [NonlinearConstraint(cfun, 0.0, np.inf, jac=cjac)] if m else []
        res = minimize(fun, x0, jac=jac, bounds=Bounds(lo, hi), constraints=cons,
                       method="trust-constr", callback=lambda xk, state: cb(xk),
                       options={"maxiter": max_iter, "gtol": tol, "xtol": 1e-3 * tol,
                                "barrier_tol": tol, "initial_barrier_parameter": 1e-3})
    z = np.asarray(res.x, float)
    return (z if feas is None else z[:-1]), bool(res.success), int(res.nit), str(res.message)


def _ipopt(prob, u0, max_iter, tol):
    from flexdyn.optimize.ipopt import solve_ipopt

    return solve_ipopt(prob, u0, max_iter=max_iter, tol=tol)


def _kkt(prob, ev, u):
    """Multipliers of the active components and bounds by NNLS; (per component, residual)."""
    from scipy.optimize import nnls

    g = prob.gf(u)
    c = ev.components()
    J = prob.jc(u) if c.size else np.zeros((0, u.size))
    act = np.flatnonzero(c <= _ACTIVE)
    rows, kinds = [], []
    for i in act:
        rows.append(J[i])
        kinds.append(("c", i))
    for j in range(u.size):
        if u[j] <= 1e-9:
            rows.append(np.eye(u.size)[j])
            kinds.append(("lo", j))
        elif u[j] >= 1 - 1e-9:
            rows.append(-np.eye(u.size)[j])
            kinds.append(("hi", j))
    mu = np.zeros(c.size)
    if not rows:
        return mu, float(np.linalg.norm(g))
    A = np.array(rows).T
    sol, res = nnls(A, g)
    for (kind, i), v in zip(kinds, sol):
        if kind == "c":
            mu[i] = v
    return mu, float(res / max(np.linalg.norm(g), 1e-300))


def optimize(study, *, progress=None, start=None, feasibility_phase=True):
    """Solve ``study``; returns an :class:`~flexdyn.optimize.result.OptimizationResult`.

    Parameters
    ----------
    study : Study
    progress : callable, optional
        Called with a dict per accepted iterate (``iteration``, ``objective``,
        ``max_violation``, ``most_violated``, ``x``); :func:`stderr_progress` prints one
        line per iterate.
    start : array, optional
        Start design (default: the variables' ``start``).
    feasibility_phase : bool
        When the solver ends infeasible, minimize the largest violation before declaring
        the study infeasible (and restart from a feasible point if one is found).
    """
    from flexdyn.optimize.result import build_result

    prob = _Problem(study, progress)
    u0 = prob.u_of(study.design.start if start is None else start)
    prob.record(u0, "start")
    method, max_iter, tol = study.method, study.max_iterations, study.tolerance
    run = (lambda u: _ipopt(prob, u, max_iter, tol)) if method == "ipopt" else \
        (lambda u: _scipy(prob, u, method, max_iter, tol))
    u, success, nit, message = run(u0)
    iterations = nit
    ev = prob.at(u)
    feas_tol = study.feasibility_tolerance
    if ev.max_violation > feas_tol and feasibility_phase:
        uf, _, nit_f, _ = _scipy(prob, u, "slsqp", max_iter, tol, feas=True)
        iterations += nit_f
        evf = prob.at(uf)
        if evf.max_violation > feas_tol:
            if evf.max_violation < ev.max_violation:
                u, ev = uf, evf
            worst = ev.most_violated
            msg = (f"no design within the bounds meets every requirement: the least-violation "
                   f"design found still violates '{worst.name}' (value {worst.value:.6g}, "
                   f"bound {worst.bound:.6g})")
            return build_result(study, prob, u, ev, status="infeasible", message=msg,
                                iterations=iterations, multipliers=np.zeros(ev.components().size),
                                kkt_residual=None)
        u2, success, nit2, message = run(uf)
        iterations += nit2
        if prob.at(u2).max_violation <= feas_tol:
            u = u2
        else:
            u = uf
            success = False
        ev = prob.at(u)
    prob.record(u, "final")
    mu, resid = _kkt(prob, ev, u)
    if ev.max_violation > feas_tol:
        status, msg = "infeasible", "the solver ended at a design that violates a requirement"
    elif not success:
        status, msg = "not-converged", f"the solver stopped before converging: {message}"
    else:
        status, msg = "optimal", message
    return build_result(study, prob, u, ev, status=status, message=msg, iterations=iterations,
                        multipliers=mu, kkt_residual=resid)


def least_violation(study, *, progress=None):
    """The design of least largest scaled violation from the study's start (phase 1 only).

    Returns the :class:`~flexdyn.optimize.study.Evaluation` there; the study is feasible
    (locally) when its ``max_violation`` is within ``study.feasibility_tolerance``.
    """
    prob = _Problem(study, progress)
    u0 = prob.u_of(study.design.start)
    if prob.at(u0).max_violation <= study.feasibility_tolerance:
        return prob.at(u0)
    u, _, _, _ = _scipy(prob, u0, "slsqp", study.max_iterations, study.tolerance, feas=True)
    best = min((prob.at(u), prob.at(u0)), key=lambda e: e.max_violation)
    return best


def stderr_progress(entry, *, file=None):
    """One line per iterate on stderr."""
    f = file or sys.stderr
    worst = entry["most_violated"]
    viol = f"max violation {entry['max_violation']:.3g}" + (f" ({worst})" if worst else "")
    f.write(f"optimize: {entry['phase']:>11s} {entry['iteration']:3d}: objective "
            f"{entry['objective']:.10g}, {viol}"
            f"{'' if entry['recheck'] else ', CERTIFICATE MISMATCH'}\n")
    f.flush()

