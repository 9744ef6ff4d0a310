"""A stiff arm must solve like a soft one (a false "infeasible" verdict, fixslew).

The arm: a motor joint to ground at the pin (its PD removed: the input is the motor
torque, |u| <= 2), a uniform Euler-Bernoulli beam (EI, rhoA = 1, L = 1) and a tip point
mass M_t = 0.5; a rest-to-rest slew of the joint angle by 0.5 rad on the rigid mode and
one flexible mode. With EI = 5000 the mode (801 rad/s) does ~116 cycles during the slew;
on the former 60-interval first mesh each interval spanned two periods and IPOPT called
the problem infeasible ("'final hub' violated by 0.0195").

Independent reference (no flexdyn code). Modes: w = a sin bx + c cos bx + d sinh bx +
e cosh bx with w(0) = 0, no moment at the pin (hub inertia 0: EI w''(0) + J_h omega^2
w'(0) = 0 with J_h = 0), w''(L) = 0 and the tip mass EI w'''(L) + M_t omega^2 w(L) = 0
(both from the virtual work of the beam, the hub and the mass); omega = b^2 sqrt(EI/rhoA).
Minimum time: the time-optimal control of the undamped rigid + one-mode system is
bang-bang, antisymmetric about t_f/2, with switches at t_1, t_f/2, t_f - t_1 (Singh,
Kokotovic & Skaar 1989; the same switching equations as test_chain.py). The rigid
displacement fixes t_1(t_f): (h - t_1)^2 = h^2/2 - theta J / (2 u_max), h = t_f/2,
J = rhoA L^3/3 + M_t L^2; the mode at rest needs int_0^h u(h + s) sin(omega s) ds = 0;
the minimum time is the smallest root above the rigid time 2 sqrt(theta J / u_max),
found in d = h - t_1 (t_f = 2 sqrt(2 (c + d^2)), c = theta J / (2 u_max), smooth and
increasing in d) on a grid of 1/200 of the mode's period, then brentq.
"""

import numpy as np
import pytest
from scipy.optimize import brentq

RHOA, L, M_TIP, THETA, U_MAX = 1.0, 1.0, 0.5, 0.5, 2.0
J = RHOA * L ** 3 / 3 + M_TIP * L ** 2


def _first_frequency(EI):
    def det(x):
        b = x / L
        k = M_TIP * b / RHOA
        s, c, sh, ch = np.sin(x), np.cos(x), np.sinh(x), np.cosh(x)
        # unknowns (a, d, e) after c = -e (w(0) = 0); rows: w''(0) = 0, w''(L) = 0, tip mass
        M = np.array([[0.0, 0.0, 2.0],
                      [-s, sh, ch + c],
                      [-c + k * s, ch + k * sh, sh - s + k * (ch - c)]])
        return np.linalg.det(M) / ch ** 2
    grid = np.linspace(0.3, 8.0, 4000)
    vals = [det(x) for x in grid]
    x = next(brentq(det, a, b, xtol=1e-15) for a, b, fa, fb in
             zip(grid[:-1], grid[1:], vals[:-1], vals[1:]) if fa * fb < 0)
    return (x / L) ** 2 * np.sqrt(EI / RHOA)


def _reference_time(omega):
    c = THETA * J / (2 * U_MAX)

    def tf_of(d):            # d = h - t_1 (the rigid displacement gives h^2 = 2 (c + d^2))
        return 2 * np.sqrt(2 * (c + d * d))

    def residual(d):         # omega * int_0^h u(h + s) sin(omega s) ds, u(h + s) = -u(h - s)
        h = tf_of(d) / 2
        a = h - d
        return sum(-sg * (np.cos(omega * (h - hi)) - np.cos(omega * (h - lo)))
                   for sg, lo, hi in ((1.0, 0.0, a), (-1.0, a, h)))

    # t_f grows with d and dt_f/dd <= 2: a d-step of 1/200 period resolves every root
    step = 2 * np.pi / omega / 200
    grid = step * np.arange(1, int(0.5 * np.sqrt(c) / step))
    vals = np.array([residual(d) for d in grid])
    k = int(np.nonzero(vals[:-1] * vals[1:] < 0)[0][0])
    return tf_of(brentq(residual, grid[k], grid[k + 1], xtol=1e-16,
                        rtol=4 * np.finfo(float).eps))


