"""Modal model of the rotating Timoshenko link against independent references:
the transfer-matrix core (frequencies, FRF, mode shapes), mpmath roots of (20),
Green's identity for (12)/(13), the closed-form static compliance."""

import math

import mpmath as mp
import numpy as np
import pytest

from flexdyn.analysis import natural_frequencies
from flexdyn.analysis.frf import frequency_response
from flexdyn.analysis.modes import mode_shapes
from flexdyn.feedforward.convergence import frf_convergence
from flexdyn.feedforward.timoshenko_modal import (frequency_equation, huang_parameters,
                                                  modal_frequencies, link_modes, mode_shape,
                                                  paper_offset, shape_function,
                                                  static_flexibility)
from flexdyn.feedforward.zeros import invariant_zeros
from flexdyn.feedforward import statespace as SS


def test_frequencies_agree_with_transfer_matrix_in_both_regimes(link, stubby):
    # printed reading: all of the first 12 modes below the cutoff (eq. 20)
    w = modal_frequencies(link=link, count=12)
    ref = natural_frequencies(link.chain(), count=12).omega
    np.testing.assert_allclose(w, ref, rtol=1e-9, atol=0)
    # stubby link: most modes above the cutoff sqrt(kGA/rhoI) (eq. 21)
    m = link_modes(link=stubby, n_modes=20)
    assert (m.regime == 2).sum() >= 10 and (m.regime == 1).sum() >= 1
    ref = natural_frequencies(stubby.chain(), count=20).omega
    np.testing.assert_allclose(m.omega, ref, rtol=1e-9, atol=0)


def test_roots_of_frequency_equation_against_mpmath(link):
    """The roots are those of the 40-digit frequency function (20) to ~1 ulp."""
    mp.mp.dps = 40
    L = mp.mpf(link.length)
    rA, EI = mp.mpf(link.mass_per_length), mp.mpf(link.EI)
    r2, s2 = mp.mpf(link.huang_r2), mp.mpf(link.huang_s2)

    def F(w):
        b = L * L * mp.sqrt(rA / EI) * w
        q = mp.sqrt((r2 - s2) ** 2 + 4 / b**2)
        a, be = mp.sqrt((q - (r2 + s2)) / 2), mp.sqrt((q + (r2 + s2)) / 2)
        return (be**2 - s2) * mp.sin(b * be) - a * (a**2 + s2) / be * mp.tanh(b * a) * mp.cos(b * be)

    w = modal_frequencies(link=link, count=3)
    for wi in w:
        root = mp.findroot(F, mp.mpf(float(wi)))
        assert abs(float((mp.mpf(float(wi)) - root) / root)) < 1e-14


def test_frequency_function_continuous_across_the_regime_switch(stubby):
    wc = stubby.cutoff_omega
    hp = huang_parameters(link=stubby, omega=np.array([wc * (1 - 1e-9), wc * (1 + 1e-9)]))
    assert list(hp.regime) == [1, 2]
    f = frequency_equation(link=stubby, omega=np.array([wc * (1 - 1e-9), wc * (1 + 1e-9)]))
    assert abs(f[0] - f[1]) < 1e-6 * max(1.0, abs(f[0]))


def test_mode_shapes_agree_with_transfer_matrix(link, stubby):
    for lk, modes in ((link, (1, 2, 4)), (stubby, (3, 12))):
        m = link_modes(link=lk, n_modes=max(modes))
        ref = mode_shapes(lk.chain(), modes=list(modes), points=41, normalize="max")
        for mode, r in zip(modes, ref):
            W, P = m.shapes(r.x, mode=mode)
            k = r.w[np.argmax(np.abs(r.w))] / W[np.argmax(np.abs(r.w))]
            scale = np.max(np.abs(r.w))
            np.testing.assert_allclose(k * W, r.w, atol=1e-8 * scale)
            np.testing.assert_allclose(k * P, r.psi, atol=1e-8 * np.max(np.abs(r.psi)))


