"""Steering along zeros (26) against the discrete stable-inversion oracle (anti-causal
filtering, no Diophantine equation): agreement within the rigorous truncation bound and
at the rate |z_u|^-k_pre, exact tracking on the discrete model, unit-circle zeros."""

import math

import numpy as np
import pytest

from flexdyn.errors import InfeasibleError
from flexdyn.feedforward.discretize import DiscreteModel
from flexdyn.feedforward.filtering import differences
from flexdyn.feedforward.inversion import stable_inversion_discrete
from flexdyn.feedforward.steering import (choose_epsilon, design_steering,
                                          pre_action_length)
from flexdyn.feedforward.zeros import split_zeros
from flexdyn.feedforward import statespace as SS

TS = 0.005


def _toy():
    """G_d = 0.7 (z - 1.25)(z - 0.5)(z + 0.4) / ((z - 1)^2 (z - 0.3)(z - 0.6 - 0.2j)(z - 0.6 + 0.2j))."""
    return DiscreteModel(zeros=np.array([1.25, 0.5, -0.4], complex),
                         poles=np.array([1.0, 1.0, 0.3, 0.6 + 0.2j, 0.6 - 0.2j], complex),
                         gain=0.7, dt=0.01, method="toy")


def _smooth(k, n):
    tau = np.clip(k / n, 0.0, 1.0)
    return tau**4 * (35 - 84 * tau + 70 * tau**2 - 20 * tau**3)       # C^3 rest-to-rest


def test_matches_stable_inversion_within_the_truncation_bound_and_rate():
    m = _toy()
    k = np.arange(-400, 500)
    y = _smooth(k, 200)
    u_si = stable_inversion_discrete(model=m, y_star=y)
    diffs = {}
    for kp in (10, 20, 40):
        d = design_steering(model=m, k_pre=kp)
        du = np.max(np.abs(d.feedforward(y) - u_si))
        assert du <= d.truncation_bound(y) * (1 + 1e-9) + 1e-13
        diffs[kp] = du
    # a single unstable zero 1.25: the difference decays like 1.25^-k_pre
    rate = (diffs[20] / diffs[40]) ** (1 / 20)
    assert rate == pytest.approx(1.25, rel=0.03)
    assert diffs[40] < 10 * 1.25 ** -40 * np.max(np.abs(u_si))


def test_exact_tracking_on_the_discrete_model():
    m = _toy()
    d = design_steering(model=m, accuracy=1e-9)
    assert d.truncation_level <= 1e-9 < 1.25 ** -(d.k_pre - 1)
    k = np.arange(-(d.pre_action_samples + 50), 500)
    y = _smooth(k, 200)
    u = d.feedforward(y)
    out = SS.simulate(m.realization(), u)
    g = SS.simulate(m.realization(), np.r_[1.0, np.zeros(k.size - 1)])
    bound = np.sum(np.abs(g)) * d.truncation_bound(y)
    err = np.max(np.abs(out - y))
    assert err <= bound and err < 1e-7
    # the input starts pre_action_samples before the first nonzero reference sample (k = 1)
    first = np.nonzero(u)[0][0]
    assert k[first] == 1 - d.pre_action_samples
    # and returns to rest: with (z - 1)^2 kept exact no steady torque remains
    assert abs(u[-1]) <= d.truncation_bound(y)


def test_pre_action_length_rule():
    assert pre_action_length(min_unstable_modulus=1.25, accuracy=1e-6) == \
        math.ceil(6 * math.log(10) / math.log(1.25))
    with pytest.raises(Exception):
        pre_action_length(min_unstable_modulus=1.25, accuracy=2.0)


def test_zero_on_the_unit_circle_with_eps_zero_is_reported(paper_gd):
    with pytest.raises(InfeasibleError) as info:
        design_steering(model=paper_gd, epsilon=0.0)
    msg = str(info.value)
    assert info.value.status == "zero-on-unit-circle"
    assert "unit circle" in msg and "epsilon" in msg and "(27)" in msg
    with pytest.raises(InfeasibleError):
        stable_inversion_discrete(model=paper_gd, y_star=np.ones(10))


def test_paper_design_against_the_oracle_and_on_the_model(paper_gd, reference):
    """accuracy 1e-4 keeps the truncation above the rounding floor of filtering with these
    clustered polynomials (~1e-7 max|u|, measured at accuracy 1e-8)."""
    eps = choose_epsilon(model=paper_gd)
    d = design_steering(model=paper_gd, epsilon=eps, accuracy=1e-4)
    split = split_zeros(d.model.zeros)
    assert split.on_circle.size == 0 and split.unstable.size == 5
    assert np.min(np.abs(np.log(np.abs(d.model.zeros)))) >= 0.013    # the auto margin
    # grid long enough for the oracle's tail (1e-14)
    pre = int(math.log(1e14) / math.log(split.min_unstable_modulus))
    k = np.arange(-pre, int(reference.duration / TS) + 400)
    y = reference.evaluate(k * TS)
    u = d.feedforward(y)
    u_si = stable_inversion_discrete(model=d.model, y_star=y)
    du = np.max(np.abs(u - u_si))
    assert 1e-3 * d.truncation_bound(y) < du <= d.truncation_bound(y)
    # exact tracking of y^ = y + eps u on G^_d, within the bound propagated through G^_d
    out = SS.simulate(d.model.realization(), u)
    g = SS.simulate(d.model.realization(), np.r_[1.0, np.zeros(k.size - 1)])
    assert np.max(np.abs(out - y)) <= np.sum(np.abs(g)) * d.truncation_bound(y)
    assert np.max(np.abs(out - y)) < 2e-4 * reference.distance
    # the true output of G_d then differs from y* by eps u (27), small here
    real = SS.simulate(paper_gd.realization(), u)
    np.testing.assert_allclose(real, out - eps * u, atol=1e-9)
    assert abs(eps) * np.max(np.abs(u)) < 1e-3 * reference.distance


def test_integrator_factor_keeps_the_rest_torque_zero(paper_gd, reference):
    """Expanding D with its double root at z = 1 leaves D(1) ~ 1e-15 instead of 0, which
    the tiny N(1) of zeros clustered near 1 turns into a steady torque at rest; keeping
    (z - 1)^2 exact removes it (the torque at rest is then at the truncation level)."""
    d = design_steering(model=paper_gd, epsilon=choose_epsilon(model=paper_gd), accuracy=1e-8)
    k = np.arange(-(d.pre_action_samples + 10), int(reference.duration / TS) + 800)
    y = reference.evaluate(k * TS)
    u = d.feedforward(y)
    assert abs(u[-1]) < 1e-7 * np.max(np.abs(u))
    # the same design with the poles at 1 + ulp (so D is expanded) leaves a steady torque
    from dataclasses import replace

    p = d.model.poles.copy()
    p[p == 1.0] = np.nextafter(1.0, 2.0)
    naive = design_steering(model=replace(d.model, poles=p), k_pre=d.k_pre)
    assert naive.integrators == 0
    assert abs(naive.feedforward(y)[-1]) > 100 * abs(u[-1])
    np.testing.assert_allclose(differences(y, order=2)[-5:], 0.0, atol=0)
