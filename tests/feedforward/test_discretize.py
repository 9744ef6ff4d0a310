"""Matched pole-zero (own) and ZOH against python-control and closed forms."""

import control
import numpy as np
import pytest

from flexdyn.feedforward.discretize import matched, zoh, zpk_realization
from flexdyn.feedforward.statespace import StateSpace
from flexdyn.feedforward.zeros import invariant_zeros

TS = 0.005


def _pair(a, b):
    """Max distance between two root sets matched by nearest neighbours."""
    a, b = np.asarray(a, complex), np.asarray(b, complex)
    assert a.size == b.size
    return max(np.abs(a[:, None] - b[None, :]).min(axis=1).max(),
               np.abs(b[:, None] - a[None, :]).min(axis=1).max()) if a.size else 0.0


def test_matched_agrees_with_python_control_without_integrators():
    A = np.array([[0.0, 1.0, 0.0], [-4.0, -0.4, 1.0], [0.0, 0.0, -2.0]])
    B = np.array([[0.0], [0.0], [1.0]])
    C = np.array([[1.0, 0.3, 0.0]])
    ss = StateSpace(A, B, C, [[0.0]])
    # python-control maps no zero at infinity (our "none"); the default adds r - 1 at -1
    d = matched(ss, dt=0.1, infinite_zeros="none")
    ref = control.c2d(control.ss2tf(control.ss(A, B, C, 0.0)), 0.1, "matched")
    num = np.trim_zeros(np.asarray(ref.num[0][0], float), "f")
    den = np.asarray(ref.den[0][0], float)
    np.testing.assert_allclose(d.numerator()[::-1], num, rtol=1e-9)
    np.testing.assert_allclose(d.denominator()[::-1], den, rtol=1e-9)


def test_matched_double_integrator_is_its_zoh_equivalent():
    """Laurent-coefficient gain matching: c/s^2 -> c T^2 (z + 1)/(2 (z - 1)^2), which
    python-control 0.10.2's DC-gain matching cannot give (NaN)."""
    c, T = 3.0, 0.02
    ss = StateSpace([[0.0, 1.0], [0.0, 0.0]], [[0.0], [c]], [[1.0, 0.0]], [[0.0]])
    d = matched(ss, dt=T)
    np.testing.assert_array_equal(d.poles, [1.0, 1.0])
    np.testing.assert_allclose(d.zeros, [-1.0])
    assert d.gain == pytest.approx(c * T * T / 2, rel=1e-12)
    dz = zoh(ss, dt=T)
    np.testing.assert_allclose(dz.zeros, [-1.0], atol=1e-12)
    assert dz.gain == pytest.approx(c * T * T / 2, rel=1e-12)


def test_matched_paper_model_low_frequency_and_mapping(modal, paper_gd):
    """Poles and zeros map by exp(sT); ((z-1)/T)^2 G_d -> L/J at z = 1."""
    gd = paper_gd
    zc = modal.zeros(n_modes=4, form="paper")
    assert _pair(gd.zeros, np.exp(zc * TS)) < 1e-13
    assert gd.integrators == 2
    others = gd.poles[gd.poles != 1.0]
    laurent = gd.gain * np.prod(1 - gd.zeros) / np.prod(1 - others) / TS**2
    assert laurent.real == pytest.approx(modal.link.length / modal.J_theta, rel=1e-10)
    # close to G~ at low frequency (matched ignores the hold: no exact equality)
    for w, tol in ((0.5, 5e-5), (2.0, 1e-3)):
        assert gd.frequency_response(np.array([w]))[0] == pytest.approx(
            modal.transfer(np.array([1j * w]), n_modes=4, form="paper")[0], rel=tol)


def test_zoh_agrees_with_python_control(modal):
    ss = modal.state_space(n_modes=4, form="paper")
    d = zoh(ss, dt=TS)
    ref = control.c2d(control.ss(ss.A, ss.B, ss.C, ss.D), TS, "zoh")
    z = np.exp(1j * np.array([0.3, 3.0, 30.0, 300.0]) * TS)
    np.testing.assert_allclose(d.evaluate(z), ref(z), rtol=1e-9)
    np.testing.assert_allclose(d.realization().evaluate(z), ref(z), rtol=1e-12)


def test_realization_reproduces_the_model_and_its_zeros(paper_gd):
    r = paper_gd.realization()
    z = np.exp(1j * np.array([0.1, 1.0, 10.0, 100.0, 600.0]) * TS)
    np.testing.assert_allclose(r.evaluate(z), paper_gd.evaluate(z), rtol=1e-9)
    assert _pair(invariant_zeros(r), paper_gd.zeros) < 1e-9


def test_infinite_zero_options():
    ss = StateSpace(np.diag([-1.0, -2.0, -3.0]), np.ones((3, 1)), [[1.0, -2.0, 1.0]], [[0.0]])
    # G = 1/(s+1) - 2/(s+2) + 1/(s+3): numerator constant -> relative degree 3
    assert invariant_zeros(ss).size == 0
    counts = {k: matched(ss, dt=0.1, infinite_zeros=k).zeros.size
              for k in ("minus_one", "all", "none")}
    assert counts == {"minus_one": 2, "all": 3, "none": 0}


def test_zpk_realization_continuous():
    r = zpk_realization(zeros=[1.0, -2.0], poles=[-1.0, -3.0, -4.0], gain=2.5, dt=None)
    s = np.array([0.3j, 2.0 + 1j])
    expect = 2.5 * (s - 1) * (s + 2) / ((s + 1) * (s + 3) * (s + 4))
    np.testing.assert_allclose(r.evaluate(s), expect, rtol=1e-13)
    assert _pair(invariant_zeros(r), [1.0, -2.0]) < 1e-12
