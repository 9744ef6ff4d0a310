"""Modal analysis against closed forms and the values of gans-cases.md.

References: /work/shared/reference/gans-cases.md, sections "Ten-storey building",
"Four-DOF chain", "Quarter car"; Gans (2015) Tables 4.2, 4.3 and 5.1.
"""

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.errors import InputError, ModelError
from flexdyn.lumped import (MCKSystem, caughey_residual, impulse_matrix, modal_analysis,
                            modal_truncation)


def building(eta=0.0):
    s = MCKSystem.from_chain(masses=[1.0] * 10, springs=[1.0] * 10, name="building")
    return s.with_damping(2 * eta * s.K) if eta else s


def test_building_frequencies_closed_form_and_gans_cases():
    r = modal_analysis(building())
    k = np.arange(1, 11)
    # closed form of the fixed-free uniform chain: omega_k = 2 sin((2k-1) pi / 42)
    assert_allclose(r.omega, 2 * np.sin((2 * k - 1) * np.pi / 42), rtol=1e-13)
    # gans-cases.md "Ten-storey building": 0.14946 ... 1.97766 (printed to 5-6 digits)
    printed = [0.14946, 0.44504, 0.73068, 1.0000, 1.24698, 1.4661, 1.65248, 1.80194,
               1.91115, 1.97766]
    assert_allclose(r.omega, printed, rtol=3e-5)


def test_modes_are_mass_normalized_and_diagonalize_k():
    rng = np.random.default_rng(4)
    X = rng.normal(size=(6, 6))
    M = X @ X.T + 6 * np.eye(6)
    Y = rng.normal(size=(6, 6))
    K = Y @ Y.T
    r = modal_analysis(MCKSystem(M=M, K=K))
    V = r.modes
    assert_allclose(V.T @ M @ V, np.eye(6), atol=1e-12)
    assert_allclose(V.T @ K @ V, np.diag(r.omega_squared), atol=1e-10 * np.abs(K).max())
    q = rng.normal(size=6)
    assert_allclose(r.from_modal(r.to_modal(q)), q, rtol=1e-12)
    assert np.all(np.diff(r.omega) >= 0)


def test_table_4_2_peak_modal_amplitudes():
    """Table 4.2 (gans-cases.md: 63.36, 20.34, ..., 0.1070 ✓), eta = 0.01.

    The book's modal coordinates use eigenvectors scaled to a unit first component (its
    alpha_i = (V^-1 e1)_i = 4.231e-3, 35.858e-3, ... in Ex. 4.2b). Peak of a modal
    amplitude over forcing frequency: |alpha_i| / (omega_i^2 2 zeta_i sqrt(1 - zeta_i^2)).
    """
    r = modal_analysis(building(eta=0.01))
    assert r.proportional
    assert_allclose(r.zeta, 0.01 * r.omega, rtol=1e-12)  # zeta_i = eta omega_i (Eq. 4.20)
    V1 = r.modes / r.modes[0]
    alpha = np.linalg.solve(V1, np.eye(10)[:, 0])
    assert_allclose(np.abs(alpha[:3]) * 1e3, [4.231, 35.858, 88.121], rtol=2e-4)
    z = r.zeta
    peaks = np.abs(alpha) / (r.omega**2 * 2 * z * np.sqrt(1 - z**2))
    table = [63.36, 20.34, 11.29, 7.143, 4.669, 3.005, 1.829, 0.9950, 0.4330, 0.1070]
    # printed to 4 significant figures: half a unit in the 4th figure is <= 5e-4 relative
    # (the first entry is printed 63.36 where 63.3656 rounds to 63.37: rel. 9e-5)
    assert_allclose(peaks, table, rtol=5e-4)


