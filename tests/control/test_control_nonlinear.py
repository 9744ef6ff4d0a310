"""Closed-loop simulation, feedback linearization and computed torque.

References: matrix exponentials of the linear closed loop (independent of the integrator),
the exact error dynamics each law promises (closed forms written out here), Gans Ex. 11.1,
11.2 (Table 11.1 parameters), 11.4 and 11.6 set-ups, gans-cases.md "Planar 3-link chain".
"""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose
from scipy.linalg import expm

from flexdyn.control import butterworth_poles, observer_gain, place, TanhLimiter
from flexdyn.control.computed_torque import computed_torque, quintic_joint_reference
from flexdyn.control.feedback_linearization import feedback_linearization
from flexdyn.control.simulate import LinearObserver, StateFeedback, simulate_closed_loop
from flexdyn.control.tracking import QuinticReference
from flexdyn.errors import ConvergenceError, InputError
from flexdyn.lumped.chains import planar_chain

from gans_linear_plants import maglev, servo


def linear_plant(A, b):
    return lambda t, x, u: A @ x + b * u[0]


def test_state_feedback_simulation_matches_matrix_exponential():
    A, b = servo()
    g = place(A, b, poles=[-1 + 1j, -1 - 1j])
    x0 = np.array([-np.pi / 2, 0.0])
    t = np.linspace(0, 8, 81)
    res = simulate_closed_loop(plant=linear_plant(A, b), x0=x0, t_span=(0, 8), t_eval=t,
                               feedback=StateFeedback(gain=g), rtol=1e-11, atol=1e-13)
    ref = np.array([expm((A - np.outer(b, g)) * tk) @ x0 for tk in t])
    assert_allclose(res.x, ref, atol=1e-9)
    assert_allclose(res.u[:, 0], -(ref @ g), atol=1e-8)
    pk = res.peak("u")
    assert_allclose(pk.value, 144.77, rtol=1e-4)  # e(0) of Ex. 8.5 (gans-cases.md: 144.8 V)
    assert pk.time == 0.0
    assert res.settling_time(0, target=0.0) < 5.0


def test_observer_loop_matches_combined_matrix():
    A, b, _ = maglev(n=2)
    c = np.array([1.0, 0, 0])
    g = place(A, b, poles=butterworth_poles(3, radius=10.0))
    k = observer_gain(A, c, poles=butterworth_poles(3, radius=30.0))
    obs = LinearObserver(A=A, B=b, C=c, K=k)
    x0 = np.array([0.01, 0.0, 0.0])
    t = np.linspace(0, 2, 41)
    res = simulate_closed_loop(plant=linear_plant(A, b), x0=x0, t_span=(0, 2), t_eval=t,
                               feedback=StateFeedback(gain=g), observer=obs, rtol=1e-11,
                               atol=1e-14)
    Ac = np.block([[A, -np.outer(b, g)], [np.outer(k, c), A - np.outer(k, c) - np.outer(b, g)]])
    ref = np.array([expm(Ac * tk) @ np.r_[x0, 0, 0, 0] for tk in t])
    assert_allclose(np.hstack([res.x, res.xhat]), ref, atol=1e-9)


def test_limiter_bounds_applied_input():
    A, b = servo()
    g = place(A, b, poles=[-4, -5])
    res = simulate_closed_loop(plant=linear_plant(A, b), x0=[-np.pi / 2, 0], t_span=(0, 6),
                               feedback=StateFeedback(gain=g, limiter=TanhLimiter(100.0)))
    assert res.max_abs("u") < 100.0 < np.max(np.abs(res.u_design))
    assert abs(res.x[-1, 0]) < 1e-3


def test_nonlinear_crane_equals_linear_for_small_motion():
    """Small 1 mm move: the nonlinear plant follows the linearized closed loop."""
    from flexdyn.lumped import DCMotor
    from crane_plant_helper import crane_model

    nm = crane_model(DCMotor(K=0.868, R=4.0))
    lin = nm.linearize(np.zeros(4), [0.0])
    g = place(lin.A, lin.B, poles=butterworth_poles(4, radius=1.0))
    x0 = np.array([-1e-3, 0, 0, 0])
    t = np.linspace(0, 20, 101)
    res = simulate_closed_loop(plant=nm, x0=x0, t_span=(0, 20), t_eval=t,
                               feedback=StateFeedback(gain=g), rtol=1e-11, atol=1e-15)
    ref = np.array([expm((lin.A - lin.B @ g.reshape(1, -1)) * tk) @ x0 for tk in t])
    assert_allclose(res.x, ref, atol=1e-3 * 1e-3)  # second-order terms ~ (1e-3)^2 relative


