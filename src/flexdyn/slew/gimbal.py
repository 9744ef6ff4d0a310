r"""Double-gimbal mechanism (DGM) models of Wojdakowski (2015), Ch. V.

Numbers: :math:`I_1 = diag(4,4,6)`, :math:`I_2 = diag(2,2,4)`, rotors diag(1,1,1),
``c = k = 1`` (thesis Sec. V.B). With :math:`s, c` the sine and cosine of
:math:`\theta_2` and :math:`M_{11} = 6 + 2 s^2 + 4 c^2`:

* rigid (eq. 5.1): :math:`M_{11}\ddot\theta_1 = \tau_1 + 4\dot\theta_1\dot\theta_2 sc`,
  :math:`2\ddot\theta_2 = \tau_2 - 2\dot\theta_1^2 sc`;
* elastic joints (eqs. 5.13-5.14, 5.19), state
  ``y = [th1, th2, w1, w2, ph1, ph2, dph1, dph2]``:
  :math:`M_{11}\ddot\theta_1 - 4\dot\theta_1\dot\theta_2 sc + (\dot\theta_1-\dot\phi_1) + (\theta_1-\phi_1) = 0`,
  :math:`2\ddot\theta_2 + 2\dot\theta_1^2 sc + (\dot\theta_2-\dot\phi_2) + (\theta_2-\phi_2) = 0`,
  :math:`\ddot\phi_i - (\dot\theta_i-\dot\phi_i) - (\theta_i-\phi_i) = \tau_i`;
* linearized (eq. 5.25): nonlinear terms dropped, :math:`M_{11} = 6`;
* fictitious-torque modal form (eqs. 5.20-5.30): ``M = diag(6,2,1,1)`` on
  ``[th1, th2, ph1, ph2]``, ``V = [[1,0,1,0],[0,1,0,1],[1,0,-6,0],[0,1,0,-2]]``,
  :math:`\bar M = diag(7,3,42,6)`, :math:`\bar C = \bar K = diag(0,0,49,9)`, state
  ``[q1..q4, dq1..dq4]``, controls ``[tt1, tt2, tau1, tau2]`` (fictitious then real)
  with the equality path constraints
  :math:`\tilde\tau_1 = 4\dot\theta_1\dot\theta_2 sc - (2s^2+4c^2)\ddot\theta_1`,
  :math:`\tilde\tau_2 = -2\dot\theta_1^2 sc` (the printed :math:`z_5` is
  :math:`\ddot\theta_1`, docs/slew.md); ``th1 - ph1 = 7 q3``, ``th2 - ph2 = 3 q4``.
"""

from __future__ import annotations

import numpy as np

from flexdyn.slew.dynamics import LinearDynamics, NonlinearDynamics
from flexdyn.slew.problem import NonlinearPathConstraint

__all__ = ["DGM_V", "DGM_MBAR", "DGM_CBAR", "dgm_rigid", "dgm_elastic", "dgm_linearized",
           "dgm_modal_fictitious", "fictitious_torques", "fictitious_constraint",
           "modal_to_physical", "dgm_modal_fictitious_eliminated"]

DGM_V = np.array([[1.0, 0, 1, 0], [0, 1, 0, 1], [1, 0, -6, 0], [0, 1, 0, -2]])
DGM_MBAR = np.diag([7.0, 3, 42, 6])
DGM_CBAR = np.diag([0.0, 0, 49, 9])

_E8 = np.eye(8)
_PHYS_GROUPS = {
    "theta": _E8[[0, 1]], "omega": _E8[[2, 3]], "phi": _E8[[4, 5]], "phidot": _E8[[6, 7]],
    "deflection": _E8[[0, 1]] - _E8[[4, 5]], "deflection_rate": _E8[[2, 3]] - _E8[[6, 7]],
}
_PHYS_NAMES = ("theta1", "theta2", "omega1", "omega2", "phi1", "phi2", "phidot1", "phidot2")
# SI units of the states [th, w, ph, dph] (and of the modal [q, dq]) and of the torques
_UNITS = {"state_units": ("rad",) * 2 + ("rad/s",) * 2 + ("rad",) * 2 + ("rad/s",) * 2,
          "control_units": ("N m", "N m")}
_MODAL_UNITS = {"state_units": ("rad",) * 4 + ("rad/s",) * 4}


