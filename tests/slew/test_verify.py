"""verify() fails wrong trajectories, on the plant it is given.

Each test feeds a trajectory whose error is known independently (closed forms, or scipy's
solve_ivp at 1e-12) and asserts the reported numbers and the pass/fail verdict. They
catch: a final-condition check or pass threshold loosened (x1000), and verification on
the design model instead of the (nonlinear) plant.
"""

import dataclasses

import numpy as np
import pytest
import scipy.integrate

from flexdyn.slew import (LinearConstraint, LinearDynamics, NonlinearDynamics, SlewProblem,
                          SlewSolution, TimeSpec, VerificationPlant, propagate, solve, verify)
from flexdyn.slew.mesh import Mesh, Phase
from flexdyn.slew.shooting import ShootingResult, _NODE_TABLE


def _di_problem(path=()):
    dyn = LinearDynamics(A=[[0, 1], [0, 0]], B=[[0], [1]])
    I = np.eye(2)
    return SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", I, 0, 0),),
                       final=(LinearConstraint("final", I, [1, 0], [1, 0]),),
                       control_lower=[-1], control_upper=[1], path=tuple(path),
                       time=TimeSpec(guess=2.0), name="DI")


def _claimed(problem, *, U, h, X):
    """A solution that *claims* node states ``X`` for controls ``U`` on intervals ``h``."""
    h = np.asarray(h, float)
    mesh = Mesh((Phase(h / h.sum(), ("free",), float(h.sum())),))
    raw = ShootingResult(problem=problem, mesh=mesh, tables=_NODE_TABLE,
                         X=np.asarray(X, float), U=np.atleast_2d(np.asarray(U, float)),
                         durations=np.array([h.sum()]), h=h,
                         t_points=np.concatenate([[0.0], np.cumsum(h)]),
                         costates=np.zeros((2, h.size, 1)), status="claimed", success=True,
                         iterations=0, solve_time=0.0, objective=float(h.sum()))
    return SlewSolution(raw=raw)


@pytest.mark.parametrize("eps", [1e-4, 1e-5])
def test_wrong_switch_time_fails_with_its_exact_final_error(eps):
    # bang +1 for 1 s, then -1 for 1 + eps s, while the nodes claim the target (1, 0):
    # exactly, x(t_f) = 0.5 + h - h^2/2, v(t_f) = 1 - h with h = 1 + eps, so the worst
    # final error is |v| = eps, relative to max|v| = 1 during the maneuver
    sol = _claimed(_di_problem(), U=[[1.0, -1.0]], h=[1.0, 1.0 + eps],
                   X=[[0, 0.5, 1.0], [0, 1.0, 0.0]])
    v = verify(sol)
    assert abs(v.final_error - eps) < 1e-12 and abs(v.final_error_rel - eps) < 1e-12
    assert not v.passed()          # default threshold 1e-6
    assert v.passed(tol=2 * eps)


def test_bulge_between_nodes_fails_the_path_constraint():
    # +1 for 1 s then -1 for 2 s: x = 0, 0.5, 0.5 at the nodes, but x(2) = 1 between them
    # (x = 0.5 + s - s^2/2 on the second interval); the bound x <= 0.8 is violated by 0.2
    path = (LinearConstraint("x <= 0.8", [[1, 0]], -np.inf, 0.8),)
    sol = _claimed(_di_problem(path), U=[[1.0, -1.0]], h=[1.0, 2.0],
                   X=[[0, 0.5, 0.5], [0, 1.0, -1.0]])
    v = verify(sol)
    assert v.worst_path_constraint == "x <= 0.8"
    assert abs(v.path_violation - 0.2) < 1e-12 and abs(v.path_violation_rel - 0.25) < 1e-12
    assert not v.passed()


def _softening_plant(kappa):
    # x'' = u - kappa x^3: a weak nonlinear spring the linear design knows nothing of
    import casadi as ca

    return NonlinearDynamics(builder=lambda x, u: ca.vertcat(x[1], u[0] - kappa * x[0] ** 3),
                             n_states=2, n_controls=1, description="cubic spring")


def _reference_final(sol, kappa):
    """The design's piecewise-constant control on the plant by solve_ivp (rtol 1e-12)."""
    t, U = sol.t_nodes, sol.controls
    y, peak = np.zeros(2), np.zeros(2)
    for i in range(U.shape[1]):
        s = scipy.integrate.solve_ivp(lambda _, z: [z[1], U[0, i] - kappa * z[0] ** 3],
                                      (t[i], t[i + 1]), y, rtol=1e-12, atol=1e-14,
                                      dense_output=True)
        Y = s.sol(np.linspace(t[i], t[i + 1], 9))
        peak = np.maximum(peak, np.max(np.abs(Y), axis=1))
        y = s.y[:, -1]
    return y, peak


def test_nonlinear_plant_rejects_what_the_linear_design_accepts():
    kappa = 2e-4  # final error 1.3e-4: between the 1e-6 threshold and 1000x it
    plant = VerificationPlant(dynamics=_softening_plant(kappa), state_map=np.eye(2),
                              input_map=np.eye(1), name="cubic-spring plant")
    sol = solve(_di_problem().with_changes(plant=plant))
    y, peak = _reference_final(sol, kappa)
    ref_rel = float(np.max(np.abs(y - [1.0, 0.0]) / np.where(peak > 1e-9, peak, 1.0)))
    assert 1e-5 < ref_rel < 5e-4  # small, but far above the 1e-6 threshold
    v = sol.verification
    assert v.plant == "cubic-spring plant"
    assert abs(v.final_error_rel - ref_rel) < 1e-9 * max(1.0, ref_rel) + 1e-11
    assert sol.status == "verification-failed"
    # on the design (linear) model the same control passes: the plant made the difference
    design_only = verify(SlewSolution(raw=dataclasses.replace(
        sol.raw, problem=sol.problem.with_changes(plant=None))))
    assert design_only.passed()


def test_nonlinear_propagation_is_accurate():
    # CVODES on a nonlinear-wrapped oscillator x'' = -x + u against the exact ZOH
    import casadi as ca

    lin = LinearDynamics(A=[[0, 1], [-1, 0]], B=[[0], [1]])
    nl = NonlinearDynamics(builder=lambda x, u: ca.vertcat(x[1], -x[0] + u[0]), n_states=2,
                           n_controls=1)
    t_nodes = np.array([0.0, 0.7, 1.9, 3.0])
    U = np.array([[1.0, -0.5, 0.25]])
    _, X_lin = propagate(lin, x0=[0.1, 0.0], t_nodes=t_nodes, U=U)
    _, X_nl = propagate(nl, x0=[0.1, 0.0], t_nodes=t_nodes, U=U)
    np.testing.assert_allclose(X_nl, X_lin, atol=1e-11)
