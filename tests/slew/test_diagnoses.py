"""Slew diagnoses: unreachable targets and too-short time bounds are named before solving,
one line, exit 3, and with --json a JSON object on stdout."""

import json

import numpy as np
import pytest

from flexdyn.cli import main
from flexdyn.errors import InfeasibleError
from flexdyn.slew import (LinearConstraint, NonlinearDynamics, SlewProblem, TimeSpec,
                          mck_dynamics, solve)

UNCONTROLLABLE = """\
# two uncoupled masses (K = 0), force on mass 1 only, both must move by 1
name: uncontrollable
dynamics: {type: mck, M: [[1,0],[0,1]], C: [[0,0],[0,0]], K: [[0,0],[0,0]], B: [[1],[0]]}
initial: {x: [0, 0], v: [0, 0]}
final:   {x: [1, 1], v: [0, 0]}
controls: {lower: [-1], upper: [1]}
time: {guess: 2.0}
"""

TIME_BOUND = """\
# two-mass optimum 4.2179 s, but t_f <= 3
name: infeasible time bound
dynamics: {type: mck, M: [[1,0],[0,1]], C: [[0,0],[0,0]], K: [[1,-1],[-1,1]], B: [[1],[0]]}
initial: {x: [0, 0], v: [0, 0]}
final:   {x: [1, 1], v: [0, 0]}
controls: {lower: [-1], upper: [1]}
time: {guess: 2.5, upper: 3.0}
"""


def _run(tmp_path, capsys, text, *args):
    f = tmp_path / "p.yaml"
    f.write_text(text)
    code = main(["slew", str(f), *args])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("as_json", [False, True])
def test_uncontrollable_target_names_the_stuck_coordinates(tmp_path, capsys, as_json):
    code, out, err = _run(tmp_path, capsys, UNCONTROLLABLE, *(["--json"] if as_json else []))
    message = ("problem 'uncontrollable': the target is outside the reachable subspace of "
               "the linear model: the controls cannot move x2, v2, and the final conditions "
               "need to change x2 by 1")
    advice = "actuate these coordinates or free them in the final conditions"
    assert code == 3
    assert err == f"flexdyn slew: numerical trouble: uncontrollable: {message} ({advice})\n"
    if as_json:
        assert json.loads(out) == {"problem": "uncontrollable", "status": "uncontrollable",
                                   "message": message, "advice": advice, "t_final": None}
    else:
        assert out == ""


def test_uncontrollable_combination_is_written_with_the_state_names():
    # equal forces on two free masses: only the centre of mass moves; x1 - x2 cannot
    dyn = mck_dynamics(M=np.eye(2), C=np.zeros((2, 2)), K=np.zeros((2, 2)), B=[[1], [1]])
    I = np.eye(4)
    p = SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", I, 0, 0),),
                    final=(LinearConstraint("final", I, [1, 0, 0, 0], [1, 0, 0, 0]),),
                    control_lower=[-1], control_upper=[1], name="split")
    with pytest.raises(InfeasibleError) as info:
        solve(p)
    assert info.value.status == "uncontrollable"
    assert info.value.message == (
        "problem 'split': the target is outside the reachable subspace of the linear "
        "model: the controls cannot move x1 - x2, v1 - v2, and the final conditions need "
        "to change x1 - x2 by 1")


def test_nonlinear_unactuated_pendulum_is_named():
    # an actuated cart (x1, x2) and an unactuated pendulum (x3, x4) at rest: the pendulum
    # cannot be moved by any control (structural Jacobian), whatever the time
    import casadi as ca

    dyn = NonlinearDynamics(builder=lambda x, u: ca.vertcat(x[1], u[0], x[3], -ca.sin(x[2])),
                            n_states=4, n_controls=1)
    I = np.eye(4)
    p = SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", I, 0, 0),),
                    final=(LinearConstraint("final", I, [1, 0, 0.5, 0], [1, 0, 0.5, 0]),),
                    control_lower=[-1], control_upper=[1], time=TimeSpec(guess=2.0),
                    name="cart")
    with pytest.raises(InfeasibleError) as info:
        solve(p)
    assert info.value.message == (
        "problem 'cart': the target is outside the states the controls drive through the "
        "model's Jacobian (at every state): the controls cannot move x3, x4, and the final "
        "conditions need to change x3 by 0.5")


def test_drifting_unactuated_mass_is_not_called_uncontrollable():
    # mass 2 is not actuated but moves at 0.5: at the fixed t_f = 2 it is where the
    # target wants it, so the problem is feasible (no false alarm)
    dyn = mck_dynamics(M=np.eye(2), C=np.zeros((2, 2)), K=np.zeros((2, 2)), B=[[1], [0]])
    I = np.eye(4)
    p = SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", I, [0, 0, 0, 0.5],
                                                            [0, 0, 0, 0.5]),),
                    final=(LinearConstraint("final", I, [0.5, 1, 0, 0.5], [0.5, 1, 0, 0.5]),),
                    control_lower=[-1], control_upper=[1],
                    time=TimeSpec(guess=2.0, lower=2.0, upper=2.0))
    sol = solve(p)
    assert abs(sol.t_final - 2.0) < 1e-12 and sol.verification.final_error_rel < 1e-6


@pytest.mark.parametrize("as_json", [False, True])
def test_time_bound_below_the_energy_bound_is_named(tmp_path, capsys, as_json):
    code, out, err = _run(tmp_path, capsys, TIME_BOUND, *(["--json"] if as_json else []))
    message = ("problem 'infeasible time bound': the final-time upper bound 3 is below the "
               "minimum time: every control within the bounds needs t_f >= 3.898 "
               "(minimum-energy bound)")
    assert code == 3
    assert err == (f"flexdyn slew: numerical trouble: infeasible: {message} (raise time.upper "
                   "or the control bounds)\n")
    if as_json:
        data = json.loads(out)
        assert data["status"] == "infeasible" and data["message"] == message
        assert data["t_final"] is None


def test_time_bound_between_energy_bound_and_minimum_is_named(tmp_path, capsys):
    # 4.0 is above the energy bound 3.8986 but below the minimum 4.21787: IPOPT says
    # infeasible (it used to blame 'initial v'); solved without the bound, the minimum
    # time is reported
    code, _, err = _run(tmp_path, capsys, TIME_BOUND.replace("upper: 3.0", "upper: 4.0"))
    assert code == 3
    assert err == ("flexdyn slew: numerical trouble: infeasible: problem 'infeasible time "
                   "bound': the final-time upper bound 4 is below the minimum time 4.21787 "
                   "(solved without the bound) (raise time.upper or the control bounds)\n")


def test_fixed_final_time_too_short_is_named(double_integrator):
    p = double_integrator().with_changes(time=TimeSpec(lower=1.5, upper=1.5))
    with pytest.raises(InfeasibleError) as info:
        solve(p)
    assert info.value.message == (
        "problem 'DI': the fixed final time 1.5 is below the minimum time: every control "
        "within the bounds needs t_f >= 1.861 (minimum-energy bound)")
