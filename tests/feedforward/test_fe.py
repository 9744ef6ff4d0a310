"""The FE virtual prototype against the transfer-matrix core, and G~ against the FE
prototype in the time domain (the paper's Fig. 2 claim)."""

import numpy as np
import pytest

from flexdyn.analysis import natural_frequencies
from flexdyn.analysis.frf import frequency_response
from flexdyn.feedforward.fe_model import ModalPlant, timoshenko_fe
from flexdyn.feedforward.validation import compare_frequencies, compare_with_fe


def test_fe_frequencies_converge_to_transfer_matrix_at_fourth_order(link, fe):
    ref = natural_frequencies(link.chain(), count=4).omega
    e100 = np.abs(fe.frequencies(4) - ref) / ref
    assert e100.max() < 1e-6
    e50 = np.abs(timoshenko_fe(link=link, n_elements=50).frequencies(4) - ref) / ref
    ratio = e50[1:] / e100[1:]
    assert np.all((ratio > 12) & (ratio < 20))      # h^4: 16


def test_fe_rigid_mode_and_frf(link, fe):
    plant = fe.plant()
    # rigid mode: modal mass J_theta, tip gain L (w = z theta)
    assert plant.omega[0] == 0.0
    assert plant.b[0] * plant.c[0, 0] == pytest.approx(link.length / link.J_theta, rel=1e-12)
    assert plant.b[0] * plant.c[1, 0] == pytest.approx(1.0 / link.J_theta, rel=1e-12)  # hub
    w = np.array([0.5, 3.0, 15.0, 40.0])
    exact = frequency_response(link.chain(), input="0:M", output="right:w", omega=w).response
    np.testing.assert_allclose(fe.transfer(1j * w), exact, rtol=2e-5)


def test_closed_form_zoh_of_modes_matches_expm():
    import scipy.linalg as sla

    p = ModalPlant(omega=np.array([0.0, 3.0, 50.0]), zeta=np.array([0.0, 0.02, 0.0]),
                   b=np.array([1.0, 2.0, 3.0]), c=np.ones(3))
    d = p.discretize(dt=0.01)
    for i in range(3):
        A = np.array([[0, 1, 0], [-p.omega[i] ** 2, -2 * p.zeta[i] * p.omega[i], 1], [0, 0, 0.0]])
        E = sla.expm(A * 0.01)
        np.testing.assert_allclose(d.Phi[i], E[:2, :2], atol=1e-14)
        np.testing.assert_allclose(d.Gamma[i], E[:2, 2] * p.b[i], atol=1e-14)


def test_modal_model_matches_fe_time_response(modal, fe):
    """Paper Fig. 2: G~ (N_m = 4) and the linear FE model give practically identical tip
    responses to a torque pulse: relative RMS difference below 1 % (measured 0.30 %), also
    for the elastic part alone (0.32 %); the static correction does better (0.18 %). The
    step (3.8 ms: 20 samples per period of mode 4) and the pulse (half a period of mode 1,
    so every kept mode is excited) come from the link's frequencies; with the paper's
    1 ms, 1 s pulse and 3 s the differences were 0.12 % / 0.18 %."""
    c = compare_with_fe(modal=modal, fe=fe, n_modes=4, form="paper")
    assert c.rel_rms_total < 0.01 and c.rel_rms_elastic < 0.01
    assert c.rel_rms_total > 1e-5                      # not trivially identical
    w = modal.omega
    assert c.dt == pytest.approx(2 * np.pi / (20 * w[3])) and c.width == pytest.approx(np.pi / w[0])
    s = compare_with_fe(modal=modal, fe=fe, n_modes=4, form="static")
    assert s.rel_rms_elastic < 0.7 * c.rel_rms_elastic


def test_fe_prototype_of_a_slender_strip_has_its_rigid_mode():
    """L/h = 300 (repro feedforward_slender_strip.yaml): the eigenvalue-ratio test used to
    refuse it; the rigid mode comes from the boundary conditions now."""
    from flexdyn.feedforward.link import RotatingLink

    strip = RotatingLink.from_section(length=0.6, E=70e9, G=26e9, density=2700, width=0.03,
                                      height=0.002)
    fe = timoshenko_fe(link=strip, n_elements=100)
    ref = natural_frequencies(strip.chain(), count=4).omega
    assert fe.omega[0] == 0.0
    np.testing.assert_allclose(fe.frequencies(4), ref, rtol=1e-5)
    M_orth = fe.modes[:, 0] @ fe.M @ fe.modes[:, 1:]
    assert np.max(np.abs(M_orth)) < 1e-10


def test_frequency_comparison_table(modal, fe):
    fc = compare_frequencies(modal=modal, fe=fe)
    assert fc.modal_vs_tmm.max() < 1e-9
    assert fc.fe_vs_tmm.max() < 1e-4
    assert "regime" in fc.table()