def dgm_rigid() -> NonlinearDynamics:
    """Rigid DGM (eq. 5.1), state ``[th1, th2, w1, w2]``, controls ``[tau1, tau2]``."""
    import casadi as ca

    def f(x, u):
        s, c = ca.sin(x[1]), ca.cos(x[1])
        m11 = 6 + 2 * s ** 2 + 4 * c ** 2
        return ca.vertcat(x[2], x[3], (u[0] + 4 * x[2] * x[3] * s * c) / m11,
                          (u[1] - 2 * x[2] ** 2 * s * c) / 2)

    E = np.eye(4)
    return NonlinearDynamics(builder=f, n_states=4, n_controls=2,
                             state_names=("theta1", "theta2", "omega1", "omega2"),
                             control_names=("tau1", "tau2"),
                             groups={"theta": E[[0, 1]], "omega": E[[2, 3]]},
                             description="DGM rigid (eq. 5.1)",
                             state_units=("rad", "rad", "rad/s", "rad/s"),
                             control_units=("N m", "N m"))


def dgm_elastic() -> NonlinearDynamics:
    """DGM with elastic joints (eq. 5.19), state ``[th, w, ph, dph]``."""
    import casadi as ca

    def f(y, u):
        s, c = ca.sin(y[1]), ca.cos(y[1])
        return ca.vertcat(
            y[2], y[3],
            (4 * y[2] * y[3] * s * c - y[2] + y[6] - y[0] + y[4]) / (6 + 2 * s ** 2 + 4 * c ** 2),
            (-2 * y[2] ** 2 * s * c - y[3] + y[7] - y[1] + y[5]) / 2,
            y[6], y[7],
            u[0] + y[2] - y[6] + y[0] - y[4],
            u[1] + y[3] - y[7] + y[1] - y[5])

    return NonlinearDynamics(builder=f, n_states=8, n_controls=2, state_names=_PHYS_NAMES,
                             control_names=("tau1", "tau2"), groups=dict(_PHYS_GROUPS),
                             deflection="deflection",
                             flex_groups=("deflection", "deflection_rate"),
                             description="DGM elastic joints, nonlinear (eq. 5.19)", **_UNITS)


def dgm_linearized() -> LinearDynamics:
    """Linearized elastic DGM (eq. 5.25): nonlinear terms dropped, ``M11 = 6``."""
    A = np.zeros((8, 8))
    A[0, 2] = A[1, 3] = A[4, 6] = A[5, 7] = 1
    A[2, [2, 6, 0, 4]] = np.array([-1, 1, -1, 1]) / 6
    A[3, [3, 7, 1, 5]] = np.array([-1, 1, -1, 1]) / 2
    A[6, [2, 6, 0, 4]] = [1, -1, 1, -1]
    A[7, [3, 7, 1, 5]] = [1, -1, 1, -1]
    B = np.zeros((8, 2))
    B[6, 0] = B[7, 1] = 1
    return LinearDynamics(A=A, B=B, state_names=_PHYS_NAMES, control_names=("tau1", "tau2"),
                          groups=dict(_PHYS_GROUPS), deflection="deflection",
                          flex_groups=("deflection", "deflection_rate"),
                          description="DGM linearized (eq. 5.25)", **_UNITS)


def modal_to_physical() -> np.ndarray:
    """``S`` with ``y_phys = S @ [q, dq]`` (``y = [th, w, ph, dph]``)."""
    S = np.zeros((8, 8))
    V = DGM_V
    S[0:2, 0:4] = V[0:2]
    S[2:4, 4:8] = V[0:2]
    S[4:6, 0:4] = V[2:4]
    S[6:8, 4:8] = V[2:4]
    return S


def dgm_modal_fictitious() -> LinearDynamics:
    """Fixed modal model with fictitious torques as extra inputs (eqs. 5.29-5.30)."""
    Mi = np.linalg.inv(DGM_MBAR)
    A = np.block([[np.zeros((4, 4)), np.eye(4)], [-Mi @ DGM_CBAR, -Mi @ DGM_CBAR]])
    # generalized forces on [th1, th2, ph1, ph2] = [tt1, tt2, tau1, tau2]
    B = np.vstack([np.zeros((4, 4)), Mi @ DGM_V.T])
    S = modal_to_physical()
    groups = {name: G @ S for name, G in _PHYS_GROUPS.items()}
    E = np.eye(8)
    groups.update({"q": E[:4], "qdot": E[4:], "q_flex": E[[2, 3]], "qdot_flex": E[[6, 7]]})
    return LinearDynamics(A=A, B=B,
                          state_names=("q1", "q2", "q3", "q4", "dq1", "dq2", "dq3", "dq4"),
                          control_names=("tt1", "tt2", "tau1", "tau2"), groups=groups,
                          deflection="deflection", flex_groups=("q_flex", "qdot_flex"),
                          description="DGM modal + fictitious torques (eq. 5.30)",
                          control_units=("N m",) * 4, **_MODAL_UNITS)


