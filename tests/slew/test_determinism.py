"""Slew answers do not depend on the machine's load: every budget is a count, not a time."""

import itertools
import time

import numpy as np

from flexdyn.slew import Objective, solve


def _fingerprint(sol):
    return (sol.t_final, sol.status, tuple(np.asarray(sol.controls).ravel()),
            tuple((h["step"], h.get("iterations"), h.get("t_final")) for h in sol.history),
            None if sol.convergence is None else tuple(sol.convergence["t_final"]))


def test_same_case_twice_and_on_a_slow_machine_gives_identical_results(double_integrator,
                                                                       monkeypatch):
    # effort-weighted controls converge as O(h^2), so the convergence check wants its
    # extra interval-halving rounds: with a wall-clock budget their number (and the
    # answer) depended on how fast the machine was at that moment
    p = double_integrator().with_changes(objective=Objective(time=1.0, effort=0.5))
    first, second = solve(p), solve(p)
    assert _fingerprint(first) == _fingerprint(second)
    clock = itertools.count(0.0, 1000.0)  # every reading 1000 s later: a very slow machine
    monkeypatch.setattr(time, "perf_counter", lambda: next(clock))
    slow = solve(p)
    assert _fingerprint(slow) == _fingerprint(first)
    assert len(first.convergence["t_final"]) == 3  # the extra round did run


def test_ipopt_gets_no_wall_clock_limit(two_mass, monkeypatch):
    import casadi

    seen = []
    real = casadi.nlpsol

    def spy(name, plugin, nlp, opts=None):
        seen.append(dict(opts or {}))
        return real(name, plugin, nlp, opts or {})

    monkeypatch.setattr(casadi, "nlpsol", spy)
    solve(two_mass())
    assert seen and all("ipopt.max_wall_time" not in o for o in seen)
    assert all(o["ipopt.max_iter"] > 0 for o in seen)
