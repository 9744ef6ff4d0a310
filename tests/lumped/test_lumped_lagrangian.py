"""Euler–Lagrange derivation, equilibria and linearization.

References: hand-written equations (below, per test), gans-cases.md ("S3 crane" nonlinear
Δ-form equations; "Double pendulum"; "Triple pendulum"; "Planar 3-link chain"; "Overhead
crane free vibration"; "S2 magnetic suspension" Ex. 3.16; "S1 servo" Rotomag motor), and
central finite differences for the Jacobians.
"""

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from flexdyn.errors import InputError, ModelError
from flexdyn.lumped import DCMotor, modal_analysis
from flexdyn.lumped.chains import planar_chain
from flexdyn.lumped.lagrangian import TIME, derive_equations, dynamicsymbols, motor_torque
from flexdyn.lumped.motor import RPM

t = TIME
G = 9.81


def crane(motor, *, M=100.0, m=50.0, l=2.0, r=0.4, inverted=False):
    """Overhead crane with a wheel motor (v = -ω r), built from its energies."""
    y, th = dynamicsymbols("y theta")
    e, tau = sp.symbols("e tau")
    g = -G if inverted else G
    T = (M + m) * y.diff(t) ** 2 / 2 + m * l * sp.cos(th) * y.diff(t) * th.diff(t) \
        + m * l**2 * th.diff(t) ** 2 / 2
    V = -m * g * l * sp.cos(th)
    wheel = -y.diff(t) / r
    extra = {}
    if motor.has_inductance:
        i = dynamicsymbols("i")
        torque = motor_torque(motor, voltage=e, shaft_rate=wheel, current=i)
        extra = {i: motor.current_rate(i, e, wheel)}
    else:
        torque = motor_torque(motor, voltage=e, shaft_rate=wheel)
    return derive_equations(T=T, V=V, work_rate=tau * wheel, coordinates=[y, th], inputs=[e],
                            forces={tau: torque}, extra_states=extra, name="crane")


def test_one_dof_equation():
    x = dynamicsymbols("x")
    m, k, c, f = sp.symbols("m k c f")
    s = derive_equations(T=m * x.diff(t) ** 2 / 2, V=k * x**2 / 2, F=c * x.diff(t) ** 2 / 2,
                         work_rate=f * x.diff(t), coordinates=[x], inputs=[f])
    eq = s.equations()[0]
    assert sp.simplify(eq.lhs - eq.rhs - (m * x.diff(t, 2) + c * x.diff(t) + k * x - f)) == 0


def test_crane_matches_hand_written_delta_equations():
    """gans-cases.md S3: Δ = M + m sin²θ, f = −(K/(rR))(e + (K/r)ẏ),
    ÿ = [m sinθ(lθ̇² + g cosθ) + f]/Δ, θ̈ = [−sinθ(ml cosθ θ̇² + (M+m)g) − cosθ f]/(lΔ)."""
    M, m, l, r, K, R = 100.0, 50.0, 2.0, 0.4, 0.868, 4.0
    nm = crane(DCMotor(K=K, R=R), M=M, m=m, l=l, r=r).numeric()
    rng = np.random.default_rng(1)
    for _ in range(5):
        y, th, yd, thd = rng.normal(size=4) * [1, 0.5, 1, 1]
        e = rng.normal() * 50
        D = M + m * np.sin(th) ** 2
        f = -(K / (r * R)) * (e + (K / r) * yd)
        ydd = (m * np.sin(th) * (l * thd**2 + G * np.cos(th)) + f) / D
        thdd = (-np.sin(th) * (m * l * np.cos(th) * thd**2 + (M + m) * G) - np.cos(th) * f) / \
            (l * D)
        assert_allclose(nm.rhs(0, [y, th, yd, thd], [e]), [yd, thd, ydd, thdd], rtol=1e-12,
                        atol=1e-12)