def test_divergence_is_reported_not_returned():
    unstable = np.array([[0, 1], [5.0, 0]])
    with pytest.raises(ConvergenceError, match="diverged"):
        simulate_closed_loop(plant=lambda t, x, u: unstable @ x, x0=[1, 0], t_span=(0, 50),
                             feedback=StateFeedback(gain=[0, 0]))


def test_feedback_linearization_maglev_is_exact():
    """Ex. 11.2 (Table 11.1: m = Cn = R = 1, L = 0.01, n = 4, z0 = −0.5), ball balanced
    at rest 0.01 from the magnet, unit Butterworth poles: z(t) = expm(A_c t) z(0)."""
    x1, x2, x3 = sp.symbols("x1 x2 x3", real=True)
    m, C, n, L, R, g, z0 = 1, 1, 4, 0.01, 1, 9.81, -0.5
    i0 = np.sqrt(m * g * abs(z0) ** n / C)
    f = [x2, C * (i0 + x3) ** 2 / (m * (z0 + x1) ** n) - g, -R / L * x3]
    fl = feedback_linearization(f=f, b=[0, 0, 1 / L], h=x1, states=[x1, x2, x3],
                                poles=butterworth_poles(3, radius=1.0))
    assert fl.relative_degree == 3 and fl.internal_order == 0
    assert_allclose(np.sort_complex(np.linalg.eigvals(fl.closed_loop_matrix())),
                    np.sort_complex(butterworth_poles(3)), atol=1e-12)

    def plant(t, x, u):
        return np.array([x[1], C * (i0 + x[2]) ** 2 / (m * (z0 + x[0]) ** n) - g,
                         -R / L * x[2] + u[0] / L])

    x0 = np.array([0.49, 0.0, np.sqrt(m * g * 0.01**4 / C) - i0])
    t = np.linspace(0, 15, 61)
    res = simulate_closed_loop(plant=plant, x0=x0, t_span=(0, 15), t_eval=t, feedback=fl,
                               rtol=1e-10, atol=1e-13)
    Z = np.array([fl.z(x) for x in res.x])
    Zr = np.array([expm(fl.closed_loop_matrix() * tk) @ fl.z(x0) for tk in t])
    assert_allclose(Z, Zr, atol=1e-6)
    assert abs(res.x[-1, 0]) < 1e-3  # the ball reaches z0 although linear control fails


def test_feedback_linearization_erects_pendulum_ex_11_1():
    """θ from 0 (hanging) to π with ζ = 0.25, ω_n = 1, m = l = 1: e = θ − π obeys
    ë + 2ζω ė + ω² e = 0 (Eq. 11.16), e(0) = −π, ė(0) = 0."""
    th, w = sp.symbols("theta omega", real=True)
    zeta, wn, gl = 0.25, 1.0, 9.81
    fl = feedback_linearization(f=[w, -gl * sp.sin(th)], b=[0, 1], h=th - sp.pi,
                                states=[th, w], poles=np.roots([1, 2 * zeta * wn, wn**2]))
    t = np.linspace(0, 20, 201)
    res = simulate_closed_loop(plant=lambda t, x, u: np.array([x[1], -gl * np.sin(x[0]) + u[0]]),
                               x0=[0.0, 0.0], t_span=(0, 20), t_eval=t, feedback=fl,
                               rtol=1e-11, atol=1e-12)
    wd = wn * np.sqrt(1 - zeta**2)
    e = -np.pi * np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))
    assert_allclose(res.x[:, 0] - np.pi, e, atol=1e-7)
    # Eq. 11.20: τ = −ml²(ω_n²(θ − π) + 2ζω_n θ̇ − (g/l) sin θ)
    tau = -(wn**2 * (res.x[:, 0] - np.pi) + 2 * zeta * wn * res.x[:, 1] - gl * np.sin(res.x[:, 0]))
    assert_allclose(res.u[:, 0], tau, atol=1e-9)


