r"""Closed-form minimum-time references (for tests, benchmarks and rigid-body commands).

* :func:`double_integrator_time` -- :math:`\ddot x = u`, :math:`|u| \le a`,
  :math:`|\dot x| \le v_{max}`, from :math:`(x_0, v_0)` to :math:`(x_f, v_f)`:
  bang-(coast)-bang with peak velocity :math:`v_p`,
  :math:`D = (2v_p^2 - v_0^2 - v_f^2)/(2a) + v_p t_c` (rest-to-rest without a velocity
  bound: :math:`t_f = 2\sqrt{D/a}`).
* :func:`two_mass_bang_bang` -- two masses coupled by a spring, force on mass 1,
  rest-to-rest move ``d``: the time-optimal control is bang-bang, antisymmetric about
  :math:`t_f/2` with switches at :math:`\tau_1, t_f/2, t_f - \tau_1`. With
  :math:`h = t_f/2`, :math:`a = h - \tau_1`, :math:`M = m_1 + m_2`,
  :math:`\omega^2 = k (1/m_1 + 1/m_2)`, the switching equations are

  .. math:: 1 - 2\cos\omega a + \cos\omega h = 0, \qquad
            u_{max} (h^2 - 2a^2) / M = d

  (rigid-mode displacement and zero residual flexible motion; e.g. Singh & Vadali
  1994; the problem is the YAML example of issue 6 without its path constraint).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DoubleIntegratorProfile", "double_integrator_time", "two_mass_bang_bang",
           "jerk_limited_time", "two_mass_deflection_limited",
           "TwoMassSolution"]


@dataclass(frozen=True)
class DoubleIntegratorProfile:
    """Bang-coast-bang profile: accelerate ``t1`` s at ``s1*a``, coast ``tc``, ``t3`` at ``s3*a``."""

    t_final: float
    t1: float
    tc: float
    t3: float
    v_peak: float
    a: float
    sign1: float
    sign3: float

    def control(self, t: np.ndarray) -> np.ndarray:
        """The optimal acceleration at times ``t``."""
        t = np.asarray(t, dtype=float)
        return np.where(t < self.t1, self.sign1 * self.a,
                        np.where(t < self.t1 + self.tc, 0.0,
                                 np.where(t <= self.t_final, self.sign3 * self.a, 0.0)))


def double_integrator_time(*, x0: float, v0: float, xf: float, vf: float, a: float,
                           v_max: float = np.inf) -> DoubleIntegratorProfile:
    """Minimum time of the double integrator (see module docstring); ``|v0|, |vf| <= v_max``."""
    if a <= 0 or v_max <= 0:
        raise ValueError("a and v_max must be positive")
    if abs(v0) > v_max or abs(vf) > v_max:
        raise ValueError("|v0| and |vf| must not exceed v_max")
    D = xf - x0
    best = None
    for s in (1.0, -1.0):
        # peak (s=+1) or trough (s=-1) profile with s*vp >= s*max(v0, vf) (reflected)
        w0, wf, Dd = s * v0, s * vf, s * D
        vmin = max(w0, wf)
        d0 = (2 * vmin ** 2 - w0 ** 2 - wf ** 2) / (2 * a)
        if Dd < d0 - 1e-15:
            continue
        vp = np.sqrt((2 * a * Dd + w0 ** 2 + wf ** 2) / 2)
        tc = 0.0
        if vp > v_max:
            vp = v_max
            tc = (Dd - (2 * vp ** 2 - w0 ** 2 - wf ** 2) / (2 * a)) / vp
        t1, t3 = (vp - w0) / a, (vp - wf) / a
        prof = DoubleIntegratorProfile(t_final=t1 + tc + t3, t1=t1, tc=tc, t3=t3,
                                       v_peak=s * vp, a=a, sign1=s, sign3=-s)
        if best is None or prof.t_final < best.t_final:
            best = prof
    if best is None:  # pragma: no cover - one of the two profiles always exists
        raise ValueError("no bang-coast-bang profile")
    return best


@dataclass(frozen=True)
class TwoMassSolution:
    """Switching times of the two-mass rest-to-rest bang-bang solution."""

    t_final: float
    switches: tuple[float, float, float]


def two_mass_bang_bang(*, d: float, m1: float = 1.0, m2: float = 1.0, k: float = 1.0,
                       u_max: float = 1.0) -> TwoMassSolution:
    """Solve the switching equations of the module docstring (smallest root)."""
    from scipy.optimize import brentq

    M = m1 + m2
    w = np.sqrt(k * (1 / m1 + 1 / m2))

    def a_of(h):
        return np.arccos(np.clip((1 + np.cos(w * h)) / 2, -1, 1)) / w

    def g(h):
        a = a_of(h)
        return u_max * (h ** 2 - 2 * a ** 2) / M - d

    h_rigid = np.sqrt(d * M / u_max)
    grid = np.linspace(1e-6, h_rigid + 2 * np.pi / w + 1e-3, 4000)
    vals = np.array([g(h) for h in grid])
    idx = np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0]
    if idx.size == 0:  # pragma: no cover
        raise ValueError("no root of the switching equations")
    h = brentq(g, grid[idx[0]], grid[idx[0] + 1], xtol=1e-15, rtol=1e-15)
    a = a_of(h)
    tau1 = h - a
    return TwoMassSolution(t_final=2 * h, switches=(tau1, h, 2 * h - tau1))


def jerk_limited_time(*, d: float, a_max: float, j_max: float) -> float:
    r"""Minimum rest-to-rest time of :math:`\ddot x = u`, :math:`|u| \le a`, :math:`|\dot u| \le j`, ``u(0) = u(t_f) = 0``.

    Bang-bang rate (jerk) profile. With :math:`r = a/j`: if
    :math:`d \le 2a^3/j^2` the acceleration limit is never reached and
    :math:`t_f = (32 d/j)^{1/3}` (switches at :math:`t_f/4, 3t_f/4`); otherwise
    the acceleration is held for :math:`t_h = (-3r + \sqrt{r^2 + 4d/a})/2` twice and
    :math:`t_f = 4r + 2t_h` (from :math:`d/2 = a(t_h^2/2 + 3rt_h/2 + r^2)`).
    """
    if d <= 0 or a_max <= 0 or j_max <= 0:
        raise ValueError("d, a_max and j_max must be positive")
    if d <= 2 * a_max ** 3 / j_max ** 2:
        return float((32 * d / j_max) ** (1 / 3))
    r = a_max / j_max
    th = (-3 * r + np.sqrt(r * r + 4 * d / a_max)) / 2
    return float(4 * r + 2 * th)


def two_mass_deflection_limited(*, d: float, limit: float, guess, m1: float = 1.0,
                                m2: float = 1.0, k: float = 1.0, u_max: float = 1.0):
    r"""Junction equations of the two-mass rest-to-rest move with :math:`|x_1 - x_2| \le L`.

    Arc structure (bang, bang, boundary, bang, bang, boundary, bang, bang):
    ``[+u, -u, +u_b, -u, +u, -u_b, +u, -u]`` with the boundary-arc control
    :math:`u_b = k(1 + m_1/m_2) L` that holds :math:`x_1 - x_2 = \pm L`. Eight
    durations solve eight equations by Newton (exact matrix-exponential propagation):
    tangential entry :math:`x_1 - x_2 = L`, :math:`\dot x_1 - \dot x_2 = 0` at the end
    of the second arc, the same at :math:`-L` at the end of the fifth, and the final
    rest state at ``d``. Independent of any NLP transcription; ``guess`` (8 durations)
    selects the root. Returns the durations (``t_f`` is their sum).
    """
    from scipy.optimize import fsolve

    from flexdyn.slew.dynamics import mck_dynamics

    dyn = mck_dynamics(M=np.diag([m1, m2]), C=np.zeros((2, 2)), K=[[k, -k], [-k, k]],
                       B=[[1.0], [0.0]])
    ub = k * (1 + m1 / m2) * limit
    levels = [u_max, -u_max, ub, -u_max, u_max, -ub, u_max, -u_max]

    def run(tau):
        x = np.zeros(4)
        out = []
        for h, u in zip(tau, levels):
            Ad, Bd = dyn.step(float(h))
            x = Ad @ x + Bd @ np.array([u])
            out.append(x.copy())
        return out

    def eqs(tau):
        s = run(np.abs(tau))
        return [s[1][0] - s[1][1] - limit, s[1][2] - s[1][3],
                s[4][0] - s[4][1] + limit, s[4][2] - s[4][3],
                s[7][0] - d, s[7][1] - d, s[7][2], s[7][3]]

    tau, info, ier, msg = fsolve(eqs, np.asarray(guess, float), xtol=1e-14, full_output=True)
    if ier != 1 or np.max(np.abs(eqs(tau))) > 1e-10:  # pragma: no cover
        raise ValueError(f"junction equations not solved: {msg}")
    return np.abs(tau)
