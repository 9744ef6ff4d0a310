"""Badly scaled problems: the default final-time guess and the NLP scaling come from the
problem, so a problem is solved as its nondimensional form.

Reference: the same chain in unit form (m = k = |u| = 1, move 1), whose optimum maps to
the scaled problem by t -> sqrt(m/k) t. Speed is measured in bench/bench_slew.py.
"""

import numpy as np
import pytest

from flexdyn.slew import LinearConstraint, SlewProblem, mck_dynamics, solve


def _chain(*, m=1.0, k=1.0, d=1.0, u=1.0):
    # repro slew_badly_scaled.yaml is m = 1000, k = 1.6, d = 0.625, u = 1 (time x 25)
    K = k * np.array([[1.0, -1, 0], [-1, 2, -1], [0, -1, 1]])
    dyn = mck_dynamics(M=m * np.eye(3), C=np.zeros((3, 3)), K=K, B=[[1], [0], [0]])
    I = np.eye(6)
    xf = np.array([d, d, d, 0, 0, 0])
    return SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", I, 0, 0),),
                       final=(LinearConstraint("final", I, xf, xf),),
                       control_lower=[-u], control_upper=[u], name="three-mass")


def _solve_counting(problem, monkeypatch):
    """Solve, and count every IPOPT iteration (also of solves the history discards)."""
    import casadi

    solvers, real = [], casadi.nlpsol

    def spy(*args, **kwargs):
        solvers.append(real(*args, **kwargs))
        return solvers[-1]

    with monkeypatch.context() as mp:
        mp.setattr(casadi, "nlpsol", spy)
        sol = solve(problem)
    return sol, sum(int(s.stats()["iter_count"]) for s in solvers)


@pytest.mark.parametrize("m, k, d, u", [(1000.0, 1.6, 0.625, 1.0),   # the repro file
                                        (1e-3, 1e3, 1e-6, 1e-3)])    # micro-positioning
def test_badly_scaled_chain_without_guess_equals_the_unit_chain(monkeypatch, m, k, d, u):
    # the unit chain's t_f times the time unit sqrt(m/k) (with d/(u/m) = (m/k) d_unit)
    unit, unit_iters = _solve_counting(_chain(), monkeypatch)
    sol, iters = _solve_counting(_chain(m=m, k=k, d=d, u=u), monkeypatch)
    tau = np.sqrt(m / k)
    assert sol.status == "optimal"
    assert abs(sol.t_final / tau - unit.t_final) / unit.t_final < 1e-9
    assert sol.verification.final_error_rel < 1e-9
    # IPOPT's work stays modest: without a guess the repro spent 1289-3000 iterations in
    # a discarded refinement step (13-43 s); the whole solve needs fewer than 150 here
    assert iters < 150 and unit_iters < 150
