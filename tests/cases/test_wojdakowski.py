"""Thesis cases (Wojdakowski 2015) against Table 1/2 as corrected in docs/slew.md.

Fast: P1 (its optimum is the rigid azimuth axis' closed form), P10, P11 and P8 (the
same optimum in two formulations). Slow (``-m slow``): the whole Table 1/2.
"""

import numpy as np
import pytest

from flexdyn.cases.wojdakowski import TABLE1, TABLE2, problem
from flexdyn.slew import solve
from flexdyn.slew.analytic import double_integrator_time


def _check_verified(sol):
    v = sol.verification
    assert v.final_error_rel < 1e-6, v
    assert v.path_violation_rel < 1e-6, v


def test_p1_equals_rigid_azimuth_closed_form():
    # flex does not feed back into the rigid axes: t_f = max over axes of the double
    # integrator time (azimuth: -10 -> 15, 0 -> 0.1, |u| <= 1.5, |v| <= 0.75)
    ref = max(double_integrator_time(x0=-10, v0=0, xf=15, vf=0.1, a=1.5, v_max=0.75).t_final,
              double_integrator_time(x0=5, v0=0.1, xf=-15, vf=0, a=1.5, v_max=0.75).t_final)
    sol = solve(problem("P1"))
    assert abs(sol.t_final - ref) / ref < 1e-6
    assert sol.t_final <= TABLE1["P1"].t_final * 1.01
    _check_verified(sol)


def test_p4_zero_terminal_flex_converges():
    # exact shooting + arc structure: every solve is an exactly propagated control, so
    # t_f is an upper bound of the optimum; halving every interval must not move it
    sol = solve(problem("P4"))
    _check_verified(sol)
    assert sol.status == "optimal"
    assert sol.convergence["change_rel"] < 1e-7
    assert sol.t_final <= TABLE1["P4"].t_final * 1.01
    # necessary conditions: H = lambda^T f constant (= -1) and bang arcs obey sign(sigma)
    v = sol.verification
    assert v.hamiltonian_spread_rel < 1e-6 and abs(v.hamiltonian_mean + 1) < 1e-6
    assert v.switching_consistency == 1.0


def test_p11_fictitious_torque_design_verified_on_nonlinear_dgm_and_equals_p8():
    s11 = solve(problem("P11"))
    assert s11.verification.plant.startswith("nonlinear DGM")
    _check_verified(s11)
    assert s11.t_final <= TABLE2["P11"].t_final * 1.01
    s8 = solve(problem("P8"))  # same problem written on the nonlinear physical model
    assert abs(s8.t_final - s11.t_final) / s11.t_final < 1e-6


def test_p10_unconstrained_dgm():
    sol = solve(problem("P10"))
    _check_verified(sol)
    assert sol.t_final <= TABLE2["P10"].t_final * 1.01
    assert sol.verification.spillover > 0.1  # rotors keep spinning (thesis Fig. 53)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["P2", "P4", "P5"])
def test_table1_cases_no_worse_than_thesis(name):
    sol = solve(problem(name))
    _check_verified(sol)
    assert sol.t_final <= TABLE1[name].t_final * 1.01


@pytest.mark.slow
def test_p6_p7_thesis_values_are_below_the_p4_minimum():
    # P6/P7 add path constraints to P4, so their minimum time cannot be below P4's;
    # the thesis' 34.50 / 34.54 s are below its own P4 (35.14 s) -> not attainable.
    t4 = solve(problem("P4")).t_final
    for name in ("P6", "P7"):
        sol = solve(problem(name))
        _check_verified(sol)
        assert sol.t_final >= t4 * (1 - 1e-6)
        assert TABLE1[name].t_final < t4


@pytest.mark.slow
def test_p12_dgm_with_flex_bound():
    sol = solve(problem("P12"))
    _check_verified(sol)
    assert sol.t_final <= TABLE2["P12"].t_final * 1.01
    t = np.linspace(0, sol.t_final, 2001)
    q = sol.group("q_flex", t)
    assert np.max(np.abs(q)) <= 10 * np.pi / 180 * (1 + 1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("name, minimum", [("P3", "P2"), ("P4e", "P4"), ("P5e", "P5")])
def test_effort_as_printed_is_much_slower_than_thesis(name, minimum):
    # J = 200 int u^2 + t_f as printed (eq. 4.25) trades 15-20 s for effort: the thesis'
    # values (within 0.4 % of the min-time ones) are not attainable with the printed weights.
    sol = solve(problem(name))
    _check_verified(sol)
    assert sol.t_final > TABLE1[name].t_final * 1.2
    assert sol.t_final > solve(problem(minimum)).t_final
