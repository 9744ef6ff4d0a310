r"""Baselines simulated on the same plants and reported with the same metrics.

* Computed torque / PD per axis (thesis eq. 3.11, 5.15-5.16):
  :math:`f = K_p (x_d - x) + K_d(\dot x_d - \dot x)`, saturated at the actuator limit.
  Chapter III: gains for a 1 s settling time with :math:`\zeta = 1`
  (:math:`\omega_n = 4/(\zeta t_s)`), bang-coast-bang references with
  :math:`|\dot X| \le 0.75` and one acceleration chosen so that the slower axis ends at
  ``t_slew`` (38.1 s); the PD acts on the rigid coordinates and the forces drive the
  flexible model too (thesis Sec. III.D, eq. 3.12). Chapter V:
  :math:`K_p = \omega_n^2 [M_{11}(\theta_2); I_{2yy}]`, :math:`K_d = 2\zeta\omega_n[\cdot]`,
  :math:`\omega_n = 0.6`, references bang-coast-bang over 20 s (thirds), on the
  nonlinear elastic-joint model.
* Input shaping (ZV, ZVD, EI; Singer & Seering 1990, Singh & Vadali 1994) of the
  rigid-body time-optimal command, one shaper per flexible mode convolved; the
  rigid target is pre-compensated for the shaper delay so the shaped command still
  reaches it (nonzero end velocities of P1).

Metrics: maneuver time, peak deflection during the slew, residual (spillover) after
it, peak torque -- as :class:`BaselineResult`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.slew.analytic import double_integrator_time

__all__ = ["BaselineResult", "shaper", "computed_torque_3dof", "input_shaping_3dof",
           "computed_torque_dgm"]


@dataclass(frozen=True, eq=False)
class BaselineResult:
    """A simulated baseline maneuver (arrays sampled on ``t``)."""

    name: str
    maneuver_time: float
    peak_deflection: float
    spillover: float
    peak_torque: float
    final_error: float
    t: np.ndarray
    states: np.ndarray
    controls: np.ndarray

    def to_dict(self) -> dict:
        return {"name": self.name, "maneuver_time": self.maneuver_time,
                "peak_deflection": self.peak_deflection, "spillover": self.spillover,
                "peak_torque": self.peak_torque, "final_error": self.final_error}


def shaper(kind: str, *, omega: float, zeta: float, V: float = 0.05):
    """Impulse amplitudes and times ``(A, t)`` of a ZV, ZVD or EI shaper for one mode.

    ZV: :math:`A = [1, K]/(1+K)`, :math:`t = [0, T_d/2]`, :math:`K = e^{-\\zeta\\pi/\\sqrt{1-\\zeta^2}}`;
    ZVD: :math:`[1, 2K, K^2]/(1+K)^2` at :math:`[0, T_d/2, T_d]`; EI (vibration limit
    ``V``): :math:`[(1+V)/4, (1-V)/2, (1+V)/4]` at :math:`[0, T_d/2, T_d]`.
    """
    wd = omega * np.sqrt(1 - zeta ** 2)
    Td = 2 * np.pi / wd
    K = np.exp(-zeta * np.pi / np.sqrt(1 - zeta ** 2))
    if kind == "ZV":
        return np.array([1, K]) / (1 + K), np.array([0, Td / 2])
    if kind == "ZVD":
        return np.array([1, 2 * K, K ** 2]) / (1 + K) ** 2, np.array([0, Td / 2, Td])
    if kind == "EI":
        return np.array([(1 + V) / 4, (1 - V) / 2, (1 + V) / 4]), np.array([0, Td / 2, Td])
    raise ValueError(f"unknown shaper {kind!r}; expected ZV, ZVD or EI")


def _convolve(shapers):
    A, t = np.array([1.0]), np.array([0.0])
    for a2, t2 in shapers:
        A = np.outer(A, a2).ravel()
        t = np.add.outer(t, t2).ravel()
    order = np.argsort(t)
    return A[order], t[order]


def _simulate_linear(dyn, x0, u_of_t, t):
    """Exact ZOH simulation on the fine grid ``t`` (control sampled at midpoints)."""
    X = np.zeros((dyn.n_states, t.size))
    X[:, 0] = x0
    h = t[1] - t[0]
    Ad, Bd = dyn.step(h)
    U = u_of_t(t[:-1] + h / 2)
    for i in range(t.size - 1):
        X[:, i + 1] = Ad @ X[:, i] + Bd @ U[:, i]
    return X, np.hstack([U, U[:, -1:]])


def _metrics(name, dyn, t, X, U, t_end, x_target_err):
    D = dyn.group(dyn.deflection) @ X
    during = t <= t_end + 1e-9
    return BaselineResult(name=name, maneuver_time=float(t_end),
                          peak_deflection=float(np.max(np.abs(D[:, during]))),
                          spillover=float(np.max(np.abs(D[:, ~during]))) if np.any(~during) else 0.0,
                          peak_torque=float(np.max(np.abs(U))), final_error=float(x_target_err),
                          t=t, states=X, controls=U)


_Y0 = np.array([0.0, -10.0, 5.0, 0.0, 0.0, 0.1])
_YF = np.array([0.0, 15.0, -15.0, 0.0, 0.1, 0.0])


def computed_torque_3dof(*, dynamics, t_slew: float = 38.1, y0=_Y0, yf=_YF,
                         f_max: float = 1.5, v_max: float = 0.75, settling: float = 1.0,
                         dt: float = 0.005):
    """Chapter III computed-torque slew of the 3-DOF slew model (see module docstring).

    ``dynamics`` is the physical 3-DOF slew model
    (:func:`flexdyn.cases.wojdakowski.slew_model` with ``modal=False``).
    """
    from scipy.optimize import brentq

    dyn = dynamics
    y0, yf = np.asarray(y0, float), np.asarray(yf, float)

    def profiles(a):
        return [double_integrator_time(x0=y0[i], v0=y0[3 + i], xf=yf[i], vf=yf[3 + i], a=a,
                                       v_max=v_max) for i in (1, 2)]

    a_ref = brentq(lambda a: max(p.t_final for p in profiles(a)) - t_slew, 1e-3, f_max)
    profs = profiles(a_ref)
    wn = 4.0 / settling
    Kp, Kd = wn ** 2, 2 * wn
    t = np.arange(0.0, 2 * t_slew + dt / 2, dt)

    def ref(i, tt):
        p = profs[i]
        acc = p.control(np.minimum(tt, p.t_final))
        acc = np.where(tt > p.t_final, 0.0, acc)
        # integrate the piecewise-constant acceleration analytically on the grid
        v = y0[4 + i] + np.concatenate([[0.0], np.cumsum(acc[:-1] * np.diff(tt))])
        x = y0[1 + i] + np.concatenate([[0.0], np.cumsum(0.5 * (v[:-1] + v[1:]) * np.diff(tt))])
        return x, v

    refs = [ref(i, t) for i in range(2)]
    X = np.zeros((dyn.n_states, t.size))
    X[:3, 0], X[3:6, 0] = y0[:3], y0[3:]
    U = np.zeros((2, t.size))
    Ad, Bd = dyn.step(dt)
    for k in range(t.size - 1):
        for i in range(2):
            xd, vd = refs[i][0][k], refs[i][1][k]
            U[i, k] = np.clip(Kp * (xd - X[1 + i, k]) + Kd * (vd - X[4 + i, k]), -f_max, f_max)
        X[:, k + 1] = Ad @ X[:, k] + Bd @ U[:, k]
    U[:, -1] = U[:, -2]
    k_end = int(round(t_slew / dt))
    err = max(abs(X[1, k_end] - yf[1]), abs(X[2, k_end] - yf[2]))
    return _metrics("computed torque", dyn, t, X, U, t_slew, err)


def input_shaping_3dof(*, dynamics, omega, zeta, kind: str = "ZV", y0=_Y0, yf=_YF,
                       f_max: float = 1.5, v_max: float = 0.75, dt: float = 0.005):
    """Rigid time-optimal command per axis, shaped for the modes ``(omega, zeta)``.

    ``dynamics`` is the physical 3-DOF slew model and ``omega, zeta`` its flexible modes
    (:func:`flexdyn.cases.wojdakowski.three_dof_modes`).
    """
    dyn = dynamics
    A, ts = _convolve([shaper(kind, omega=w, zeta=z) for w, z in zip(omega, zeta)])
    delay = float(ts[-1])
    tbar = float(np.sum(A * ts))
    y0, yf = np.asarray(y0, float), np.asarray(yf, float)
    profs = []
    for i in (1, 2):
        x_adj = yf[i] - yf[3 + i] * (delay - tbar) - y0[3 + i] * tbar
        profs.append(double_integrator_time(x0=y0[i], v0=y0[3 + i], xf=x_adj, vf=yf[3 + i],
                                            a=f_max, v_max=v_max))
    T = max(p.t_final for p in profs)
    # each axis's command padded to T (coast after its own end), then shaped
    t_end = T + delay

    def u_of_t(tt):
        out = np.zeros((2, tt.size))
        for i, p in enumerate(profs):
            for a_, s_ in zip(A, ts):
                tau = tt - s_
                out[i] += a_ * np.where((tau >= 0) & (tau <= p.t_final), p.control(tau), 0.0)
        return out

    breaks = {0.0, 2 * t_end}
    for p in profs:
        for s_ in ts:
            breaks.update(s_ + b for b in (0.0, p.t1, p.t1 + p.tc, p.t_final))
    nodes = np.array(sorted(b for b in breaks if b <= 2 * t_end))
    nodes = nodes[np.concatenate([[True], np.diff(nodes) > 1e-12])]
    mids = 0.5 * (nodes[:-1] + nodes[1:])
    x0 = np.zeros(dyn.n_states)
    x0[:3], x0[3:6] = y0[:3], y0[3:]
    from flexdyn.slew.verify import propagate

    Useg = u_of_t(mids)
    t, X = propagate(dyn, x0=x0, t_nodes=nodes, U=Useg, substeps=4)
    U = u_of_t(np.minimum(t, 2 * t_end))
    k_end = int(np.argmin(np.abs(t - t_end)))
    t_end = float(t[k_end])
    err = max(abs(X[1, k_end] - yf[1]), abs(X[2, k_end] - yf[2]),
              abs(X[4, k_end] - yf[4]), abs(X[5, k_end] - yf[5]))
    return _metrics(f"input shaping ({kind})", dyn, t, X, U, t_end, err)


def computed_torque_dgm(*, t_slew: float = 20.0, wn: float = 0.6, zeta: float = 1.0,
                        tau_max: float = 1.5, rotor_feedback: bool = False, dt: float = 0.002):
    """Chapter V computed torque on the nonlinear elastic DGM (eqs. 5.15-5.17)."""
    from flexdyn.slew.gimbal import dgm_elastic

    dyn = dgm_elastic()
    deg = np.pi / 180
    th0, thf = np.array([40 * deg, 20 * deg]), np.array([0.0, 40 * deg])
    D = thf - th0
    a = D / (2 * (t_slew / 3) ** 2)  # thirds: accelerate, coast, decelerate
    t = np.arange(0.0, 2 * t_slew + dt / 2, dt)

    def ref(tt):
        T1 = t_slew / 3
        acc = np.where(tt < T1, 1.0, np.where(tt < 2 * T1, 0.0, np.where(tt < t_slew, -1.0, 0.0)))
        v = np.concatenate([[0.0], np.cumsum(acc[:-1] * np.diff(tt))])
        x = np.concatenate([[0.0], np.cumsum(0.5 * (v[:-1] + v[1:]) * np.diff(tt))])
        return x, v

    xs, vs = ref(t)
    f = dyn.casadi_function()
    y = np.concatenate([th0, [0, 0], th0, [0, 0]])
    Y = np.zeros((8, t.size))
    U = np.zeros((2, t.size))
    Y[:, 0] = y
    for k in range(t.size - 1):
        thd = th0 + a * xs[k]
        wd = a * vs[k]
        m11 = 6 + 2 * np.sin(y[1]) ** 2 + 4 * np.cos(y[1]) ** 2
        inert = np.array([m11, 2.0])
        pos, vel = (y[4:6], y[6:8]) if rotor_feedback else (y[0:2], y[2:4])
        u = np.clip(wn ** 2 * inert * (thd - pos) + 2 * zeta * wn * inert * (wd - vel),
                    -tau_max, tau_max)
        U[:, k] = u
        # classical RK4 step (dt = 2 ms, smooth closed loop)
        k1 = np.asarray(f(y, u)).ravel()
        k2 = np.asarray(f(y + dt / 2 * k1, u)).ravel()
        k3 = np.asarray(f(y + dt / 2 * k2, u)).ravel()
        k4 = np.asarray(f(y + dt * k3, u)).ravel()
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        Y[:, k + 1] = y
    U[:, -1] = U[:, -2]
    k_end = int(round(t_slew / dt))
    err = float(np.max(np.abs(Y[0:2, k_end] - thf)))
    return _metrics("computed torque" + (" (rotor feedback)" if rotor_feedback else ""),
                    dyn, t, Y, U, t_slew, err)
