"""Exact member matrices against independent constructions.

References: the transfer matrix exp(A L) of the field equations (scipy.linalg.expm,
moderate lambda where it is accurate); the static Euler-Bernoulli stiffness
EI/L^3 [[12, 6L, -12, 6L], ...]; the Williams-Wittrick J0 formula.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.linalg import expm

from flexdyn.tmm.eb import eb_clamped_count, eb_dynamic_stiffness
from flexdyn.tmm.uniform import stiffness_from_uf, timoshenko_dynamic_stiffness, \
    timoshenko_transfer

EI, RHOA, L = 2.0, 3.0, 1.3


def field_matrix(s2, kGA=np.inf, rhoI=0.0, EI=EI, rhoA=RHOA):
    """Field matrix for the state [w, psi, V, M] (the [u; f] order):
    w' = psi + V/kGA, psi' = M/EI, V' = rhoA s^2 w, M' = rhoI s^2 psi - V."""
    return np.array([[0, 1, 0 if np.isinf(kGA) else 1 / kGA, 0], [0, 0, 0, 1 / EI],
                     [rhoA * s2, 0, 0, 0], [0, rhoI * s2, -1, 0]], dtype=complex)


def stiffness_via_expm(s2, **kw):
    """Reference written here: D from T = expm(A L) by D_aa = T_uf^-1 T_uu etc."""
    T = expm(field_matrix(s2, **kw) * L)
    Tuu, Tuf, Tfu, Tff = T[:2, :2], T[:2, 2:], T[2:, :2], T[2:, 2:]
    iT = np.linalg.inv(Tuf)
    return np.block([[iT @ Tuu, -iT], [Tfu - Tff @ iT @ Tuu, Tff @ iT]])


@pytest.mark.parametrize("s2", [-1e-3, -1.0, -30.0, -400.0, (0.3 + 2j) ** 2, (-1 + 6j) ** 2])
def test_eb_stiffness_matches_transfer_matrix(s2):
    D = eb_dynamic_stiffness(EI=EI, mass_term=RHOA * np.array([s2]), length=L)[0]
    ref = stiffness_via_expm(s2)
    assert_allclose(D, ref, rtol=1e-11, atol=1e-11 * np.abs(ref).max())


def test_eb_static_limit():
    D = eb_dynamic_stiffness(EI=1.0, mass_term=np.array([0.0]), length=1.0)[0]
    ref = np.array([[12, 6, -12, 6], [6, 4, -6, 2], [-12, -6, 12, -6], [6, 2, -6, 4]], float)
    assert_allclose(D, ref, rtol=1e-15, atol=1e-14)


def test_eb_series_and_closed_form_agree_at_the_switch():
    # |lambda| = 1.5 is where the power series hands over to the scaled closed form
    mu = np.array([1.5**4 * (1 - 1e-9), 1.5**4 * (1 + 1e-9)])
    D = eb_dynamic_stiffness(EI=1.0, mass_term=-mu, length=1.0)
    assert_allclose(D[0], D[1], rtol=1e-8)


def test_eb_no_overflow_far_beyond_double_products():
    # lambda = 2000: the plain transfer matrix would hold e^2000; the stiffness is finite
    lam = 2000.0
    D = eb_dynamic_stiffness(EI=1.0, mass_term=np.array([-(lam**4)]), length=1.0)[0]
    assert np.all(np.isfinite(D))
    assert_allclose(D, D.T, rtol=1e-14)


@pytest.mark.parametrize("s2", [-1e-3, -1.0, -500.0, -1e5, (0.3 + 2j) ** 2])
def test_generic_doubling_matches_eb_closed_form(s2):
    s2 = np.array([s2])
    D = eb_dynamic_stiffness(EI=EI, mass_term=RHOA * s2, length=L)[0]
    Dg = timoshenko_dynamic_stiffness(EI=EI, kGA=np.inf, mass_term=RHOA * s2,
                                      rhoI_s2=0 * s2, length=L)[0]
    assert_allclose(Dg, D, rtol=1e-12, atol=1e-12 * np.abs(D).max())


def test_clamped_count_formula_matches_doubling_count():
    omega = np.geomspace(0.5, 2e4, 400)
    _, J = timoshenko_dynamic_stiffness(EI=EI, kGA=np.inf, mass_term=-RHOA * omega**2,
                                        rhoI_s2=0 * omega, length=L, count=True)
    J0 = eb_clamped_count(EI=EI, rhoA=RHOA, length=L, omega=omega)
    assert np.array_equal(J, J0)


def test_clamped_count_at_known_roots():
    # clamped-clamped roots of cos(l) cosh(l) = 1: 4.730040744862704, 7.853204624095838
    beta = np.array([4.730040744862704 * (1 - 1e-12), 4.730040744862704 * (1 + 1e-12),
                     7.853204624095838 * (1 + 1e-12)])
    omega = beta**2  # EI = rhoA = L = 1
    assert list(eb_clamped_count(EI=1.0, rhoA=1.0, length=1.0, omega=omega)) == [0, 1, 2]


def test_clamped_count_of_a_short_member_is_zero_and_certain():
    """Far below the first clamped-clamped root the count is zero, certainly. The sign's
    expression ``2 e^-l - cos(l) (1 + e^-2l)`` cancels there: a member of 1e-4 of its
    chain below a few rad/s gave ``J0 = -1``, flagged uncertain, so its chain's counts
    were uncertain at every low frequency and the chain was refused."""
    import mpmath as mp

    omega = np.geomspace(1e-6, 1e2, 50)
    J0, ok = eb_clamped_count(EI=1.0, rhoA=1.0, length=1e-4, omega=omega, certain=True)
    assert np.all(J0 == 0) and np.all(ok)
    # either side of the first root (mpmath, 30 digits): 0 then 1, both certain
    with mp.workdps(30):
        lam1 = float(mp.findroot(lambda x: mp.cos(x) * mp.cosh(x) - 1, 4.73))
    omega = lam1**2 * np.array([1 - 1e-9, 1 + 1e-9])
    J0, ok = eb_clamped_count(EI=1.0, rhoA=1.0, length=1.0, omega=omega, certain=True)
    assert J0.tolist() == [0, 1] and ok.all()


@pytest.mark.parametrize("s2", [-4.0, -40.0, (0.5 + 3j) ** 2])
def test_timoshenko_transfer_matches_expm(s2):
    kGA, rhoI = 50.0, 0.01
    T = timoshenko_transfer(EI=EI, kGA=kGA, mass_term=RHOA * np.array([s2]),
                            rhoI_s2=rhoI * np.array([s2]), length=L)[0]
    ref = expm(field_matrix(s2, kGA=kGA, rhoI=rhoI) * L)
    assert_allclose(T, ref, rtol=1e-11, atol=1e-11 * np.abs(ref).max())
    assert abs(np.linalg.det(T) - 1) < 1e-11  # trace A = 0


@pytest.mark.parametrize("s2", [-4.0, -400.0, -2e4])
def test_timoshenko_stiffness_matches_expm_and_is_symmetric(s2):
    kGA, rhoI = 50.0, 0.01
    D = timoshenko_dynamic_stiffness(EI=EI, kGA=kGA, mass_term=RHOA * np.array([s2]),
                                     rhoI_s2=rhoI * np.array([s2]), length=L)[0]
    assert_allclose(D, D.T, rtol=1e-12, atol=1e-12 * np.abs(D).max())
    if s2 > -1000:   # expm reference is accurate only for moderate lambda
        ref = stiffness_via_expm(s2, kGA=kGA, rhoI=rhoI)
        assert_allclose(D, ref.real, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
