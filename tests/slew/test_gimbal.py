"""Fictitious-torque model against the nonlinear DGM for the same inputs (issue 6, item 7)."""

import numpy as np

from flexdyn.slew.gimbal import (dgm_elastic, dgm_modal_fictitious, dgm_modal_fictitious_eliminated,
                                 fictitious_torques, modal_to_physical)
from flexdyn.slew.verify import propagate


def _inputs(N=40, T=6.0):
    t = np.linspace(0, T, N + 1)
    mid = 0.5 * (t[:-1] + t[1:])
    U = np.vstack([1.5 * np.sign(np.sin(2 * np.pi * mid / T)), 1.2 * np.cos(mid)])
    return t, U


def _y0():
    d = np.pi / 180
    return np.array([40 * d, 20 * d, 0.1, -0.2, 40 * d, 20 * d, 0, 0])


def test_eliminated_fictitious_model_reproduces_nonlinear_dgm():
    t, U = _inputs()
    S = modal_to_physical()
    _, Yn = propagate(dgm_elastic(), x0=_y0(), t_nodes=t, U=U)
    _, Xm = propagate(dgm_modal_fictitious_eliminated(), x0=np.linalg.solve(S, _y0()), t_nodes=t, U=U)
    np.testing.assert_allclose(S @ Xm, Yn, atol=1e-8)


def test_linear_modal_model_with_recorded_fictitious_torques():
    # Nonlinear simulation -> tau_tilde(t) from eq. 5.20 -> the *linear* modal model (5.29)
    # driven by [tau_tilde, tau] follows the nonlinear trajectory (to the ZOH of tau_tilde).
    t, U = _inputs(N=30)
    sub = 64
    tt, Yn = propagate(dgm_elastic(), x0=_y0(), t_nodes=t, U=U, substeps=sub)
    f = dgm_elastic().casadi_function()
    idx = np.minimum(np.searchsorted(t, tt, side="right") - 1, len(t) - 2)
    acc = np.array([np.asarray(f(Yn[:, k], U[:, idx[k]])).ravel()[2] for k in range(tt.size)])
    tt1, tt2 = fictitious_torques(theta2=Yn[1], omega1=Yn[2], omega2=Yn[3], theta1_ddot=acc)
    # piecewise-constant fictitious torques on the fine grid (midpoint values)
    fine = tt
    mid = lambda v: 0.5 * (v[:-1] + v[1:])  # noqa: E731
    Uf = np.vstack([mid(tt1), mid(tt2), U[:, idx[:-1]]])
    S = modal_to_physical()
    _, Xl = propagate(dgm_modal_fictitious(), x0=np.linalg.solve(S, _y0()), t_nodes=fine,
                      U=Uf, substeps=1)
    err = np.max(np.abs(S @ Xl - Yn))
    assert err < 2e-4  # O(dt^2) from the midpoint hold of tau_tilde, dt = 0.003 s
    # and without the fictitious torques the linear model is clearly wrong
    Uz = Uf.copy()
    Uz[:2] = 0
    _, Xz = propagate(dgm_modal_fictitious(), x0=np.linalg.solve(S, _y0()), t_nodes=fine,
                      U=Uz, substeps=1)
    assert np.max(np.abs(S @ Xz - Yn)) > 100 * err
