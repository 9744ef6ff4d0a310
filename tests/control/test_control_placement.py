"""Pole placement, Butterworth poles, controllability: gans-cases.md values and closed forms.

gans-cases.md sections used: "S1 servo" (Ex. 8.5), "S2 magnetic suspension" (Ex. 8.6),
"S3 crane" (§8.3.1, Table 8.1, companion last row), "S4" (Table 8.4, §9.3 gains),
Methods/Ch. 7 (BW3 PID gains), Ch. 8 (Butterworth formula).
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.control import (butterworth_poles, characteristic_coefficients, companion_form,
                             controllability, controllability_matrix, pid_by_pole_placement,
                             place, place_siso, place_with_zero_gain)
from flexdyn.errors import InputError

from gans_linear_plants import G, crane4, crane5, maglev, pendulum_on_cart, servo


def test_butterworth_formula_and_book_values():
    for N in range(1, 8):
        p = butterworth_poles(N, radius=2.5)
        i = np.arange(1, N + 1)
        assert_allclose(p, 2.5 * np.exp(1j * (np.pi / 2 + i * np.pi / (N + 1))), rtol=1e-14,
                        atol=1e-14)
        assert_allclose(np.sort_complex(p), np.sort_complex(np.conj(p)), atol=0)
        assert np.all(p.real < 0)
    # §8.3.1: BW4 unit radius -0.587785 ± 0.809017j, -0.951057 ± 0.309017j
    assert_allclose(np.sort_complex(butterworth_poles(4)),
                    np.sort_complex([-0.951057 - 0.309017j, -0.951057 + 0.309017j,
                                     -0.587785 - 0.809017j, -0.587785 + 0.809017j]), rtol=1e-6)
    with pytest.raises(InputError):
        butterworth_poles(0)
    with pytest.raises(InputError):
        butterworth_poles(3, radius=-1)


def test_servo_ex_8_5():
    """g = {92.166, 91.298}, e(0) = 144.8 V for a π/2 move (gans-cases.md S1 ✓)."""
    K, R, I = 0.868, 4.0, 10.0
    A, b = servo(K, R, I)
    s = np.array([-1 + 1j, -1 - 1j])
    g = place_siso(A, b, poles=s)
    a = K / (I * R)
    # closed form of Ex. 8.5: g = (1/α){s1 s2, -(s1 + s2 + Kα)}
    assert_allclose(g, [(s[0] * s[1]).real / a, -(s.sum().real + K * a) / a], rtol=1e-12)
    assert_allclose(g, [92.166, 91.298], rtol=5e-6)
    e0 = -g @ np.array([-np.pi / 2, 0.0])
    assert_allclose(e0, 144.8, rtol=3e-4)


def test_crane_table_8_1_gains_and_companion_row():
    """§8.3.1 BW4 ρ = 1: g = {−37.5804, −1225.92, −113.491, 903.309} (✓)."""
    M, m, l, r, K, R = 100.0, 50.0, 2.0, 0.4, 0.868, 4.0
    A, b = crane4(M, m, l, r, K, R)
    g = place(A, b, poles=butterworth_poles(4, radius=1.0))
    assert_allclose(g, [-37.5804, -1225.92, -113.491, 903.309], rtol=5e-6)
    import control

    assert_allclose(g, np.ravel(control.acker(A, b.reshape(-1, 1), butterworth_poles(4))),
                    rtol=1e-9)
    cf = companion_form(A, b)
    last = [0, -G * K**2 / (M * l * r**2 * R), -(1 + m / M) * G / l, -K**2 / (M * r**2 * R)]
    assert_allclose(cf.A1[-1], last, rtol=1e-9, atol=1e-12)
    assert_allclose(cf.b1.ravel(), [0, 0, 0, 1], atol=1e-12)
    assert_allclose(cf.A1[:-1], np.eye(4)[1:], atol=1e-12)
    # companion transformation: T A T^-1 = A1 and T b = e_N (Eq. 8.15-8.16)
    assert_allclose(cf.T @ A, cf.A1 @ cf.T, atol=1e-9 * np.abs(cf.T @ A).max())


def test_maglev_ex_8_6_gains():
    """BW3 ρ = 10, Cn = 1, n = 2: g = {1.554342, 0.224021, −0.758579}; g3 = −R − LΣs."""
    A, b, i0 = maglev(n=2)
    p = butterworth_poles(3, radius=10.0)
    g = place(A, b, poles=p)
    assert_allclose(g, [1.554342, 0.224021, -0.758579], rtol=3e-6)  # 7 digits printed
    assert_allclose(g[2], -1.0 - 0.01 * p.sum().real, rtol=1e-12)
    # eigenvalues ±sqrt(ng/|z0|), −R/L (corrected form in gans-cases.md)
    assert_allclose(np.sort(np.linalg.eigvals(A).real), [-100, -np.sqrt(2 * G / 0.5),
                                                          np.sqrt(2 * G / 0.5)], rtol=1e-12)
    assert_allclose(i0, 1.5660459763, rtol=1e-10)


def test_inverted_pendulum_table_8_4_strategies():
    """Table 8.4 gains to 5 significant figures (B's g1 corrected to 0.0066008)."""
    A, b = pendulum_on_cart()
    lam = np.linalg.eigvals(A)
    assert_allclose(np.sort(lam.real), [-399.895, -3.28991, -0.0951439, 0, 3.28038],
                    rtol=1e-5, atol=1e-9)
    gA = place(A, b, poles=butterworth_poles(5, radius=1.7))
    assert_allclose(gA, [0.100048, 7.0278, 3.11297, 2.25689, -3.93656], rtol=5e-6)
    fast = lam.real.min()
    pB = np.concatenate([[fast], butterworth_poles(5, radius=0.22)[[0, 1, 3, 4]]])
    gB = place(A, b, poles=pB)
    # 5 significant figures (half a unit in the 5th figure <= 5e-5 relative); the book's
    # 17.4554 is 17.4550 here (rel. 2.4e-5)
    assert_allclose(gB, [0.0066008, 303.741, 2.97532, 17.4554, 0.0049638], rtol=3e-5)
    p4 = butterworth_poles(4, radius=0.22)
    gC, fifth = place_with_zero_gain(A, b, poles=p4, zero_index=4)
    assert gC[4] == 0.0
    assert_allclose(fifth, -4.0 / 0.01 - p4.sum().real, rtol=1e-10)  # −R/L − Σs (§8.4.1)
    assert_allclose(gC[:4], [0.0065914, 304.037, 2.98556, 19.542], rtol=3e-5)


def test_crane_section_9_3_gains():
    """BW5 ρ = 1 gains {−0.093951, −19.5376, 1.81937, −1.52467, −3.96268} (✓)."""
    A, b = crane5()
    g = place(A, b, poles=butterworth_poles(5, radius=1.0))
    assert_allclose(g, [-0.093951, -19.5376, 1.81937, -1.52467, -3.96268], rtol=5e-6)
    # book's rho-polynomial at rho = 1, e.g. g5 = -4 + 0.0373205 rho (§9.3.1)
    assert_allclose(g[4], -4 + 0.0373205, rtol=1e-6)
    # det Q = -g^2 K^4 / ((M l r L)^4 L) (§9.3.1), checked through the staircase rank
    M, l, r, K, L = 100.0, 2.0, 0.4, 0.868, 0.01
    Q = controllability_matrix(A, b)
    assert_allclose(np.linalg.det(Q), -G**2 * K**4 / ((M * l * r * L) ** 4 * L), rtol=1e-7)
    assert controllability(A, b).full


def test_repeated_poles_exact_where_control_place_cannot():
    A, b = crane4()
    g = place_siso(A, b, poles=[-2.0] * 4)
    assert_allclose(np.poly(A - np.outer(b, g)), np.poly([-2.0] * 4), rtol=1e-9, atol=1e-9)


def test_uncontrollable_ex_8_3_names_rank():
    """Ex. 8.3: three equal masses, force on mass 2: rank Q = 4 < 6."""
    w2 = 1.3
    Kc = np.array([[2, -1, 0], [-1, 2, -1], [0, -1, 2]]) * w2
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Kc, np.zeros((3, 3))]])
    b = np.array([0, 0, 0, 0, 1, 0.0])
    dec = controllability(A, b)
    assert dec.rank == 4 and not dec.full
    assert f"{dec.tol:.3g}" in dec.describe()
    with pytest.raises(InputError, match=r"not controllable.*rank 4 of 6") as info:
        place(A, b, poles=butterworth_poles(6))
    assert "\n" not in str(info.value)