def test_feedback_linearization_tracks_quintic_third_order_pendulum():
    """Ex. 11.3 (motor with inductance): output θ tracks a quintic with exact error dynamics."""
    x1, x2, x3 = sp.symbols("x1 x2 x3", real=True)
    gl, K, L, R = 9.81, 0.5, 0.05, 2.0
    f = [x2, -gl * sp.cos(x1) + K * x3, -(R * x3 + K * x2) / L]
    ref = QuinticReference(start=0.0, stop=np.pi / 2, duration=5.0)
    p = butterworth_poles(3, radius=2.0)
    fl = feedback_linearization(f=f, b=[0, 0, 1 / L], h=x1, states=[x1, x2, x3], poles=p,
                                reference=lambda t, k: ref(t, k))

    def plant(t, x, u):
        return np.array([x[1], -gl * np.cos(x[0]) + K * x[2], (u[0] - R * x[2] - K * x[1]) / L])

    x0 = np.array([0.1, 0.0, gl * np.cos(0.1) / K])
    t = np.linspace(0, 8, 81)
    res = simulate_closed_loop(plant=plant, x0=x0, t_span=(0, 8), t_eval=t, feedback=fl,
                               rtol=1e-11, atol=1e-12)
    e = np.array([fl.z(x) - [ref(tk, k) for k in range(3)] for x, tk in zip(res.x, t)])
    e_ref = np.array([expm(fl.closed_loop_matrix() * tk) @ e[0] for tk in t])
    assert_allclose(e, e_ref, atol=1e-6)


def test_feedback_linearization_errors():
    x1, x2 = sp.symbols("x1 x2")
    with pytest.raises(InputError, match="does not reach the output"):
        feedback_linearization(f=[x2, 0], b=[0, 0], h=x1, states=[x1, x2], poles=[-1, -2])
    with pytest.raises(InputError, match="no value"):
        feedback_linearization(f=[x2, sp.Symbol("k") * x1], b=[0, 1], h=x1, states=[x1, x2],
                               poles=[-1, -2])
    fl = feedback_linearization(f=[x2, -x1], b=[0, 1], h=x2, states=[x1, x2], poles=[-1])
    assert fl.relative_degree == 1 and fl.internal_order == 1


def test_computed_torque_three_link_ex_11_4_exact_error():
    """m = l = g = 1, 0 → π/2, ζ = 0.8, ω_n = 1: each error is the closed-form damped decay."""
    nm = planar_chain(masses=[1] * 3, lengths=[1] * 3, g=1).numeric()
    law = computed_torque(nm, zeta=0.8, omega_n=1.0, target=[np.pi / 2] * 3)
    t = np.linspace(0, 15, 151)
    res = simulate_closed_loop(plant=nm, x0=np.zeros(6), t_span=(0, 15), t_eval=t, feedback=law,
                               rtol=1e-11, atol=1e-12)
    z, wd = 0.8, np.sqrt(1 - 0.64)
    e = -np.pi / 2 * np.exp(-z * t) * (np.cos(wd * t) + z / wd * np.sin(wd * t))
    assert_allclose(res.x[:, :3] - np.pi / 2, np.column_stack([e] * 3), atol=1e-8)
    # overshoot exists for ζ = 0.8 (Fig. 11.10), none for the reference itself
    assert res.x[:, 0].max() > np.pi / 2


def test_computed_torque_quintic_ex_11_6_and_vertical_start():
    """Folded (π/2, −π/2, π/2) to all π/4 in 11 time units, ζ = 1/2: perfect tracking from a
    state on the reference; zero torque while the links are vertical (Fig. 11.13)."""
    nm = planar_chain(masses=[1] * 3, lengths=[1] * 3, g=1).numeric()
    start, stop = [np.pi / 2, -np.pi / 2, np.pi / 2], [np.pi / 4] * 3
    law = computed_torque(nm, zeta=0.5, omega_n=1.0,
                          reference=quintic_joint_reference(start=start, stop=stop, duration=11))
    res = simulate_closed_loop(plant=nm, x0=np.r_[start, 0, 0, 0], t_span=(0, 14), feedback=law,
                               rtol=1e-11, atol=1e-12)
    qr = np.array([law.reference(tk)[0] for tk in res.t])
    assert_allclose(res.x[:, :3], qr, atol=1e-7)
    assert_allclose(res.u[0], 0, atol=1e-12)
    # final holding torques at rest: generalized forces Q = (5/2, 3/2, 1/2) mgl cos(π/4)
    # (gans-cases.md gravity terms); Q1 = τ1 − τ2, Q2 = τ2 − τ3, Q3 = τ3, so
    # τ3 = ½c, τ2 = 2c, τ1 = 4.5c with c = cos(π/4)
    c = np.cos(np.pi / 4)
    assert_allclose(res.u[-1], [4.5 * c, 2.0 * c, 0.5 * c], rtol=1e-6)


def test_computed_torque_rejects_underactuated():
    nm = planar_chain(masses=[1, 1], lengths=[1, 1], g=1, actuated=[0]).numeric()
    with pytest.raises(InputError, match="one input per coordinate"):
        computed_torque(nm, zeta=1, omega_n=1, target=[0, 0])