def test_crane_linearization_table_3_1_and_finite_differences():
    """Table 3.1/6.1 (r = 0.3): eigenvalues −0.003488 ± 2.7125j, −0.01395, 0 (✓); 5-D with
    L = 0.01: −399.979, −0.0035 ± 2.7125j, −0.01395, 0 (A53 = +K/(rL), corrected)."""
    motor = DCMotor(K=0.868, R=4.0)
    nm = crane(motor, r=0.3).numeric()
    lin = nm.linearize(np.zeros(4), [0.0])
    lam = np.linalg.eigvals(lin.A)
    want = [-0.003488 + 2.7125j, -0.003488 - 2.7125j, -0.01395, 0]
    assert_allclose(np.sort_complex(lam), np.sort_complex(want), rtol=2e-4, atol=1e-6)  # 4 figures
    nm5 = crane(DCMotor(K=0.868, R=4.0, L=0.01), r=0.3).numeric()
    lin5 = nm5.linearize(np.zeros(5), [0.0])
    assert_allclose(lin5.A[4, 2], 0.868 / (0.3 * 0.01), rtol=1e-12)
    lam5 = np.sort_complex(np.linalg.eigvals(lin5.A))
    real = np.sort(lam5[np.abs(lam5.imag) < 1e-9].real)
    assert_allclose(real, [-399.979, -0.01395, 0], rtol=4e-4, atol=1e-9)  # as printed (4 figures)
    cpx = lam5[lam5.imag > 1e-9][0]
    assert_allclose(cpx.real, -0.0035, atol=5e-5)  # printed to two figures
    assert_allclose(cpx.imag, 2.7125, rtol=2e-5)
    # Jacobians against central finite differences of the nonlinear right-hand side
    x0 = np.array([0.3, 0.2, 0.1, -0.2, 1.0])
    u0 = np.array([5.0])
    Jx, Ju = nm5.jacobians(x0, u0)
    h = 1e-6
    fd = np.column_stack([(nm5.rhs(0, x0 + h * ei, u0) - nm5.rhs(0, x0 - h * ei, u0)) / (2 * h)
                          for ei in np.eye(5)])
    Mq = nm5.mass(x0[:2])
    A_nl = np.vstack([np.eye(5)[2:4], np.linalg.solve(Mq, Jx[:2]), Jx[2:]])
    # at a non-equilibrium the M(q)^-1 f derivative has an extra term: compare at q̇ rows
    assert_allclose(fd[[0, 1, 4]], A_nl[[0, 1, 4]], rtol=1e-6, atol=1e-8)
    fdu = (nm5.rhs(0, x0, u0 + h) - nm5.rhs(0, x0, u0 - h)) / (2 * h)
    assert_allclose(fdu[4], Ju[2, 0], rtol=1e-7)
    # at the equilibrium the full A equals finite differences
    fd0 = np.column_stack([(nm5.rhs(0, h * ei, [0]) - nm5.rhs(0, -h * ei, [0])) / (2 * h)
                           for ei in np.eye(5)])
    assert_allclose(lin5.A, fd0, rtol=1e-6, atol=1e-6)


def test_linearization_matrices_are_energy_hessians():
    """M0 = ∂²T/∂q̇∂q̇|0, K0 = ∂²V/∂q∂q|0 (Gans Eq. 3.47), double pendulum."""
    s = planar_chain(masses=[1.0, 2.0], lengths=[2.0, 1.0], g=1.0, com=[1, 1],
                     reference="down", actuated=())
    lin = s.numeric().linearize(np.zeros(4))
    qd = [c.diff(t) for c in s.coordinates]
    H_T = sp.hessian(s.T, qd)
    H_V = sp.hessian(s.V, list(s.coordinates))
    z = {c: 0 for c in s.coordinates}
    assert_allclose(lin.M0, np.array(H_T.subs(z), dtype=float), rtol=1e-12)
    assert_allclose(lin.K0, np.array(H_V.subs(z), dtype=float), rtol=1e-12, atol=1e-14)


def test_double_pendulum_modes_and_ex_6_10():
    """All parameters 1: s² = −(2 ∓ √2), modes [1, √2], [1, −√2]; periods 8.2094 and 3.4004
    (printed 11.6098/4.8089 are wrong). Ex. 6.10: ±2.03407j, ±0.602114j (printed −2.3407j)."""
    s = planar_chain(masses=[1, 1], lengths=[1, 1], g=1, com=[1, 1], reference="down",
                     actuated=())
    r = modal_analysis(s.numeric().linearize(np.zeros(4)).to_mck())
    assert_allclose(r.omega**2, [2 - np.sqrt(2), 2 + np.sqrt(2)], rtol=1e-12)
    assert_allclose(r.modes[1] / r.modes[0], [np.sqrt(2), -np.sqrt(2)], rtol=1e-12)
    assert_allclose(2 * np.pi / r.omega, [8.2094, 3.4004], rtol=2e-5)
    s2 = planar_chain(masses=[1, 2], lengths=[2, 1], g=1, com=[1, 1], reference="down",
                      actuated=[0])
    lam = np.linalg.eigvals(s2.numeric().linearize(np.zeros(4), [0]).A)
    assert_allclose(np.sort(lam.imag[lam.imag > 0]), [0.602114, 2.03407], rtol=3e-6)
    assert_allclose(lam.real, 0, atol=1e-12)