def test_mimo_ex_8_2_and_repeated_pole_rule():
    k_m = 2.0
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [np.array([[-2, 1], [1, -2]]) * k_m, np.zeros((2, 2))]])
    B = np.vstack([np.zeros((2, 2)), np.eye(2)])
    assert controllability(A, B).rank == 4
    p = [-1, -2, -3, -4]
    Gm = place(A, B, poles=p)
    assert_allclose(np.sort(np.linalg.eigvals(A - B @ Gm).real), [-4, -3, -2, -1], rtol=1e-9)
    with pytest.raises(InputError, match="rank\\(B\\) = 2"):
        place(A, B, poles=[-1, -1, -1, -2])


def test_poles_must_be_conjugate_pairs_and_right_count():
    A, b = servo()
    with pytest.raises(InputError, match="conjugate"):
        place(A, b, poles=[-1 + 1j, -2])
    with pytest.raises(InputError, match="exactly 2"):
        place(A, b, poles=[-1, -2, -3])


def test_pid_bw3_closed_form():
    """Ch. 7: BW3 gains g_D = (1+√2)ω_r, g_P = (1+√2)ω_r², g_I = ω_r³ (double integrator)."""
    wr = 1.7
    g = pid_by_pole_placement(poles=butterworth_poles(3, radius=wr))
    assert_allclose([g.D, g.P, g.I], [(1 + np.sqrt(2)) * wr, (1 + np.sqrt(2)) * wr**2, wr**3],
                    rtol=1e-13)
    g2 = pid_by_pole_placement(poles=[-1, -2, -3], a1=0.5, a2=-2.0, b0=3.0)
    assert_allclose(np.sort(np.linalg.eigvals(g2.closed_loop_matrix(a1=0.5, a2=-2.0, b0=3.0))
                            .real), [-3, -2, -1], rtol=1e-12)
    assert_allclose(characteristic_coefficients([-1, -2, -3]), [6, 11, 6])
