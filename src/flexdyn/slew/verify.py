"""Verification of a slew solution by independent propagation (always reported).

The piecewise-constant control of the solution is applied to the *full* dynamics
(``problem.plant`` if given -- e.g. the nonlinear double gimbal -- else the design
dynamics) from the initial state and propagated interval by interval:

* linear plants: exact zero-order-hold steps (matrix exponential, Van Loan);
* nonlinear plants: SUNDIALS CVODES (rtol = atol = 1e-12) restarted at each
  interval so the control is smooth within each call.

Reported: final-condition error (absolute and relative to the size of each quantity
during the maneuver), the deviation of the propagated from the collocated states,
the maximum path-constraint violation on a dense grid between the nodes, the peak
deflection during the slew and after it (spillover, controls off for one more
``t_f``), and the necessary conditions: the Hamiltonian's spread and the
switching-function consistency on bang arcs.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["Verification", "verify", "propagate"]


@dataclass(frozen=True)
class Verification:
    """Verification metrics (see module docstring); ``to_dict()`` for JSON."""

    final_error: float
    final_error_rel: float
    trajectory_error_rel: float
    path_violation: float
    path_violation_rel: float
    worst_path_constraint: str | None
    nonlinear_path_violation: float
    peak_deflection: float | None
    spillover: float | None
    hamiltonian_mean: float | None
    hamiltonian_spread_rel: float | None
    switching_consistency: float | None
    plant: str
    samples: int

    def to_dict(self) -> dict:
        return asdict(self)

    def passed(self, tol: float = 1e-6) -> bool:
        """Final-condition error and path violation both below ``tol`` (relative)."""
        return self.final_error_rel <= tol and self.path_violation_rel <= tol


def propagate(dynamics, *, x0, t_nodes, U, substeps: int = 8, hold: float = 0.0,
              hold_substeps: int = 200):
    """Propagate piecewise-constant controls ``U`` (``m x N``) from ``x0``.

    Returns ``(t, X)`` on a dense grid (``substeps`` per interval, then ``hold`` seconds
    with zero control sampled at ``hold_substeps`` points), with ``X`` of shape ``(n, T)``.
    """
    x = np.asarray(x0, dtype=float).copy()
    ts, xs = [0.0], [x.copy()]
    lin = dynamics.linear
    segments = [(t_nodes[i], t_nodes[i + 1], U[:, i], substeps) for i in range(U.shape[1])]
    if hold > 0:
        segments.append((t_nodes[-1], t_nodes[-1] + hold, np.zeros(U.shape[0]), hold_substeps))
    if lin is None:
        integrators = {}
        for a, b, u, k in segments:
            if b <= a:
                continue
            if k not in integrators:
                integrators[k] = _scaled_integrator(dynamics, k)
            out = integrators[k](x0=x, p=np.concatenate([np.asarray(u, float), [b - a]]))
            Y = np.asarray(out["xf"])
            x = Y[:, -1].copy()
            ts.extend((a + (b - a) * np.arange(1, k + 1) / k).tolist())
            xs.extend(Y.T)
    else:
        from flexdyn.slew.dynamics import LinearDynamics

        A, B = lin
        ld = dynamics if isinstance(dynamics, LinearDynamics) else LinearDynamics(A=A, B=B)
        for a, b, u, k in segments:
            if b <= a:
                continue
            Ad, Bd = ld.step((b - a) / k)
            for j in range(k):
                x = Ad @ x + Bd @ u
                ts.append(a + (b - a) * (j + 1) / k)
                xs.append(x.copy())
    return np.asarray(ts), np.asarray(xs).T


def _scaled_integrator(dynamics, k: int):
    """CVODES (SUNDIALS) integrator of ``h f(x, u)`` on ``tau in [0, 1]``, ``k`` outputs.

    Tolerances 1e-12 (relative and absolute): an accurate, independent propagation
    of the piecewise-constant control (one call per interval, so the control is
    smooth within each call).
    """
    import casadi as ca

    n, m = dynamics.n_states, dynamics.n_controls
    x = ca.SX.sym("x", n)
    p = ca.SX.sym("p", m + 1)
    ode = p[m] * dynamics.casadi_function()(x, p[:m])
    grid = list(np.arange(1, k + 1) / k)
    return ca.integrator("prop", "cvodes", {"x": x, "p": p, "ode": ode}, 0.0, grid,
                         {"abstol": 1e-12, "reltol": 1e-12, "max_num_steps": 100000})


def verify(solution, *, substeps: int = 8) -> Verification:
    """Verify ``solution`` by propagation (see module docstring)."""
    prob = solution.problem
    raw = solution.raw
    plant = prob.plant
    if plant is None:
        dyn, S, Bm = prob.dynamics, None, None
    else:
        dyn, S, Bm = plant.dynamics, plant.state_map, plant.input_map
    x0 = raw.X[:, 0]
    U = raw.U
    if S is not None:
        x0 = S @ x0
        U = Bm @ U
    tf = solution.t_final
    t, Xp = propagate(dyn, x0=x0, t_nodes=raw.t_nodes, U=U, substeps=substeps, hold=tf)
    if S is not None:
        Xp = np.linalg.solve(S, Xp)  # back to the design coordinates
    during = t <= tf * (1 + 1e-12)
    Xd, td = Xp[:, during], t[during]
    xf = Xd[:, -1]

    # final conditions
    err, err_rel = 0.0, 0.0
    for c in prob.final:
        v = c.violation(xf[:, None])[:, 0]
        mag = np.max(np.abs(c.G @ Xd), axis=1)
        mag = np.where(mag > 1e-9, mag, 1.0)
        err = max(err, float(np.max(v)) if v.size else 0.0)
        err_rel = max(err_rel, float(np.max(v / mag)) if v.size else 0.0)

    # propagated vs collocated states at the interval ends
    nodes = raw.t_nodes
    Xc = solution.state(nodes)
    idx = np.searchsorted(td, nodes - 1e-12 * max(tf, 1.0))
    idx = np.clip(idx, 0, td.size - 1)
    scale = np.maximum(np.max(np.abs(Xd), axis=1), 1e-9)
    traj = float(np.max(np.abs(Xd[:, idx] - Xc) / scale[:, None]))

    # path constraints on the dense grid
    pv, pv_rel, worst = 0.0, 0.0, None
    for c in prob.path:
        v = c.violation(Xd)
        if v.size:
            vr = float(np.max(v / c.scale()[:, None]))
            if vr > pv_rel:
                pv_rel, worst = vr, c.name
            pv = max(pv, float(np.max(v)))
    nlv = 0.0
    if prob.nonlinear_path:
        import casadi as ca

        n, m = prob.n_states, prob.n_controls
        xs_, us_ = ca.SX.sym("x", n), ca.SX.sym("u", m)
        ii, _ = solution._locate(np.minimum(td, tf * (1 - 1e-14)))
        Ud = raw.U[:, ii]
        for c in prob.nonlinear_path:
            cf = ca.Function("c", [xs_, us_], [ca.vertcat(c.builder(xs_, us_))]).map(td.size)
            vals = np.asarray(cf(Xd, Ud))
            v = np.maximum(np.maximum(c.lower[:, None] - vals, vals - c.upper[:, None]), 0)
            nlv = max(nlv, float(np.max(v)))

    # deflection during and after the slew
    peak = spill = None
    defl = prob.dynamics.deflection
    if defl is not None:
        G = prob.dynamics.group(defl)
        peak = float(np.max(np.abs(G @ Xd)))
        after = t > tf * (1 + 1e-12)
        spill = float(np.max(np.abs(G @ Xp[:, after]))) if np.any(after) else 0.0

    # necessary conditions from the multipliers
    Hm = Hs = cons = None
    try:
        H = solution.hamiltonian()
        Hm = float(np.mean(H))
        ref = max(abs(Hm), prob.objective.time, 1e-12)
        Hs = float((np.max(H) - np.min(H)) / ref)
        cons = _switching_consistency(solution)
    except Exception:  # noqa: BLE001 - reported as unavailable, never hides the solve
        pass
    return Verification(final_error=err, final_error_rel=err_rel, trajectory_error_rel=traj,
                        path_violation=pv, path_violation_rel=pv_rel,
                        worst_path_constraint=worst, nonlinear_path_violation=nlv,
                        peak_deflection=peak, spillover=spill, hamiltonian_mean=Hm,
                        hamiltonian_spread_rel=Hs, switching_consistency=cons,
                        plant=plant.name if plant is not None else "design model",
                        samples=int(t.size))


def _switching_consistency(solution) -> float | None:
    """Fraction of bang-arc collocation points where sign(sigma) agrees with the bound.

    Minimum principle: ``u = lower`` where ``sigma > 0`` and ``u = upper`` where
    ``sigma < 0``. Points with ``|sigma|`` below 1e-6 of its maximum are not counted.
    ``None`` when no control sits on a bound or the effort weight is positive.
    """
    prob = solution.problem
    if prob.objective.effort > 0 or prob.nonlinear_path:
        return None
    sig = solution.switching_function()
    U = solution.raw.U
    lo, hi = prob.control_lower, prob.control_upper
    rng = np.where(np.isfinite(hi - lo), hi - lo, 1.0)
    good = total = 0
    smax = max(float(np.max(np.abs(sig))), 1e-300)
    for k in range(U.shape[0]):
        at_lo = np.abs(U[k] - lo[k]) <= 1e-7 * rng[k]
        at_hi = np.abs(U[k] - hi[k]) <= 1e-7 * rng[k]
        s = sig[k]
        big = np.abs(s) > 1e-6 * smax
        good += int(np.sum((s > 0) & big & at_lo[:, None]) + np.sum((s < 0) & big & at_hi[:, None]))
        total += int(np.sum(big & (at_lo | at_hi)[:, None]))
    return None if total == 0 else good / total