def test_mass_normalization_and_boundary_conditions(link):
    m = link_modes(link=link, n_modes=3)
    x, wq = np.polynomial.legendre.leggauss(80)
    z, wq = 0.5 * (x + 1) * link.length, 0.5 * wq * link.length
    for n in (1, 2, 3):
        W, P = m.shapes(z, mode=n)
        mass = wq @ (link.mass_per_length * W**2 + link.rotary_inertia_per_length * P**2)
        assert abs(mass - 1.0) < 1e-12
        Wb, Pb, dW, dP = mode_shape(link=link, omega=float(m.omega[n - 1]),
                                    z=np.array([0.0, link.length]))
        sc = max(np.max(np.abs(Wb)), link.length * np.max(np.abs(Pb)))
        assert abs(Wb[0]) < 1e-13 * sc                      # w(0) = 0
        assert abs(dP[0]) * link.length < 1e-10 * np.max(np.abs(Pb))   # M(0) = 0
        assert abs(dP[1]) * link.length < 1e-10 * np.max(np.abs(Pb))   # M(L) = 0
        assert abs(dW[1] - Pb[1]) < 1e-10 * np.max(np.abs(Pb))         # Q(L) = 0


def test_green_identity_for_the_coefficients(link, stubby):
    """G*_2n = -omega_n^2 G_2n + Psi_n(0)/m_n (derived by integrating (13) by parts)."""
    for lk in (link, stubby):
        m = link_modes(link=lk, n_modes=12)
        np.testing.assert_array_less(np.abs(m.green_residual), 1e-9)


def test_shape_function_satisfies_its_boundary_conditions(link):
    """Eq. (9) for the boundary operators (18): w(0) = 0, M(0) = 1, Q(L) = 0, M(L) = 0."""
    g, dg, _ = shape_function(link=link, z=np.array([0.0, link.length]))
    assert -link.EI * dg[0] == pytest.approx(1.0, rel=1e-15)
    assert abs(dg[1]) < 1e-15 and abs(g[1]) < 1e-15


def test_static_flexibility_against_transfer_matrix(link, stubby):
    """lim_{s->0} G(s) - L/(J s^2) from the exact FRF at small real s: G is even in s,
    so two Richardson steps in s^2 leave an O(s^6) error; the limit is the closed form to
    the FRF's rounding, amplified by L/(J s^2 G_flex) ~ 1e3 (tolerance 5e-7)."""
    for lk in (link, stubby):
        w1 = natural_frequencies(lk.chain(), count=1).omega[0]
        s = np.array([0.04, 0.02, 0.01]) * w1
        G = frequency_response(lk.chain(), input="0:M", output="right:w", s=s).response.real
        f = G - lk.length / (lk.J_theta * s**2)
        r1 = (4 * f[1:] - f[:-1]) / 3
        limit = (16 * r1[1] - r1[0]) / 15
        assert limit == pytest.approx(static_flexibility(link=lk), rel=1e-8)


def test_truncated_models_against_transfer_matrix_frf(modal, link):
    """At 8 modes, below the 5th resonance, the static correction is within 2e-4 of the
    exact FRF, the plain truncation within 3e-3 (relative to |G_flex(0)|)."""
    w = np.array([0.3, 3.0, 15.0, 35.0, 60.0, 100.0])
    exact = frequency_response(link.chain(), input="0:M", output="right:w", omega=w).response
    scale = abs(static_flexibility(link=link))
    for form, tol in (("static", 2e-4), ("modal", 3e-3), ("paper", 3e-3)):
        err = np.abs(modal.transfer(1j * w, n_modes=8, form=form) - exact) / scale
        assert err.max() < tol, form


def test_convergence_table_and_the_offset_of_the_printed_series(link):
    t = frf_convergence(link=link, n_modes=(4, 8, 16, 32))
    e = t.errors
    for col in ("modal", "static", "paper_minus_offset"):
        assert np.all(np.diff(e[col]) < 0), col
    # observed orders: plain truncation ~ N^-3, static correction ~ N^-7 (EB-like tails)
    slope_modal = np.polyfit(np.log(t.n_modes[1:]), np.log(e["modal"][1:]), 1)[0]
    slope_static = np.polyfit(np.log(t.n_modes[:3]), np.log(e["static"][:3]), 1)[0]
    assert -3.5 < slope_modal < -2.5
    assert slope_static < -5.5
    # (25) as printed stalls at G0 L = rhoI L^3/(6 EI J); without it, it converges
    assert abs(e["paper"][-1] - t.offset) < 0.35 * t.offset
    assert e["paper_minus_offset"][-1] < 0.3 * t.offset
    assert t.offset == pytest.approx(paper_offset(link=link) / abs(static_flexibility(link=link)))