def test_triple_pendulum():
    """ω'⁶ − 9ω'⁴ + 18ω'² − 6 = 0 → 0.644806, 1.51469, 2.50798 and the three modes (✓)."""
    s = planar_chain(masses=[1] * 3, lengths=[1] * 3, g=1, com=[1] * 3, reference="down",
                     actuated=())
    r = modal_analysis(s.numeric().linearize(np.zeros(6)).to_mck())
    roots = np.sqrt(np.sort(np.roots([1, -9, 18, -6]).real))
    assert_allclose(r.omega, roots, rtol=1e-12)
    assert_allclose(r.omega, [0.644806, 1.51469, 2.50798], rtol=3e-6)
    shapes = r.modes / r.modes[0]
    assert_allclose(shapes.T, [[1, 1.29211, 1.63122], [1, 0.35286, -2.39812],
                               [1, -1.64497, 0.766897]], rtol=5e-6)


def test_three_link_chain_mass_matrix_and_gravity():
    """gans-cases.md: M in units of ml²: 7/3, 4/3, 1/3, (3/2)cos(θ1−θ2), ½cos(θ1−θ3),
    ½cos(θ2−θ3); gravity (5/2, 3/2, 1/2)·mgl cosθi (Eq. 11.33)."""
    m, l, g = sp.symbols("m l g", positive=True)
    s = planar_chain(masses=[m] * 3, lengths=[l] * 3, g=g)
    a, b, c = s.coordinates
    ref = sp.Matrix([[sp.Rational(7, 3), sp.Rational(3, 2) * sp.cos(a - b), sp.cos(a - c) / 2],
                     [sp.Rational(3, 2) * sp.cos(a - b), sp.Rational(4, 3), sp.cos(b - c) / 2],
                     [sp.cos(a - c) / 2, sp.cos(b - c) / 2, sp.Rational(1, 3)]]) * m * l**2
    assert sp.simplify(s.mass_matrix - ref) == sp.zeros(3, 3)
    grav = sp.Matrix([sp.Rational(5, 2) * sp.cos(a), sp.Rational(3, 2) * sp.cos(b),
                      sp.cos(c) / 2]) * m * g * l
    rest = {q.diff(t): 0 for q in s.coordinates}
    rest.update({u: 0 for u in s.inputs})
    assert sp.simplify(-s.forcing.subs(rest) - grav) == sp.zeros(3, 1)


def test_overhead_crane_free_vibration_closed_form():
    """ω = √((1 + m/M) g/l); Fig. 3.11 (M = 10m, l = 0.5) → 4.646 rad/s."""
    y, th = dynamicsymbols("y theta")
    Mc, m, l = 10.0, 1.0, 0.5
    T = (Mc + m) * y.diff(t) ** 2 / 2 + m * l * sp.cos(th) * y.diff(t) * th.diff(t) \
        + m * l**2 * th.diff(t) ** 2 / 2
    s = derive_equations(T=T, V=-m * G * l * sp.cos(th), coordinates=[y, th])
    r = modal_analysis(s.numeric().linearize(np.zeros(4)).to_mck())
    assert r.rigid[0] and r.omega[0] == 0
    assert_allclose(r.omega[1], np.sqrt((1 + m / Mc) * G / l), rtol=1e-12)
    assert_allclose(r.omega[1], 4.646, rtol=1e-4)


