"""Sylvester-matrix solutions of a x + b y = c: recovery of known solutions, residuals at
machine precision, and a clear error for a common root."""

import numpy as np
import numpy.polynomial.polynomial as P
import pytest

from flexdyn.errors import IllConditionedError
from flexdyn.feedforward.diophantine import solve_diophantine, sylvester_matrix


def test_sylvester_matrix_multiplies():
    rng = np.random.default_rng(1)
    a, b = rng.normal(size=4), rng.normal(size=3)
    x, y = rng.normal(size=3), rng.normal(size=4)
    S = sylvester_matrix(a=a, b=b, deg_x=2, deg_y=3)
    np.testing.assert_allclose(S @ np.concatenate([x, y]),
                               P.polyadd(P.polymul(a, x), P.polymul(b, y)), atol=1e-14)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_recovers_the_minimal_solution(seed):
    rng = np.random.default_rng(seed)
    a = P.polyfromroots(rng.uniform(1.2, 3.0, size=3))          # "unstable" roots
    b = P.polyfromroots(rng.uniform(-0.9, 0.9, size=4))         # "stable" roots
    x = rng.normal(size=5)                                      # deg 4
    y = rng.normal(size=3)                                      # deg 2 < deg a
    c = P.polyadd(P.polymul(a, x), P.polymul(b, y))
    sol = solve_diophantine(a=a, b=b, c=c, deg_x=4, deg_y=2)
    np.testing.assert_allclose(sol.x, x, atol=1e-10)
    np.testing.assert_allclose(sol.y, y, atol=1e-10)
    assert sol.residual < 1e-15


def test_common_root_is_reported():
    a = P.polyfromroots([1.5, 2.0])
    b = P.polyfromroots([1.5, 0.3])
    with pytest.raises(IllConditionedError):
        solve_diophantine(a=a, b=b, c=[1.0, 0.0, 0.0, 1.0], deg_x=1, deg_y=1)


def test_paper_design_residuals_are_at_machine_precision(paper_gd):
    from flexdyn.feedforward.steering import choose_epsilon, design_steering

    d = design_steering(model=paper_gd, epsilon=choose_epsilon(model=paper_gd), accuracy=1e-6)
    assert len(d.residuals) == 2 and max(d.residuals) < 1e-15
    # and the identities hold coefficient by coefficient
    lhs = P.polyadd(P.polymul(d.A, d.Nu), P.polymul(d.B, d.Ns))
    tol = 1e-13 * np.max(np.abs(d.D))
    # the products may carry coefficients above deg D that are rounding (e.g. 2.8e-17):
    # they must be zero to the same tolerance, then the rest must match D
    assert lhs.size >= d.D.size and np.all(np.abs(lhs[d.D.size:]) <= tol)
    np.testing.assert_allclose(lhs[: d.D.size], d.D, atol=tol)
    zk = np.zeros(d.k_pre + 1)
    zk[-1] = 1.0
    rhs = P.polyadd(P.polymul(d.P, d.Nu), P.polymul(d.B0, zk))
    np.testing.assert_allclose(rhs[: d.B.size], d.B, atol=1e-14)
    assert np.max(np.abs(rhs[d.B.size:])) < 1e-14


def test_structured_truncation_equals_the_dense_sylvester_solution():
    """Second equation of (26), x a + y z^k = c: block-triangular substitution = dense LU."""
    from flexdyn.feedforward.diophantine import solve_truncation

    rng = np.random.default_rng(7)
    a = P.polyfromroots([1.03, 1.2 + 0.3j, 1.2 - 0.3j, 2.5]).real
    c = rng.normal(size=4)
    for k in (5, 60, 300):
        zk = np.zeros(k + 1)
        zk[k] = 1.0
        dense = solve_diophantine(a=a, b=zk, c=c, deg_x=k - 1, deg_y=3)
        fast = solve_truncation(a=a, c=c, k=k)
        np.testing.assert_allclose(fast.x, dense.x, atol=1e-12 * np.max(np.abs(dense.x)))
        np.testing.assert_allclose(fast.y, dense.y, atol=1e-12 * np.max(np.abs(dense.y)) + 1e-15)
        assert fast.residual < 1e-15