def _problem(EI):
    from flexdyn.model.files import chain_from_dict
    from flexdyn.slew.chain import problem_from_chain

    ch = chain_from_dict({"boundary": {"left": "pinned", "right": "free"}, "elements": [
        {"type": "joint", "to": "ground", "controller": {"kp": 100.0, "kd": 10.0}},
        {"type": "beam", "length": L, "EI": EI, "mass_per_length": RHOA,
         "kelvin_voigt": 1e-4},
        {"type": "mass", "mass": M_TIP, "inertia": 0.0}]})
    return problem_from_chain(ch, input="joint", outputs={"hub": "joint"}, modes=1,
                              controls={"lower": [-U_MAX], "upper": [U_MAX]},
                              final={"rest": True, "outputs": {"hub": THETA}})


def test_reference_frequency_equation_and_rigid_limit():
    """The reference itself: omega / sqrt(EI) is one number, and the stiff arm's minimum
    time tends to the rigid bang-bang time from above (t_f - t_rigid ~ 6e-6 at EI = 5000)."""
    w50, w5k = _first_frequency(50.0), _first_frequency(5000.0)
    assert w5k / w50 == pytest.approx(10.0, rel=1e-12)
    t_rigid = 2 * np.sqrt(THETA * J / U_MAX)
    assert 0 < _reference_time(w5k) - t_rigid < _reference_time(w50) - t_rigid


@pytest.mark.parametrize("EI", [50.0, 5.0e3])
def test_stiff_and_soft_arm_minimum_time_match_the_switching_equations(EI):
    """EI = 5000 was reported infeasible while EI = 50 solved; both must give the minimum
    time of the switching equations to 1e-7 s (the design t_f; measured errors 3e-13 and
    3e-9 s; the stiff arm's t_f is only 5.9e-6 s above the rigid time, so 1e-7 tells the
    one-mode answer from the rigid one) and verify on the exact arm."""
    from flexdyn.slew.chain import solve_on_arm

    p = _problem(EI)
    omega = _first_frequency(EI)
    np.testing.assert_allclose(np.abs(p.arm.design.eigenvalues), [omega], rtol=1e-9)
    s = solve_on_arm(p)
    assert s.status.startswith("optimal")
    assert abs(s.t_final - _reference_time(omega)) <= 1e-7, (s.t_final, _reference_time(omega))
    assert s.verification.final_error_rel <= 1e-6
    assert not s.arm.spillover


def test_false_infeasibility_is_not_reported():
    """With the former first mesh (60 intervals, two periods of the mode each:
    ``intervals_per_period=0``) IPOPT calls the first solve infeasible; the convex
    fixed-time check finds a trajectory, the minimum-time solve restarts from it and ends
    at the switching equations' time (1e-7 s; measured 7e-9 s)."""
    from flexdyn.slew.solve import Collocation, solve

    p = _problem(5.0e3).with_changes(arm=None)
    s = solve(p, method=Collocation(intervals_per_period=0))
    steps = [h["step"] for h in s.history]
    assert steps[0].startswith("feasibility check at t_f = ") and \
        steps[1].startswith("uniform (from the fixed-time solve")
    assert s.history[0]["intervals"] == 60
    assert s.status.startswith("optimal")
    assert abs(s.t_final - _reference_time(_first_frequency(5.0e3))) <= 1e-7


def test_true_infeasibility_is_still_reported(double_integrator):
    """The confirmation must not hide a real verdict: the double integrator (distance 1,
    |u| <= 1: minimum time exactly 2, bang-bang) with t_f fixed at 1.95, above the
    minimum-energy bound 12^(1/4) = 1.861 so that only the NLP can tell; the convex
    fixed-time check is infeasible too, and the error names the bound and the minimum."""
    from flexdyn.errors import InfeasibleError
    from flexdyn.slew import TimeSpec, solve

    p = double_integrator().with_changes(time=TimeSpec(guess=1.95, lower=1.95, upper=1.95))
    with pytest.raises(InfeasibleError) as info:
        solve(p)
    assert info.value.message.startswith(
        "problem 'DI': the fixed final time 1.95 is below the minimum time 2 ")