def test_table_4_3_floor_amplitudes_at_first_frequency():
    """Table 4.3: floor amplitudes for ground forcing k*y_G*e1 at omega_1 (63.37 ... 424.0)."""
    from flexdyn.lumped import harmonic_response

    s = building(eta=0.01)
    s = MCKSystem(M=s.M, K=s.K, C=s.C, B=np.eye(10)[:, :1])
    w1 = modal_analysis(s).omega[0]
    Q = harmonic_response(s, omega=[w1], force=[1.0])[0]
    table = [63.37, 125.3, 184.5, 239.5, 289.2, 332.4, 368.2, 395.8, 414.5, 424.0]
    assert_allclose(np.abs(Q), table, rtol=5e-4)


def test_four_dof_chain_and_accelerometer_table_5_1():
    """gans-cases.md "Four-DOF chain": 0.347296, 1, 1.53209, 1.87939 with K0(4,4) = 1 (printed 2);
    with the accelerometer (mu = 0.02, kappa = 50) Table 5.1 frequencies and damping ratios."""
    four = MCKSystem.from_chain(masses=[1] * 4, springs=[1] * 4)
    assert four.K[3, 3] == 1.0
    k = np.arange(1, 5)
    r4 = modal_analysis(four)
    assert_allclose(r4.omega, 2 * np.sin((2 * k - 1) * np.pi / 18), rtol=1e-13)
    assert_allclose(r4.omega, [0.347296, 1.0, 1.53209, 1.87939], rtol=3e-6)
    table_w = [0.345807, 0.996704, 1.52933, 1.87844, 50.4977]
    table_z = {0.1: [0.0345807, 0.0996701, 0.152933, 0.187843, 38.89e-6],
               0.02: [0.00691614, 0.019934, 0.0305865, 0.0375687, 7.78e-6]}
    for eta, zt in table_z.items():
        c = 2 * eta
        s = MCKSystem.from_chain(masses=[1, 1, 1, 1, 0.02], springs=[1, 1, 1, 1, 50],
                                 dampers=[c, c, c, c, 0])
        r = modal_analysis(s)
        assert not r.proportional
        assert_allclose(r.omega, table_w, rtol=3e-6)
        assert_allclose(r.zeta[:4], zt[:4], rtol=2e-5)
        assert_allclose(r.zeta[4], zt[4], rtol=2e-3)


def test_quarter_car_eigenvalues():
    """gans-cases.md "Quarter car": -39.3025 ± 70.4975j, -2.54942 ± 6.94121j ✓."""
    s = MCKSystem.from_chain(masses=[0.194, 2.479], springs=[1198, 143], dampers=[0, 15.06])
    r = modal_analysis(s)
    assert_allclose(np.sort_complex(r.eigenvalues),
                    np.sort_complex([-39.3025 + 70.4975j, -39.3025 - 70.4975j,
                                     -2.54942 + 6.94121j, -2.54942 - 6.94121j]), rtol=2e-6)
    # independent: eigenvalues of the first-order matrix
    A, _ = s.first_order()
    assert_allclose(np.sort_complex(r.eigenvalues), np.sort_complex(np.linalg.eigvals(A)),
                    rtol=1e-12)


def test_rayleigh_damping_detected_with_closed_form_zeta():
    s = MCKSystem.from_chain(masses=[2, 1, 3], springs=[4, 2, 1])
    a, b = 0.05, 0.02
    r = modal_analysis(s.with_damping(a * s.M + b * s.K))
    assert r.proportional
    assert_allclose(r.zeta, a / (2 * r.omega) + b * r.omega / 2, rtol=1e-12)
    A, _ = s.with_damping(a * s.M + b * s.K).first_order()
    assert_allclose(np.sort_complex(r.eigenvalues), np.sort_complex(np.linalg.eigvals(A)),
                    rtol=1e-10)


def test_nonproportional_detected():
    s = MCKSystem.from_chain(masses=[1, 1], springs=[1, 1], dampers=[0.3, 0.0])
    assert caughey_residual(s) > 1e-3
    assert not modal_analysis(s).proportional