def test_state_space_and_structured_zeros(modal):
    for form in ("paper", "modal", "static"):
        ss = modal.modal_model(n_modes=4, form=form).statespace()
        s = 1j * np.array([0.7, 5.0, 30.0, 90.0]) + 0.1
        np.testing.assert_allclose(SS.evaluate(ss, s), modal.transfer(s, n_modes=4, form=form),
                                   rtol=1e-11)
        zs = modal.zeros(n_modes=4, form=form)
        zg = invariant_zeros(ss)
        assert zs.size == zg.size
        # match each structured zero to the nearest pencil zero
        d = np.abs(zs[:, None] - zg[None, :]).min(axis=1)
        assert np.all(d < 1e-8 * np.maximum(1.0, np.abs(zs)))
        assert np.all(np.abs(SS.evaluate(ss, zs[np.abs(zs) < 200] + 0j))
                      < 1e-8 * np.abs(SS.evaluate(ss, np.array([1j]))[0]))
    # the printed (25) is biproper, the modal truncation has relative degree 2
    assert modal.zeros(n_modes=4, form="paper").size == 10
    assert modal.zeros(n_modes=4, form="modal").size == 8


def test_printed_model_has_an_imaginary_zero_pair(modal):
    """The feedthrough -sum G_2n W_n(L) > 0 of (25) creates zeros on the imaginary axis
    (they map onto the unit circle); the static correction has real ones instead."""
    z = modal.zeros(n_modes=4, form="paper")
    assert np.sum(z.real == 0) == 2 and modal.feedthrough(n_modes=4, form="paper") > 0
    zs = modal.zeros(n_modes=4, form="static")
    assert np.all(zs.real != 0)
    assert modal.feedthrough(n_modes=4, form="static") < 0


def test_rigid_inertia_matches_quadrature_of_eq16(link):
    x, w = np.polynomial.legendre.leggauss(10)
    z, w = 0.5 * (x + 1) * link.length, 0.5 * w * link.length
    J = w @ (link.rotary_inertia_per_length + link.mass_per_length * z**2)
    assert link.J_theta == pytest.approx(J, rel=1e-14)
    assert math.isclose(link.J_theta, 0.78 / 3 + 6.5e-6, rel_tol=1e-12)


def test_forcing_coefficients_of_a_mode_are_its_eigenvalue(link):
    """With g_i = phi_m (second derivatives from the field equations (5)), (12) and (13)
    give G = delta_mn and G* = -omega_n^2 delta_mn: orthogonality and L phi = -w^2 phi."""
    from flexdyn.feedforward.timoshenko_modal import _quadrature, forcing_coefficients

    m = link_modes(link=link, n_modes=3)
    rA, rI, EI, kGA = (link.mass_per_length, link.rotary_inertia_per_length, link.EI,
                       link.kGA)
    z, wq = _quadrature(link, float(m.omega[-1]))

    def mode(k):
        w = float(m.omega[k])
        W, P, dW, dP = mode_shape(link=link, omega=w, z=z)
        ddW = dP - rA * w**2 / kGA * W
        ddP = -(kGA * (dW - P) + rI * w**2 * P) / EI
        return W, P, dW, dP, ddW, ddP

    for n in range(3):
        Wn, Pn = mode(n)[:2]
        for k in range(3):
            W, P, dW, dP, ddW, ddP = mode(k)
            G, Gs = forcing_coefficients(link=link, W=Wn, Psi=Pn, weights=wq, g_w=(W, dW, ddW),
                                         g_psi=(P, dP, ddP))
            ratio = (W @ (wq * Wn) + link.r0_squared * P @ (wq * Pn)) / \
                (Wn @ (wq * Wn) + link.r0_squared * Pn @ (wq * Pn))
            expect = 1.0 if k == n else 0.0
            assert abs(ratio - expect) < 1e-10 * max(1.0, abs(ratio))
            assert G == pytest.approx(ratio, abs=1e-12)
            assert abs(Gs + m.omega[k] ** 2 * G) < 1e-9 * m.omega.max() ** 2