def test_magnetic_suspension_equilibrium_ex_3_16():
    """m = Cn = R = 1, L = 0.01, n = 4, z0 = −0.5: i0 = e0 = 0.7830, eigenvalues ±8.859, −100."""
    z, i = dynamicsymbols("z i")
    e, Fm = sp.symbols("e F_m")
    m, C, n, L, R = 1.0, 1.0, 4, 0.01, 1.0
    s = derive_equations(T=m * z.diff(t) ** 2 / 2, V=m * G * z, work_rate=Fm * z.diff(t),
                         forces={Fm: C * i**2 / z**n}, coordinates=[z], inputs=[e],
                         extra_states={i: (e - R * i) / L})
    nm = s.numeric()
    eq = nm.equilibrium(fixed={"z": -0.5}, unknowns=["e"], guess={"i": 1.0, "e": 1.0})
    i0 = np.sqrt(m * G * 0.5**n / C)
    assert_allclose(eq.x[2], i0, rtol=1e-12)
    assert_allclose([eq.x[2], eq.u[0]], [0.7830, 0.7830], rtol=5e-5)
    lin = nm.linearize(eq.x, eq.u)
    lam = np.sort(np.linalg.eigvals(lin.A).real)
    assert_allclose(lam, [-100, -np.sqrt(n * G / 0.5), np.sqrt(n * G / 0.5)], rtol=1e-10)
    assert_allclose(lam[1:], [-8.859, 8.859], rtol=5e-5)


def test_errors_are_clear():
    x, yq = dynamicsymbols("x yq")
    m, k, f = sp.symbols("m k f")
    with pytest.raises(InputError, match="'yq' does not appear"):
        derive_equations(T=m * x.diff(t) ** 2 / 2, V=k * x**2 / 2, coordinates=[x, yq])
    with pytest.raises(InputError, match="not a function of time"):
        derive_equations(T=m * x.diff(t) ** 2 / 2, coordinates=[sp.Symbol("x")])
    with pytest.raises(ModelError, match="mass matrix is singular"):
        derive_equations(T=m * x.diff(t) ** 2 / 2, V=k * (x - yq) ** 2, coordinates=[x, yq])
    with pytest.raises(InputError, match="linear in the rates"):
        derive_equations(T=m * x.diff(t) ** 2 / 2, work_rate=f * x.diff(t) ** 2,
                         coordinates=[x], inputs=[f])
    with pytest.raises(InputError, match="does not appear in the equations"):
        derive_equations(T=m * x.diff(t) ** 2 / 2, coordinates=[x], inputs=[f])
    s = derive_equations(T=m * x.diff(t) ** 2 / 2, V=k * x**2 / 2, coordinates=[x])
    with pytest.raises(InputError, match="missing value"):
        s.numeric({"m": 1.0})
    with pytest.raises(InputError, match="unknown parameter"):
        s.numeric({"m": 1.0, "k": 1.0, "kk": 2})
    with pytest.raises(InputError, match="not an equilibrium"):
        s.numeric({"m": 1.0, "k": 1.0}).linearize([0.5, 0.0])


def test_equilibrium_that_does_not_exist():
    """A pendulum (m = l = g = 1) with a constant torque 2 > mgl has no equilibrium."""
    s = planar_chain(masses=[1], lengths=[1], g=1, com=[1], reference="down")
    nm = s.numeric()
    with pytest.raises(InputError, match="no equilibrium exists"):
        nm.equilibrium(u=[2.0])
    eq = nm.equilibrium(u=[0.5], guess={"theta1": 0.3})
    assert_allclose(np.sin(eq.x[0]), 0.5, rtol=1e-12)


def test_dc_motor_rotomag_and_stall_round_trip():
    """gans-cases.md S1: Rotomag 180 V, 1500 rpm, 1500 W, 11 A → e_b = 136.4 V, K = 0.868,
    R = 3.97 Ω, no-load 207 rad/s (✓)."""
    mtr = DCMotor.from_nameplate(voltage=180, speed=1500 * RPM, power=1500, current=11)
    assert_allclose(mtr.K * 1500 * RPM, 136.4, rtol=3e-4)
    assert_allclose([mtr.K, mtr.R, mtr.no_load_speed(180)], [0.868, 3.97, 207], rtol=2e-3)
    back = DCMotor.from_no_load_and_stall(voltage=180, no_load_speed=mtr.no_load_speed(180),
                                          stall_torque=mtr.stall_torque(180))
    assert_allclose([back.K, back.R], [mtr.K, mtr.R], rtol=1e-12)
    # Eq. 3.30 at the rated point gives the rated torque P/ω
    assert_allclose(mtr.torque(180, 1500 * RPM), 1500 / (1500 * RPM), rtol=1e-12)
    with pytest.raises(InputError):
        DCMotor(K=-1, R=1)
    with pytest.raises(InputError, match="back emf"):
        DCMotor.from_nameplate(voltage=100, speed=100, power=5000, current=10)
