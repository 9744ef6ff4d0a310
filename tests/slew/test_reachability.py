"""Reachable subspace and the minimum-energy lower bound on the minimum time.

References written for the tests: the Kalman rank (numpy on [B, AB, ...]), the closed form
of the double integrator's minimum energy, and the Gramian by numerical quadrature.
"""

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.optimize

from flexdyn.slew import LinearConstraint, LinearDynamics, SlewProblem, TimeSpec, mck_dynamics
from flexdyn.slew.analytic import two_mass_bang_bang
from flexdyn.slew.reachability import reachable_subspace, time_lower_bound


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_reachable_subspace_dimension_is_the_kalman_rank(seed):
    # a random 6-state system whose last 2 states (an oscillator) no control reaches,
    # in random coordinates
    rng = np.random.default_rng(seed)
    A = np.zeros((6, 6))
    A[:4, :4] = rng.normal(size=(4, 4))
    A[4:, 4:] = [[0, 1], [-2, 0]]
    A[:4, 4:] = rng.normal(size=(4, 2))  # the unreachable part drives the rest: still unreachable
    B = np.vstack([rng.normal(size=(4, 1)), np.zeros((2, 1))])
    T = np.linalg.qr(rng.normal(size=(6, 6)))[0]
    A, B = T @ A @ T.T, T @ B
    kalman = np.hstack([np.linalg.matrix_power(A, k) @ B for k in range(6)])
    R = reachable_subspace(A, B)
    assert R.shape[1] == np.linalg.matrix_rank(kalman) == 4
    np.testing.assert_allclose(R.T @ R, np.eye(4), atol=1e-12)
    # the Kalman columns lie in span(R)
    np.testing.assert_allclose(R @ (R.T @ kalman), kalman, atol=1e-9 * np.abs(kalman).max())


def _di(*, d=1.0, a=1.0, T_upper=np.inf):
    dyn = LinearDynamics(A=[[0, 1], [0, 0]], B=[[0], [1]])
    I = np.eye(2)
    return SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", I, 0, 0),),
                       final=(LinearConstraint("final", I, [d, 0], [d, 0]),),
                       control_lower=[-a], control_upper=[a], time=TimeSpec(upper=T_upper))


@pytest.mark.parametrize("d, a", [(1.0, 1.0), (3.0, 0.5)])
def test_double_integrator_bound_closed_form(d, a):
    # minimum-energy rest-to-rest transfer over d: E(T) = 12 d^2 / T^3 (u = 6d/T^2 (1 - 2t/T));
    # with |u| <= a the energy available is a^2 T, so T >= (12 d^2 / a^2)^(1/4) <= 2 sqrt(d/a)
    ref = (12 * d ** 2 / a ** 2) ** 0.25
    lb = time_lower_bound(_di(d=d, a=a))
    assert abs(lb - ref) / ref < 1e-8
    assert lb < 2 * np.sqrt(d / a)


def _chain(n, *, m=1.0, k=1.0, d=1.0, u=1.0):
    K = k * (np.diag([1] + [2] * (n - 2) + [1]) - np.diag(np.ones(n - 1), 1)
             - np.diag(np.ones(n - 1), -1))
    B = np.zeros((n, 1))
    B[0] = 1
    dyn = mck_dynamics(M=m * np.eye(n), C=np.zeros((n, n)), K=K, B=B)
    I = np.eye(2 * n)
    xf = np.concatenate([np.full(n, d), np.zeros(n)])
    return SlewProblem(dynamics=dyn, initial=(LinearConstraint("initial", I, 0, 0),),
                       final=(LinearConstraint("final", I, xf, xf),),
                       control_lower=[-u], control_upper=[u])


def test_two_mass_bound_by_quadrature_and_below_the_optimum():
    # reference: W(T) = int_0^T e^{As} B B^T e^{A^T s} ds by adaptive quadrature, the
    # crossing r^T W^{-1} r = T by brentq
    p = _chain(2)
    A, B = p.dynamics.linear
    r = np.array([1.0, 1, 0, 0])

    def excess(T):
        W = scipy.integrate.quad_vec(lambda s: (E := scipy.linalg.expm(A * s) @ B) @ E.T,
                                     0.0, T, epsabs=1e-13, epsrel=1e-12)[0]
        return r @ np.linalg.solve(W, r) - T

    ref = scipy.optimize.brentq(excess, 2.0, 4.2, xtol=1e-12)
    lb = time_lower_bound(p)
    assert abs(lb - ref) / ref < 1e-7
    assert 3.0 < lb < two_mass_bang_bang(d=1.0).t_final  # 3.8986 < 4.2179


def test_bound_scales_like_the_problem():
    # m = 1000, k = 1.6, d = 0.625 is the unit chain with time x 25 (repro badly_scaled)
    unit, bad = time_lower_bound(_chain(3)), time_lower_bound(_chain(3, m=1000, k=1.6, d=0.625))
    assert abs(bad - 25 * unit) / bad < 1e-8


def test_no_bound_when_the_start_moves():
    # an initial velocity makes E(T) non-monotone: no bound is claimed
    p = _di()
    I = np.eye(2)
    p = p.with_changes(initial=(LinearConstraint("initial", I, [0, 0.5], [0, 0.5]),))
    assert time_lower_bound(p) is None
