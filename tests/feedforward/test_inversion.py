"""Peers: ZPETC (zero-phase property, DC gain), continuous stable inversion (DCP)
reproducing the reference through the model, and their failure modes."""


import numpy as np
import numpy.polynomial.polynomial as P
import pytest

from flexdyn.errors import InfeasibleError, InputError
from flexdyn.feedforward.dcp import choose_epsilon_continuous, stable_inversion_continuous
from flexdyn.feedforward.discretize import DiscreteModel, real_poly_from_roots, zoh
from flexdyn.feedforward.filtering import advance
from flexdyn.feedforward.inversion import zpetc, zpetc_preview
from flexdyn.feedforward.reference import RestToRest
from flexdyn.feedforward.zeros import invariant_zeros, split_zeros
from flexdyn.feedforward import statespace as SS


def test_zpetc_output_is_the_zero_phase_filtered_reference():
    """Tomizuka: y = z^-nu N^u(z) N^u(1/z) z^nu / N^u(1)^2 y* (zero phase, unit DC gain)."""
    m = DiscreteModel(zeros=np.array([-1.3, 0.5, 1.0 * np.exp(2.5j), np.exp(-2.5j)]),
                      poles=np.array([1.0, 1.0, 0.7 + 0.3j, 0.7 - 0.3j, 0.2, -0.1]),
                      gain=0.2, dt=0.01, method="test")
    assert zpetc_preview(model=m) == 2 + 3
    k = np.arange(-20, 300)
    tau = np.clip(k / 150, 0, 1)
    y = tau**4 * (35 - 84 * tau + 70 * tau**2 - 20 * tau**3)
    u = zpetc(model=m, y_star=y)
    out = SS.simulate(m.realization(), u)
    Nu = real_poly_from_roots([-1.3, np.exp(2.5j), np.exp(-2.5j)])
    filt = P.polymul(Nu, Nu[::-1]) / P.polyval(1.0, Nu) ** 2
    expect = np.concatenate([np.zeros(3), advance(y, poly=filt)])[: y.size]   # z^-nu delay
    np.testing.assert_allclose(out, expect, atol=1e-12)
    assert out[-1] == pytest.approx(1.0, abs=1e-12)                       # DC gain 1


def test_zpetc_gain_explodes_for_slow_unstable_zeros(paper_gd):
    """With unstable zeros at |z| = e^{sigma T} ~ 1.03 the compensation N^u(1)^2 is tiny:
    the zero-phase filter amplifies the Nyquist band by (|N^u(-1)| / N^u(1))^2 > 1e10 --
    the reason ZPETC fails on this plant."""
    s = split_zeros(paper_gd.zeros)
    Nu = real_poly_from_roots(np.concatenate([s.unstable, s.on_circle]))
    assert (P.polyval(-1.0, Nu) / P.polyval(1.0, Nu)) ** 2 > 1e10


def _dcp_error(ss, ref, dt, pre):
    k0, k1 = -int(pre / dt), int((ref.duration + 0.5) / dt)
    u = stable_inversion_continuous(ss=ss, reference=ref, dt=dt, k_start=k0, k_stop=k1)
    y = SS.simulate(zoh(ss, dt=dt).realization(), u)
    return np.max(np.abs(y - ref.evaluate(np.arange(k0, k1) * dt)))


def test_dcp_input_reproduces_the_reference_through_the_model(modal):
    """Interval-averaged DCP input, held: the model's output follows y_d with an O(T^2)
    error; the anti-causal tail starts 3 s early (e^{-5.25 * 3} ~ 1e-7)."""
    ss = modal.modal_model(n_modes=4, form="modal").statespace()
    ref = RestToRest(distance=0.5, duration=1.5, smoothness=3)
    e1 = _dcp_error(ss, ref, 0.005, 5.0)
    e2 = _dcp_error(ss, ref, 0.0025, 5.0)
    assert e1 < 2e-5 * ref.distance      # measured 3.5e-6 m
    assert e1 / e2 > 3.0                 # second order: 4


def test_dcp_rejects_imaginary_zeros_and_eps_moves_them(modal):
    ss = modal.modal_model(n_modes=4, form="paper").statespace()
    ref = RestToRest(distance=0.5, duration=1.5, smoothness=3)
    with pytest.raises(InfeasibleError) as info:
        stable_inversion_continuous(ss=ss, reference=ref, dt=0.005, k_start=-10, k_stop=400)
    assert info.value.status == "zero-on-imaginary-axis"
    eps = choose_epsilon_continuous(ss=ss)
    z = invariant_zeros(SS.with_feedthrough(ss, SS.feedthrough(ss) + eps))
    assert np.all(np.abs(z.real) > 1e-6 * np.abs(z))
    # flipping the sign of the small feedthrough of (25) turns the pair real
    assert SS.feedthrough(ss) + eps < 0 < SS.feedthrough(ss)
    assert abs(eps) < 2.5 * SS.feedthrough(ss)


def test_dcp_needs_a_smooth_enough_reference(modal):
    ss = modal.modal_model(n_modes=4, form="modal").statespace()        # relative degree 2
    ramp = RestToRest(distance=0.5, duration=1.5, kind="ramp")
    with pytest.raises(InputError):
        stable_inversion_continuous(ss=ss, reference=ramp, dt=0.005, k_start=-10, k_stop=400)