def test_rigid_body_mode_free_free():
    s = MCKSystem.from_chain(masses=[1, 3], springs=[2], ends="free-free")
    r = modal_analysis(s)
    assert r.rigid.tolist() == [True, False]
    assert r.omega[0] == 0.0
    # rigid mode uniform with unit modal mass: 1/sqrt(total mass)
    assert_allclose(r.modes[:, 0], [0.5, 0.5], rtol=1e-12)
    # two-mass closed form omega^2 = k (m1 + m2) / (m1 m2)
    assert_allclose(r.omega[1], np.sqrt(2 * 4 / 3), rtol=1e-13)
    assert r.to_dict()["omega"][0] == 0.0


def test_impulse_matrix_one_dof_closed_form():
    m, k, c = 2.0, 8.0, 0.8
    s = MCKSystem(M=[[m]], K=[[k]], C=[[c]])
    t = np.linspace(0, 10, 201)
    wn = np.sqrt(k / m)
    z = c / (2 * np.sqrt(k * m))
    wd = wn * np.sqrt(1 - z**2)
    ref = np.exp(-z * wn * t) * np.sin(wd * t) / (m * wd)  # Gans Eq. 2.24a / m
    assert_allclose(impulse_matrix(s, t=t)[:, 0, 0], ref, rtol=1e-10, atol=1e-14)


def test_impulse_matrix_modal_sum_equals_transition_matrix_and_python_control():
    import control

    s = MCKSystem.from_chain(masses=[1, 1, 1, 1, 0.02], springs=[1, 1, 1, 1, 50],
                             dampers=[0.2, 0.2, 0.2, 0.2, 0])
    t = np.linspace(0, 20, 401)
    h = impulse_matrix(s, t=t)  # non-proportional: expm path
    from flexdyn.lumped import to_statespace

    sys = to_statespace(s)
    resp = control.impulse_response(sys[:, 0], T=t)
    assert_allclose(h[:, :, 0], np.squeeze(resp.outputs).T, atol=1e-9)
    # proportional system: modal closed form vs the transition-matrix path
    p = MCKSystem.from_chain(masses=[1, 2, 1], springs=[3, 1, 2])
    p = p.with_damping(0.01 * p.K + 0.02 * p.M)
    r = modal_analysis(p)
    h_modal = impulse_matrix(p, t=t, modal=r)
    h_expm = impulse_matrix(p, t=t, modal=dataclasses.replace(r, proportional=False))
    assert_allclose(h_modal, h_expm, atol=1e-11)


def test_modal_truncation_keeps_exact_modal_sum():
    from flexdyn.lumped import receptance

    s = building(eta=0.01)
    r = modal_analysis(s)
    w = np.linspace(0.05, 0.6, 7)
    full = modal_truncation(s, modes=10)
    Hf = receptance(full.system, omega=w)
    assert_allclose(full.basis @ Hf @ full.basis.T, receptance(s, omega=w), rtol=1e-9, atol=1e-12)
    tr = modal_truncation(s, modes=3)
    Ht = tr.basis @ receptance(tr.system, omega=w) @ tr.basis.T
    # closed-form three-term modal sum
    ref = sum(np.einsum("i,j->ij", r.modes[:, i], r.modes[:, i])[None]
              / (r.omega[i] ** 2 - w[:, None, None] ** 2
                 + 2j * r.zeta[i] * r.omega[i] * w[:, None, None]) for i in range(3))
    assert_allclose(Ht, ref, rtol=1e-10)
    with pytest.raises(InputError):
        modal_truncation(s, modes=11)


def test_bad_matrices_rejected():
    with pytest.raises(ModelError, match="square"):
        MCKSystem(M=[[1, 0]], K=[[1]])
    with pytest.raises(ModelError, match="positive definite"):
        MCKSystem(M=[[1, 0], [0, 0]], K=np.eye(2))
    with pytest.raises(ModelError, match="symmetric"):
        MCKSystem(M=np.eye(2), K=[[1, 2], [0, 1]])
    with pytest.raises(ModelError, match="NaN"):
        MCKSystem(M=[[np.nan]], K=[[1]])
    with pytest.raises(ModelError, match="needs 3 values"):
        MCKSystem.from_chain(masses=[1, 1], springs=[1, 1], ends="fixed-fixed")
