"""Shared problems for the slew tests."""

import numpy as np
import pytest

from flexdyn.slew import LinearConstraint, LinearDynamics, SlewProblem, TimeSpec, mck_dynamics


@pytest.fixture
def double_integrator():
    def make(*, d=1.0, u=1.0, guess=1.0, path=(), time_upper=np.inf):
        dyn = LinearDynamics(A=[[0, 1], [0, 0]], B=[[0], [1]])
        I = np.eye(2)
        return SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", I, [0, 0], [0, 0]),),
                           final=(LinearConstraint("final", I, [d, 0], [d, 0]),),
                           control_lower=[-u], control_upper=[u], path=tuple(path),
                           time=TimeSpec(guess=guess, upper=time_upper), name="DI")
    return make


@pytest.fixture
def two_mass():
    def make(*, d=1.0, path=()):
        dyn = mck_dynamics(M=np.eye(2), C=np.zeros((2, 2)), K=[[1, -1], [-1, 1]], B=[[1], [0]])
        I = np.eye(4)
        return SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", I, 0, 0),),
                           final=(LinearConstraint("final", I, [d, d, 0, 0], [d, d, 0, 0]),),
                           control_lower=[-1], control_upper=[1], path=tuple(path),
                           time=TimeSpec(guess=4.0), name="two-mass")
    return make