def fictitious_torques(*, theta2, omega1, omega2, theta1_ddot):
    """The fictitious torques of eq. 5.20 (works on numpy arrays and casadi symbols)."""
    try:
        import casadi as ca

        sin, cos = (ca.sin, ca.cos) if isinstance(theta2, (ca.SX, ca.MX)) else (np.sin, np.cos)
    except ImportError:  # pragma: no cover
        sin, cos = np.sin, np.cos
    s, c = sin(theta2), cos(theta2)
    return (4 * omega1 * omega2 * s * c - (2 * s ** 2 + 4 * c ** 2) * theta1_ddot,
            -2 * omega1 ** 2 * s * c)


def fictitious_constraint() -> NonlinearPathConstraint:
    """Equality path constraints ``u_tilde = tau_tilde(state)`` of eq. 5.30."""
    import casadi as ca

    dyn = dgm_modal_fictitious()
    A, B = dyn.A, dyn.B
    S = modal_to_physical()

    def c(x, u):
        y = ca.mtimes(ca.DM(S), x)
        xdot = ca.mtimes(ca.DM(A), x) + ca.mtimes(ca.DM(B), u)
        th1dd = xdot[4] + xdot[6]  # theta1 = q1 + q3
        t1, t2 = fictitious_torques(theta2=y[1], omega1=y[2], omega2=y[3], theta1_ddot=th1dd)
        return ca.vertcat(u[0] - t1, u[1] - t2)

    return NonlinearPathConstraint(name="fictitious torques", builder=c, size=2,
                                   lower=[0.0, 0.0], upper=[0.0, 0.0])


def dgm_modal_fictitious_eliminated() -> NonlinearDynamics:
    r"""The fictitious-torque modal model with the equality path constraints solved exactly.

    The constraint of eq. 5.30 is linear in :math:`\tilde\tau_1`: with
    :math:`\ddot\theta_1 = \ddot q_1 + \ddot q_3 = \tilde\tau_1/6 - 7(\dot q_3 + q_3)/6`
    (from eq. 5.29) and :math:`g = 2s^2 + 4c^2`,

    .. math:: \tilde\tau_1 = \frac{4\dot\theta_1\dot\theta_2 sc + 7g(\dot q_3 + q_3)/6}{1 + g/6},
              \qquad \tilde\tau_2 = -2\dot\theta_1^2 sc,

    so the design model is the fixed linear modal model (eq. 5.29) driven by
    ``[tau_tilde(x, tau), tau]`` -- one nominal modal model, nonlinear effects carried
    by the fictitious torques (the thesis' Ch. V innovation), as an explicit ODE with
    the real torques ``[tau1, tau2]`` as the only controls.
    """
    import casadi as ca

    lin = dgm_modal_fictitious()
    A, B = ca.DM(lin.A), ca.DM(lin.B)
    S = ca.DM(modal_to_physical())

    def f(x, u):
        y = ca.mtimes(S, x)
        s, c = ca.sin(y[1]), ca.cos(y[1])
        g = 2 * s ** 2 + 4 * c ** 2
        tt1 = (4 * y[2] * y[3] * s * c + 7 * g * (x[6] + x[2]) / 6) / (1 + g / 6)
        tt2 = -2 * y[2] ** 2 * s * c
        return ca.mtimes(A, x) + ca.mtimes(B, ca.vertcat(tt1, tt2, u[0], u[1]))

    return NonlinearDynamics(builder=f, n_states=8, n_controls=2,
                             state_names=lin.state_names, control_names=("tau1", "tau2"),
                             groups=dict(lin.groups), deflection="deflection",
                             flex_groups=("q_flex", "qdot_flex"),
                             description="DGM modal + fictitious torques (eq. 5.30, "
                                         "constraints eliminated)",
                             control_units=("N m", "N m"), **_MODAL_UNITS)


def fictitious_torques_of(x: np.ndarray) -> np.ndarray:
    """Fictitious torques ``(2, P)`` along modal states ``x`` (``8 x P``) of the eliminated model."""
    y = modal_to_physical() @ x
    s, c = np.sin(y[1]), np.cos(y[1])
    g = 2 * s ** 2 + 4 * c ** 2
    tt1 = (4 * y[2] * y[3] * s * c + 7 * g * (x[6] + x[2]) / 6) / (1 + g / 6)
    return np.vstack([tt1, -2 * y[2] ** 2 * s * c])
