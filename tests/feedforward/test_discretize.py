"""Matched pole-zero (own) and ZOH against python-control and closed forms."""

import control
import numpy as np
import pytest

from flexdyn.feedforward.discretize import matched, zoh, zpk_realization
from flexdyn.feedforward import statespace as SS
from flexdyn.feedforward.zeros import invariant_zeros

TS = 0.005


def _pair(a, b):
    """Max distance between two root sets matched by nearest neighbours."""
    a, b = np.asarray(a, complex), np.asarray(b, complex)
    assert a.size == b.size
    return max(np.abs(a[:, None] - b[None, :]).min(axis=1).max(),
               np.abs(b[:, None] - a[None, :]).min(axis=1).max()) if a.size else 0.0


# python-control's ss2tf leaves a rounding-level leading numerator coefficient (trimmed
# below only if exactly zero), on which scipy warns; the comparison is unaffected
@pytest.mark.filterwarnings("ignore::scipy.signal.BadCoefficients")
def test_matched_agrees_with_python_control_without_integrators():
    A = np.array([[0.0, 1.0, 0.0], [-4.0, -0.4, 1.0], [0.0, 0.0, -2.0]])
    B = np.array([[0.0], [0.0], [1.0]])
    C = np.array([[1.0, 0.3, 0.0]])
    ss = SS.ss(A, B, C, [[0.0]])
    # python-control maps no zero at infinity (our "none"); the default adds r - 1 at -1
    d = matched(ss, dt=0.1, infinite_zeros="none")
    ref = control.c2d(control.ss2tf(control.ss(A, B, C, 0.0)), 0.1, "matched")
    num = np.trim_zeros(np.asarray(ref.num[0][0], float), "f")
    den = np.asarray(ref.den[0][0], float)
    np.testing.assert_allclose(d.numerator()[::-1], num, rtol=1e-9)
    np.testing.assert_allclose(d.denominator()[::-1], den, rtol=1e-9)


@pytest.mark.parametrize("zeros,poles", [
    ([], [-1.0]),                                   # 1/(s+1): relative degree 1
    ([-2.0], [-1.0, -3.0]),                         # relative degree 1 with a zero
    ([], [-1.0, -2.0, -3.0]),                       # relative degree 3
    ([-0.5], [-1.0, -2.0 + 3.0j, -2.0 - 3.0j]),     # relative degree 2, complex poles
])
def test_matched_gain_sign_for_any_relative_degree(zeros, poles):
    """Odd pole-zero differences: a sign slip in the gain (prod(p - 1) for prod(1 - p))
    would give 1/(s+1) the DC gain -1. Checked against python-control's matched c2d
    (no zero at infinity mapped) and against G(0) for every mapping of the zeros at
    infinity."""
    k = 2.5
    sys_tf = control.zpk(zeros, poles, k)
    sys = control.ss(sys_tf)
    ss = SS.ss(sys.A, sys.B, sys.C, sys.D)
    dc = float(np.real(k * np.prod(-np.asarray(zeros, complex)) / np.prod(-np.asarray(poles))))
    for mode in ("minus_one", "all", "none"):
        d = matched(ss, dt=0.1, infinite_zeros=mode)
        assert complex(d.evaluate(np.array([1.0 + 0j]))[0]).real == pytest.approx(dc, rel=1e-12)
    ref = control.c2d(sys_tf, 0.1, "matched")
    d = matched(ss, dt=0.1, infinite_zeros="none")
    z = np.exp(1j * np.array([0.3, 1.1, 2.5]))
    np.testing.assert_allclose(d.evaluate(z), np.array([complex(ref(x)) for x in z]),
                               rtol=1e-10)


def test_matched_double_integrator_is_its_zoh_equivalent():
    """Laurent-coefficient gain matching: c/s^2 -> c T^2 (z + 1)/(2 (z - 1)^2), which
    python-control 0.10.2's DC-gain matching cannot give (NaN)."""
    c, T = 3.0, 0.02
    ss = SS.ss([[0.0, 1.0], [0.0, 0.0]], [[0.0], [c]], [[1.0, 0.0]], [[0.0]])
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
    ss = modal.modal_model(n_modes=4, form="paper").statespace()
    d = zoh(ss, dt=TS)
    ref = control.c2d(control.ss(ss.A, ss.B, ss.C, ss.D), TS, "zoh")
    z = np.exp(1j * np.array([0.3, 3.0, 30.0, 300.0]) * TS)
    np.testing.assert_allclose(d.evaluate(z), ref(z), rtol=1e-9)
    np.testing.assert_allclose(SS.evaluate(d.realization(), z), ref(z), rtol=1e-12)


def test_realization_reproduces_the_model_and_its_zeros(paper_gd):
    r = paper_gd.realization()
    z = np.exp(1j * np.array([0.1, 1.0, 10.0, 100.0, 600.0]) * TS)
    np.testing.assert_allclose(SS.evaluate(r, z), paper_gd.evaluate(z), rtol=1e-9)
    assert _pair(invariant_zeros(r), paper_gd.zeros) < 1e-9


def test_infinite_zero_options():
    ss = SS.ss(np.diag([-1.0, -2.0, -3.0]), np.ones((3, 1)), [[1.0, -2.0, 1.0]], [[0.0]])
    # G = 1/(s+1) - 2/(s+2) + 1/(s+3): numerator constant -> relative degree 3
    assert invariant_zeros(ss).size == 0
    counts = {k: matched(ss, dt=0.1, infinite_zeros=k).zeros.size
              for k in ("minus_one", "all", "none")}
    assert counts == {"minus_one": 2, "all": 3, "none": 0}


def test_zpk_realization_continuous():
    r = zpk_realization(zeros=[1.0, -2.0], poles=[-1.0, -3.0, -4.0], gain=2.5, dt=None)
    s = np.array([0.3j, 2.0 + 1j])
    expect = 2.5 * (s - 1) * (s + 2) / ((s + 1) * (s + 3) * (s + 4))
    np.testing.assert_allclose(SS.evaluate(r, s), expect, rtol=1e-13)
    assert _pair(invariant_zeros(r), [1.0, -2.0]) < 1e-12
