"""Observers, the combined system, integral action and tracking.

References: gans-cases.md "S1 servo" (Ex. 9.1 observer gains, corrected k2; Ex. 10.1
tracking gains), "§9.3 5-D crane" (observer gains, exact λ_fast), Methods Ch. 9 note
(defective combined matrix), Ch. 10 formulas (E and g_r).
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from flexdyn.control import (QuinticReference, TanhLimiter, augment_integral,
                             butterworth_poles, combined_system, observability, observer_gain,
                             place, reference_dynamics, reference_input)
from flexdyn.errors import InputError

from gans_linear_plants import crane5, maglev, servo


def test_servo_observer_ex_9_1_corrected():
    """K = α = 1: k = {0.902114, 0.097887} (the book's k2 has a sign error)."""
    A = np.array([[0, 1], [0, -1.0]])
    c = np.array([1.0, 0])
    s3, s4 = -0.951057 + 0.309017j, -0.951057 - 0.309017j
    k = observer_gain(A, c, poles=[s3, s4])
    assert_allclose(k, [0.902114, 0.097887], rtol=5e-6)
    # hand derivation: det(sI - A + k c^T) = s^2 + (k1 + Kα)s + (Kα k1 + k2)
    Ka = 1.0
    k1 = -(s3 + s4).real - Ka
    assert_allclose(k, [k1, (s3 * s4).real - Ka * k1], rtol=1e-12)


def test_crane_observer_gains_need_exact_fast_pole():
    """§9.3: poles {λ_fast, −10 ± j, −2, −3} → k = {24.9882, 89.9239, 199.348, −175.767, 107.548}."""
    A, b = crane5()
    c = np.array([1.0, 0, 0, 0, 0])
    lam = np.linalg.eigvals(A)
    fast = lam.real.min()
    assert_allclose(fast, -399.98822758, rtol=1e-10)
    k = observer_gain(A, c, poles=[fast, -10 + 1j, -10 - 1j, -2, -3])
    assert_allclose(k, [24.9882, 89.9239, 199.348, -175.767, 107.548], rtol=5e-6)
    k_rounded = observer_gain(A, c, poles=[-399.988, -10 + 1j, -10 - 1j, -2, -3])
    assert abs(k_rounded[4] / k[4]) > 10  # the current gain jumps from 107.5 to ~1683
    # the angle alone is not observable (first column of A is zero)
    assert not observability(A, [0, 1.0, 0, 0, 0]).full
    with pytest.raises(InputError, match="not observable.*rank"):
        observer_gain(A, [0, 1.0, 0, 0, 0], poles=[-1, -2, -3, -4, -5])


def test_combined_eigenvalues_separation_even_when_defective():
    """Identical gain and observer pole sets make Eq. 9.15 defective (Ch. 9 note)."""
    A, b = servo(K=1.0, R=1.0, I=1.0)
    c = np.array([1.0, 0.0])
    p = butterworth_poles(2, radius=1.3)
    g = place(A, b, poles=p)
    k = observer_gain(A, c, poles=p)
    cs = combined_system(A, b, C=c, G=g, K=k)
    want = np.sort_complex(np.concatenate([p, p]))
    assert_allclose(np.sort_complex(cs.eigenvalues()), want, atol=1e-12)
    # the similarity [x; x - x̂] really is block triangular with the same spectrum
    T = np.block([[np.eye(2), np.zeros((2, 2))], [np.eye(2), -np.eye(2)]])
    assert_allclose(T @ cs.matrix @ np.linalg.inv(T), cs.triangular, atol=1e-12)
    assert cs.is_stable()


def test_crane_combined_poles_table_9_2():
    A, b = crane5()
    c = np.array([1.0, 0, 0, 0, 0])
    fast = np.linalg.eigvals(A).real.min()
    gp = butterworth_poles(5, radius=1.0)
    op = np.array([fast, -10 + 1j, -10 - 1j, -2, -3])
    cs = combined_system(A, b, C=c, G=place(A, b, poles=gp), K=observer_gain(A, c, poles=op))
    assert_allclose(np.sort_complex(cs.eigenvalues()), np.sort_complex(np.r_[gp, op]),
                    rtol=1e-7)


def test_observer_error_converges_on_linear_plant():
    A, b, _ = maglev(n=2)
    c = np.array([1.0, 0, 0])
    g = place(A, b, poles=butterworth_poles(3, radius=10.0))
    k = observer_gain(A, c, poles=butterworth_poles(3, radius=30.0))
    cs = combined_system(A, b, C=c, G=g, K=k)
    x0 = np.array([0.02, 0, 0, 0, 0, 0])
    sol = solve_ivp(lambda t, x: cs.matrix @ x, (0, 3), x0, rtol=1e-10, atol=1e-13,
                    dense_output=True)
    err = sol.y[:3] - sol.y[3:]
    # error obeys e' = (A - k c^T) e exactly (independent: matrix exponential)
    from scipy.linalg import expm

    e_ref = expm((A - np.outer(k, c)) * 1.0) @ x0[:3]
    assert_allclose(sol.sol(1.0)[:3] - sol.sol(1.0)[3:], e_ref, rtol=1e-6, atol=1e-9)
    assert np.abs(err[:, -1]).max() < 1e-8


def test_servo_tracking_ex_10_1_closed_form_and_convergence():
    """g_r = {ω²/Γ, −K}, Γ = K/(IR), and the whole error matrix E vanishes (Ex. 10.1)."""
    K, R, I, w = 0.868, 4.0, 10.0, 2 * np.pi
    A, b = servo(K, R, I)
    Gam = K / (I * R)
    s = np.array([-1 + 1j, -1 - 1j])
    g = place(A, b, poles=s)
    assert_allclose(g, [(s[0] * s[1]).real / Gam, -(K + s.sum().real / Gam)], rtol=1e-12)
    Ar = np.array([[0, 1], [-w**2, 0]])
    des = reference_dynamics(A, b, C=[1.0, 0], G=g, A_r=Ar)
    assert_allclose(des.g_r, [w**2 / Gam, -K], rtol=1e-12)
    assert_allclose(des.E, 0, atol=1e-12)
    Acl, Bx = des.closed_loop()
    assert_allclose(Acl, [[0, 1], [-2, -2]], atol=1e-12)

    def rhs(t, z):
        x, xr = z[:2], z[2:]
        return np.concatenate([A @ x + b * des.input(x, xr)[0], Ar @ xr])

    sol = solve_ivp(rhs, (0, 15), [0, 0, 0, w], rtol=1e-10, atol=1e-12)
    err = sol.y[0] - sol.y[2]
    assert abs(err[0]) == 0 and np.max(np.abs(err[sol.t > 12])) < 1e-4
    assert np.max(np.abs(err)) > 0.05  # it really had to catch up


def test_reference_dynamics_output_error_row_vanishes_generic():
    A, b, _ = maglev(n=2)
    g = place(A, b, poles=butterworth_poles(3, radius=3.0))
    w = 1.0
    Ar = np.array([[0, 1, 0], [-w**2, 0, 0], [0, 0.7, 0]])
    des = reference_dynamics(A, b, C=[1.0, 0, 0], G=g, A_r=Ar)
    assert_allclose(des.E[0], 0, atol=1e-12)
    # independent check of Eq. 10.14 by substitution
    Acl = A - np.outer(b, g)
    assert_allclose(Acl @ des.E + (A - Ar - np.outer(b, des.g_r)), 0, atol=1e-9)
    As, bs = servo()  # open loop has a pole at 0: with g = 0, A - b g^T is singular
    with pytest.raises(InputError, match="singular"):
        reference_dynamics(As, bs, C=[1.0, 0], G=np.zeros(2), A_r=np.zeros((2, 2)))


def test_integral_action_removes_constant_disturbance_offset():
    A, b, _ = maglev(n=2)
    g = place(A, b, poles=butterworth_poles(3, radius=10.0))
    Acl = A - np.outer(b, g)
    offset = -np.linalg.solve(Acl, b * 0.1)[0]  # steady position error without integral
    assert abs(offset) > 1e-3
    Aa, Ba = augment_integral(A, b, c_int=[1.0, 0, 0])
    ga = place(Aa, Ba, poles=butterworth_poles(4, radius=10.0))
    Aacl = Aa - np.outer(Ba, ga)
    xa = -np.linalg.solve(Aacl, Ba.ravel() * 0.1)
    assert abs(xa[1]) < 1e-12 and abs(xa[0]) > 0  # error moved to the integral state


def test_quintic_reference_boundary_conditions_and_derivatives():
    q = QuinticReference(start=1.0, stop=11.0, duration=10.0)
    assert_allclose([q(0), q(10), q(-1), q(12)], [1, 11, 1, 11])
    for k in (1, 2):
        assert_allclose([q(0, k), q(10, k)], 0, atol=1e-12)
    t = np.linspace(0.5, 9.5, 7)
    h = 1e-5
    for k in range(4):
        fd = (q(t + h, k) - q(t - h, k)) / (2 * h)
        assert_allclose(q(t, k + 1), fd, rtol=1e-6, atol=1e-8)
    assert_allclose(q(5.0, 1), 10 * 30 / 16 / 10)  # peak speed 15 d/(8 t_f)


def test_reference_input_consistency():
    A, b = servo()
    t = np.linspace(0, 1, 5)
    xr = np.stack([np.sin(t), np.cos(t)], axis=1)
    xdr = np.stack([np.cos(t), -np.sin(t)], axis=1)
    u = reference_input(A, b, x_r=xr, xdot_r=xdr)
    assert_allclose(A @ xr.T + np.outer(b, u[:, 0]), xdr.T, atol=1e-12)
    with pytest.raises(InputError, match="not consistent"):
        reference_input(A, b, x_r=xr, xdot_r=xdr + [0.1, 0])


def test_tanh_limiter():
    lim = TanhLimiter(180.0)
    assert_allclose(lim(np.array([1e-3, 1e4])), [1e-3, 180.0], rtol=1e-6)
    with pytest.raises(InputError):
        TanhLimiter(-1.0)
