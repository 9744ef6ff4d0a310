"""Models against the thesis' values (as corrected in wojdakowski-cases.md)."""

import numpy as np

from flexdyn.cases.wojdakowski import three_dof_chain, three_dof_modes, two_dof_free
from flexdyn.slew import mck_dynamics, modal_transformation
from flexdyn.slew.gimbal import DGM_CBAR, DGM_MBAR, DGM_V


def test_three_dof_modal_values():
    from flexdyn.cases.wojdakowski import THREE_DOF

    mm, V = three_dof_modes()
    M, C, K = THREE_DOF
    Mbar, Kbar = V.T @ M @ V, V.T @ K @ V
    np.testing.assert_allclose(mm.omega, [0.4450, 1.2470, 1.8019], atol=5e-5)
    np.testing.assert_allclose(np.diag(Mbar), [9.2959, 1.8412, 2.8629], atol=5e-5)
    np.testing.assert_allclose(V[1], [1.8019, 0.4450, -1.2470], atol=5e-5)
    np.testing.assert_allclose(mm.zeta, mm.omega / 2, rtol=1e-12)  # corrected: zeta = omega/2
    assert mm.proportional
    # mode-3 modal equation coefficient 3.2470 (corrected, printed 1.5550)
    assert abs(Kbar[2, 2] / Mbar[2, 2] - 3.2470) < 5e-5


def test_three_dof_poles_corrected():
    M, C, K = three_dof_chain()
    dyn = mck_dynamics(M=M, C=C, K=K, B=np.eye(3))
    poles = np.sort_complex(np.linalg.eigvals(dyn.A))
    expected = np.sort_complex(np.array([-0.0990 + 0.4339j, -0.0990 - 0.4339j,
                                         -0.7775 + 0.9749j, -0.7775 - 0.9749j,
                                         -1.6235 + 0.7818j, -1.6235 - 0.7818j]))
    np.testing.assert_allclose(poles, expected, atol=5e-5)
    # characteristic polynomial s^6 + 5s^5 + 11s^4 + 13s^3 + 9s^2 + 3s + 1
    np.testing.assert_allclose(np.real(np.poly(dyn.A)), [1, 5, 11, 13, 9, 3, 1], atol=1e-9)


def test_two_dof_free_free_eigenvalues():
    M, C, K = two_dof_free()
    dyn = mck_dynamics(M=M, C=C, K=K, B=np.eye(2))
    ev = np.sort_complex(np.linalg.eigvals(dyn.A))
    np.testing.assert_allclose(ev, np.sort_complex([-1 - 1j, -1 + 1j, 0, 0]), atol=1e-7)


def test_dgm_modal_matrices():
    M = np.diag([6.0, 2, 1, 1])
    K = np.array([[1.0, 0, -1, 0], [0, 1, 0, -1], [-1, 0, 1, 0], [0, -1, 0, 1]])
    np.testing.assert_allclose(DGM_V.T @ M @ DGM_V, DGM_MBAR, atol=1e-12)
    np.testing.assert_allclose(DGM_V.T @ K @ DGM_V, DGM_CBAR, atol=1e-12)
    w = np.sqrt(np.diag(DGM_CBAR)[2:] / np.diag(DGM_MBAR)[2:])
    np.testing.assert_allclose(w, [1.0801, 1.2247], atol=5e-5)
    z = np.diag(DGM_CBAR)[2:] / (2 * np.sqrt(np.diag(DGM_CBAR)[2:] * np.diag(DGM_MBAR)[2:]))
    np.testing.assert_allclose(z, [0.5401, 0.6124], atol=5e-5)
    mm, _ = modal_transformation(M=M, C=K, K=K)
    assert mm.proportional


def test_linear_dynamics_and_python_control_statespace_at_the_boundary():
    import control

    dyn = mck_dynamics(M=np.eye(2), C=np.zeros((2, 2)), K=np.array([[1.0, -1.0], [-1.0, 1.0]]),
                       B=np.array([[1.0], [0.0]]))
    sys = dyn.statespace(outputs=["x"])
    assert sys.nstates == 4 and sys.output_labels == ["x[0]", "x[1]"]
    back = type(dyn).from_statespace(sys)
    np.testing.assert_array_equal(back.A, dyn.A)
    np.testing.assert_array_equal(back.group("x[1]"), dyn.group("x")[[1]])
    w = 0.7
    np.testing.assert_allclose(np.asarray(sys(1j * w))[:, 0],
                               dyn.group("x") @ np.linalg.solve(1j * w * np.eye(4) - dyn.A, dyn.B)[:, 0],
                               rtol=1e-12)
    assert isinstance(sys, control.StateSpace)
