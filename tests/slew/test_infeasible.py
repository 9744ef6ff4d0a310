"""Infeasible problems are reported as infeasible, naming the violated constraint."""

import pytest

from flexdyn.errors import InfeasibleError
from flexdyn.slew import LinearConstraint, solve


def test_target_outside_path_constraint(double_integrator):
    p = double_integrator(path=(LinearConstraint("x <= 0.5", [[1, 0]], -1, 0.5),))
    with pytest.raises(InfeasibleError, match="x <= 0.5"):
        solve(p)


def test_final_time_too_short_for_the_bounds(double_integrator):
    # min time is 2; allowing at most 1.5 cannot reach the target: named before any NLP
    # (the minimum-energy bound 12^(1/4) = 1.8612, see test_reachability.py)
    p = double_integrator(time_upper=1.5)
    with pytest.raises(InfeasibleError) as info:
        solve(p)
    assert str(info.value) == (
        "infeasible: problem 'DI': the final-time upper bound 1.5 is below the minimum time: "
        "every control within the bounds needs t_f >= 1.861 (minimum-energy bound) "
        "(raise time.upper or the control bounds)")


def test_contradictory_bounds(double_integrator):
    p = double_integrator(path=(LinearConstraint("box", [[0, 1]], 1.0, -1.0),))
    with pytest.raises(InfeasibleError, match="box"):
        solve(p)
