"""Rosenbrock-pencil zeros, unit-circle detection and the output perturbation (27)."""

import numpy as np
import numpy.polynomial.polynomial as P
import pytest

from flexdyn.feedforward.discretize import DiscreteModel, zpk_realization
from flexdyn.feedforward.zeros import invariant_zeros, split_zeros, unit_circle_distance


def test_pencil_zeros_of_a_known_transfer_function():
    r = zpk_realization(zeros=[0.5 + 0.25j, 0.5 - 0.25j, 3.0],
                        poles=[0.9, -0.2, 0.1 + 0.3j, 0.1 - 0.3j], gain=1.7, dt=0.1)
    z = invariant_zeros(r)
    want = np.array([0.5 - 0.25j, 0.5 + 0.25j, 3.0])
    assert z.size == 3
    assert np.abs(z[:, None] - want[None, :]).min(axis=1).max() < 1e-12
    # a biproper model: as many zeros as poles
    rb = zpk_realization(zeros=[2.0, 0.3], poles=[0.5, -0.5], gain=0.8, dt=0.1)
    assert invariant_zeros(rb).size == 2


def test_split_zeros_with_tolerance():
    z = np.array([0.5, 2.0, np.exp(0.3j), np.exp(-0.3j), 1 + 1e-9, 1.5 * np.exp(1j)])
    s = split_zeros(z, tol=1e-6)
    assert s.on_circle.size == 3 and s.stable.size == 1 and s.unstable.size == 2
    assert s.min_unstable_modulus == pytest.approx(1.5)
    assert split_zeros(z, tol=1e-12).on_circle.size == 2
    np.testing.assert_allclose(unit_circle_distance([np.e, 1 / np.e, 1j]), [1, 1, 0])


def test_perturbation_27_gives_the_roots_of_N_plus_eps_D():
    zeros = [0.3, 1.4, -0.6 + 0.2j, -0.6 - 0.2j]
    poles = [1.0, 1.0, 0.8 + 0.5j, 0.8 - 0.5j, 0.2]
    m = DiscreteModel(zeros=np.array(zeros, complex), poles=np.array(poles, complex), gain=0.4,
                      dt=0.01, method="test")
    for eps in (1e-3, -0.05, 0.7):
        hat = m.perturbed(eps)
        roots = P.polyroots(P.polyadd(m.numerator(), eps * m.denominator()))
        d = np.abs(hat.zeros[:, None] - roots[None, :]).min(axis=1)
        assert hat.zeros.size == roots.size and d.max() < 1e-9
        assert hat.gain == pytest.approx(eps, rel=1e-9)   # deg N < deg D: leading coeff eps
        z = np.exp(1j * np.array([0.2, 1.3]))
        np.testing.assert_allclose(hat.evaluate(z), m.evaluate(z) + eps, rtol=1e-10)


def test_unit_circle_zeros_of_the_printed_model_survive_small_eps(paper_gd):
    """N and D of the undamped matched model are self-reciprocal, so a simple zero on the
    unit circle moves *along* it under a small eps (eq. 27 cannot push it off until two
    circle zeros collide at z = -1, at eps* = -G_d(-1))."""
    s = split_zeros(paper_gd.zeros)
    assert s.on_circle.size == 2
    for eps in (1e-6, -1e-6, 1e-4, -1e-3):
        assert split_zeros(paper_gd.perturbed(eps).zeros, tol=1e-8).on_circle.size == 2
    eps_star = -paper_gd.evaluate(np.array([-1.0 + 0j]))[0].real
    beyond = split_zeros(paper_gd.perturbed(1.05 * eps_star).zeros, tol=1e-6)
    assert beyond.on_circle.size == 0
