"""Exact-discretization shooting: the exponential, the constrained two-mass optimum, repeatability."""

import numpy as np
import pytest
import scipy.linalg

from flexdyn.slew import LinearConstraint, solve
from flexdyn.slew.analytic import two_mass_deflection_limited
from flexdyn.slew.shooting import blocks_of, exponential_function, tangency_rows


@pytest.mark.parametrize("seed", [0, 1])
def test_exponential_matches_scipy_expm(seed):
    # reference: scipy.linalg.expm of the Van Loan augmented matrix [[A, B], [0, 0]] h
    rng = np.random.default_rng(seed)
    n, m = 6, 2
    A = rng.normal(size=(n, n))
    A[:3, 3:] = A[3:, :3] = 0.0  # two blocks
    B = rng.normal(size=(n, m))
    assert len(blocks_of(A)) == 2
    f = exponential_function(A, B=B, h_max=0.5)
    for h in (1e-3, 0.2, 0.5, 1.3):  # 1.3: beyond the sized range, still accurate
        aug = np.zeros((n + m, n + m))
        aug[:n, :n], aug[:n, n:] = A * h, B * h
        E = scipy.linalg.expm(aug)
        Phi, Gam = (np.asarray(v) for v in f(h))
        np.testing.assert_allclose(Phi, E[:n, :n], atol=1e-12 * max(1, np.abs(E).max()))
        np.testing.assert_allclose(Gam, E[:n, n:], atol=1e-12 * max(1, np.abs(E).max()))


def test_tangency_rows_follow_relative_degree(two_mass):
    dyn = two_mass().dynamics
    A, B = dyn.linear
    # x1 - x2: the force appears in the second derivative -> one tangency row (v1 - v2)
    rows = tangency_rows(np.array([1.0, -1, 0, 0]), A=A, B=B)
    assert len(rows) == 1
    np.testing.assert_allclose(rows[0], [0, 0, 1, -1])
    # v1: the force appears at once -> none
    assert tangency_rows(np.array([0, 0, 1.0, 0]), A=A, B=B) == []


def test_two_mass_deflection_limit_matches_junction_equations(two_mass):
    # issue 6's YAML example; reference: Newton on the arc-junction equations with
    # exact propagation (flexdyn.slew.analytic.two_mass_deflection_limited)
    ref = two_mass_deflection_limited(d=1.0, limit=0.3,
                                      guess=[0.65, 0.37, 0.73, 0.63, 0.63, 0.73, 0.37, 0.65])
    sol = solve(two_mass(path=(LinearConstraint("x1-x2", [[1, -1, 0, 0]], -0.3, 0.3),)))
    assert sol.status == "optimal"
    assert abs(sol.t_final - ref.sum()) / ref.sum() < 1e-6
    v = sol.verification
    assert v.final_error_rel < 1e-6 and v.path_violation_rel < 1e-6
    assert sol.convergence["change_rel"] < 1e-7
    # the boundary arcs are found and held: x1 - x2 = +-0.3 over their durations
    bnd = [k for k, p in enumerate(sol.raw.mesh.phases) if p.boundary]
    assert len(bnd) == 2
    ends = np.concatenate([[0.0], np.cumsum(sol.raw.durations)])
    for k, sign in zip(bnd, (1, -1)):
        t = np.linspace(ends[k], ends[k + 1], 50)
        np.testing.assert_allclose(sol.constraint("x1-x2", t), 0.3 * sign, atol=1e-7)


def test_constrained_two_mass_is_repeatable(two_mass):
    # the previous collocation gave 4.75648 and 4.75667 on two runs
    p = two_mass(path=(LinearConstraint("x1-x2", [[1, -1, 0, 0]], -0.3, 0.3),))
    a, b = solve(p).t_final, solve(p).t_final
    assert abs(a - b) / a < 1e-9


def test_shooting_and_collocation_agree_on_bang_bang(two_mass):
    from flexdyn.slew import Collocation
    from flexdyn.slew.analytic import two_mass_bang_bang

    ref = two_mass_bang_bang(d=1.0).t_final
    s1 = solve(two_mass(), method=Collocation(transcription="shooting"))
    s2 = solve(two_mass(), method=Collocation(transcription="collocation"))
    assert abs(s1.t_final - ref) / ref < 1e-9
    assert abs(s2.t_final - ref) / ref < 1e-6
