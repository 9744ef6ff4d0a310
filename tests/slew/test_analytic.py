"""Minimum-time problems against closed forms (issue 6 acceptance: 1e-6 relative)."""

import numpy as np
import pytest

from flexdyn.slew import LinearConstraint, LinearDynamics, SlewProblem, TimeSpec, solve
from flexdyn.slew.analytic import double_integrator_time, two_mass_bang_bang


@pytest.mark.parametrize("d, u", [(1.0, 1.0), (3.0, 0.5), (0.2, 2.0)])
def test_double_integrator_rest_to_rest(double_integrator, d, u):
    sol = solve(double_integrator(d=d, u=u, guess=1.0))
    exact = 2 * np.sqrt(d / u)  # t_f = 2 sqrt(D/a)
    assert sol.status == "optimal"
    assert abs(sol.t_final - exact) / exact < 1e-6
    assert sol.verification.final_error_rel < 1e-6


def test_double_integrator_costates_and_hamiltonian(double_integrator):
    sol = solve(double_integrator())
    # H = 1 + lambda^T f is constant = -1 along the min-time arc; lambda2(t) = t - 1
    H = sol.hamiltonian()
    assert np.max(np.abs(H + 1.0)) < 1e-6
    t = sol.t_collocation
    lam2 = sol.costates[1]
    assert np.max(np.abs(lam2 - (t - 1.0))) < 1e-6
    assert sol.verification.switching_consistency == 1.0


def test_double_integrator_with_rate_bound_and_moving_ends():
    # x: 0 -> 10, v: 0.2 -> -0.1, |u| <= 1.5, |v| <= 0.75 (P1-like axis), bang-coast-bang
    ref = double_integrator_time(x0=0, v0=0.2, xf=10, vf=-0.1, a=1.5, v_max=0.75)
    dyn = LinearDynamics(A=[[0, 1], [0, 0]], B=[[0], [1]])
    I = np.eye(2)
    p = SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", I, [0, 0.2], [0, 0.2]),),
                    final=(LinearConstraint("final", I, [10, -0.1], [10, -0.1]),),
                    control_lower=[-1.5], control_upper=[1.5],
                    path=(LinearConstraint("|v| <= 0.75", [[0, 1]], -0.75, 0.75),),
                    time=TimeSpec(guess=12.0))
    sol = solve(p)
    assert abs(sol.t_final - ref.t_final) / ref.t_final < 1e-6
    assert sol.verification.path_violation_rel < 1e-6


def test_two_mass_bang_bang_matches_switching_equations(two_mass):
    ref = two_mass_bang_bang(d=1.0)
    sol = solve(two_mass())
    assert abs(sol.t_final - ref.t_final) / ref.t_final < 1e-6
    # switch times: boundaries of the refined phases
    switches = np.cumsum(sol.raw.durations)[:-1]
    assert switches.size == 3
    np.testing.assert_allclose(switches, ref.switches, rtol=1e-6)
    v = sol.verification
    assert v.final_error_rel < 1e-6 and v.spillover < 1e-8
    assert v.hamiltonian_spread_rel < 1e-6


def test_two_mass_reference_equations_hold():
    # independent check of the reference: the equations are satisfied at its root
    ref = two_mass_bang_bang(d=2.0)
    h = ref.t_final / 2
    a = h - ref.switches[0]
    w = np.sqrt(2.0)
    assert abs(1 - 2 * np.cos(w * a) + np.cos(w * h)) < 1e-12
    assert abs((h ** 2 - 2 * a ** 2) / 2 - 2.0) < 1e-12


def test_path_constraint_is_respected_between_nodes(two_mass):
    p = two_mass(path=(LinearConstraint("x1-x2", [[1, -1, 0, 0]], -0.3, 0.3),))
    sol = solve(p)
    free = two_mass_bang_bang(d=1.0).t_final
    assert sol.t_final > free * (1 + 1e-3)  # the limit costs time (peak 0.55 unconstrained)
    assert sol.verification.path_violation_rel < 1e-6
    t = np.linspace(0, sol.t_final, 2001)
    assert np.max(np.abs(sol.constraint("x1-x2", t))) <= 0.3 * (1 + 1e-6)
