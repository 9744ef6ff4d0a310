"""Control-rate bounds (issue 6, item 1) against closed forms and an independent integrator."""

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flexdyn.errors import InputError
from flexdyn.slew import LinearConstraint, LinearDynamics, SlewProblem, TimeSpec, solve
from flexdyn.slew.analytic import jerk_limited_time


def _di(*, a, j, d=1.0):
    dyn = LinearDynamics(A=[[0, 1], [0, 0]], B=[[0], [1]])
    I = np.eye(2)
    return SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", I, [0, 0], [0, 0]),),
                       final=(LinearConstraint("final", I, [d, 0], [d, 0]),),
                       control_lower=[-a], control_upper=[a], control_rate_lower=[-j],
                       control_rate_upper=[j], initial_control=[0.0], final_control=[0.0],
                       time=TimeSpec(guess=3.0), name="jerk-limited")


@pytest.mark.parametrize("a, j, d", [(1.0, 1.0, 1.0), (0.5, 1.0, 1.0), (2.0, 3.0, 5.0)])
def test_jerk_limited_double_integrator_closed_form(a, j, d):
    ref = jerk_limited_time(d=d, a_max=a, j_max=j)
    sol = solve(_di(a=a, j=j, d=d))
    assert sol.status == "optimal"
    assert abs(sol.t_final - ref) / ref < 1e-6
    assert sol.verification.final_error_rel < 1e-6


def test_jerk_limited_reference_by_simulation():
    # the closed form itself: integrate its bang-bang jerk profile (a limit inactive)
    T = jerk_limited_time(d=1.0, a_max=1.0, j_max=1.0)
    jerk = lambda t: 1.0 if t < T / 4 or t > 3 * T / 4 else -1.0  # noqa: E731
    out = solve_ivp(lambda t, y: [y[1], y[2], jerk(t)], (0, T), [0, 0, 0], rtol=1e-12,
                    atol=1e-12, max_step=T / 400)
    np.testing.assert_allclose(out.y[:, -1], [1.0, 0, 0], atol=1e-6)


def test_rate_bound_honoured_and_independent_propagation():
    a, j = 0.5, 1.0
    sol = solve(_di(a=a, j=j))
    t = np.linspace(0, sol.t_final, 4001)
    u = sol.control(t)[0]
    assert abs(u[0]) < 1e-9 and abs(u[-1]) < 1e-9
    assert np.max(np.abs(u)) <= a * (1 + 1e-9)
    assert np.max(np.abs(np.diff(u) / np.diff(t))) <= j * (1 + 1e-6)
    assert np.max(np.abs(sol.control_rate(t[:-1]))) <= j * (1 + 1e-12)
    # independent: the original double integrator driven by the interpolated control
    out = solve_ivp(lambda s, y: [y[1], np.interp(s, t, u)], (0, sol.t_final), [0, 0],
                    rtol=1e-11, atol=1e-12, max_step=sol.t_final / 2000)
    np.testing.assert_allclose(out.y[:, -1], [1.0, 0.0], atol=1e-6)


def test_rate_bound_makes_the_two_mass_slower(two_mass):
    from flexdyn.slew.analytic import two_mass_bang_bang

    p = two_mass().with_changes(control_rate_lower=[-2.0], control_rate_upper=[2.0],
                                initial_control=[0.0], final_control=[0.0])
    sol = solve(p)
    assert sol.verification.passed(1e-6)
    assert sol.t_final > two_mass_bang_bang(d=1.0).t_final * (1 + 1e-3)
    t = np.linspace(0, sol.t_final, 2001)
    assert np.max(np.abs(np.diff(sol.control(t)[0]) / np.diff(t))) <= 2.0 * (1 + 1e-6)


def test_yaml_rate_bounds_and_bad_length(tmp_path, capsys):
    from flexdyn.cli import main

    text = """\
dynamics: {type: linear, A: [[0, 1], [0, 0]], B: [[0], [1]]}
initial: {x1: [0], x2: [0]}
final:   {x1: [1], x2: [0]}
controls: {lower: [-1], upper: [1], rate_lower: [-1], rate_upper: [1], initial: [0], final: [0]}
time: {guess: 3.0}
"""
    f = tmp_path / "jerk.yaml"
    f.write_text(text)
    assert main(["slew", str(f), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    ref = jerk_limited_time(d=1.0, a_max=1.0, j_max=1.0)
    assert abs(data["t_final"] - ref) / ref < 1e-6
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("rate_lower: [-1]", "rate_lower: [-1, 2]"))
    from flexdyn.slew.spec import load_problem

    with pytest.raises(InputError) as info:
        load_problem(bad)
    msg = str(info.value)
    assert "\n" not in msg and str(bad) in msg and "controls" in msg and "rate_lower" in msg
    assert main(["slew", str(bad)]) == 2


def test_effort_with_rate_bounds_is_rejected():
    from flexdyn.slew import Objective

    p = _di(a=1.0, j=1.0).with_changes(objective=Objective(time=1.0, effort=1.0))
    with pytest.raises(InputError, match="effort"):
        solve(p)
