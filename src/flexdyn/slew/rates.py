r"""Control-rate bounds by state augmentation (exact for piecewise-linear controls).

A rate bound :math:`r_L \le \dot u \le r_U` (issue 6, item 1) is imposed by making the
controls states and their rates the new controls:

.. math::

    \frac{d}{dt}\begin{bmatrix} x \\ u \end{bmatrix}
    = \begin{bmatrix} f(x, u) \\ v \end{bmatrix}, \qquad r_L \le v \le r_U, \qquad
    u_L \le u(t) \le u_U \ \text{(a path constraint)},

with optional fixed control values at :math:`t = 0` and :math:`t_f` (e.g. a torque
that starts and ends at zero). For linear plants the augmented system is linear,
:math:`\tilde A = [[A, B], [0, 0]]`, :math:`\tilde B = [0; I]`, so the exact-shooting
transcription represents piecewise-*linear* controls exactly and a bang-bang rate
(jerk-limited maneuver) converges to the switching times. The minimum-time control
with a rate bound is then continuous: no step in force or torque.

Effort weights act on :math:`u`, i.e. on states of the augmented problem, and are not
supported together with rate bounds.
"""

from __future__ import annotations

import numpy as np

from flexdyn.errors import InputError
from flexdyn.slew.problem import (LinearConstraint, NonlinearPathConstraint, SlewProblem,
                                  VerificationPlant)

__all__ = ["augment_rates", "augmented_dynamics"]


def augmented_dynamics(dyn):
    """Dynamics of ``[x, u]`` driven by ``v = du/dt`` (linear stays linear)."""
    from flexdyn.slew.dynamics import LinearDynamics, NonlinearDynamics

    n, m = dyn.n_states, dyn.n_controls
    pad = lambda G: np.hstack([np.asarray(G, float), np.zeros((G.shape[0], m))])  # noqa: E731
    groups = {k: pad(G) for k, G in dyn.groups.items()}
    groups["u"] = np.hstack([np.zeros((m, n)), np.eye(m)])
    names = tuple(dyn.state_names) + tuple(dyn.control_names)
    rates = tuple(f"d{c}/dt" for c in dyn.control_names)
    common = dict(state_names=names, control_names=rates, groups=groups,
                  deflection=dyn.deflection, flex_groups=tuple(dyn.flex_groups))
    su, cu = tuple(dyn.state_units or ()), tuple(dyn.control_units or ())
    if len(su) == n and len(cu) == m:
        common.update(state_units=su + cu, control_units=tuple(f"{u}/s" for u in cu))
    if dyn.linear is not None:
        A, B = dyn.linear
        At = np.block([[A, B], [np.zeros((m, n)), np.zeros((m, m))]])
        Bt = np.vstack([np.zeros((n, m)), np.eye(m)])
        return LinearDynamics(A=At, B=Bt, description=f"{dyn.description} + control rates",
                              **common)
    import casadi as ca

    f = dyn.casadi_function()

    def builder(z, v):
        return ca.vertcat(f(z[:n], z[n:]), v)

    return NonlinearDynamics(builder=builder, n_states=n + m, n_controls=m,
                             description=f"{dyn.description} + control rates", **common)


def augment_rates(problem: SlewProblem) -> SlewProblem:
    """The rate-bounded ``problem`` as an augmented problem (module docstring)."""
    if problem.objective.effort > 0:
        raise InputError("an effort weight together with control-rate bounds is not "
                         "supported (the controls become states)", item="objective",
                         field="effort")
    dyn = problem.dynamics
    n, m = dyn.n_states, dyn.n_controls
    aug = augmented_dynamics(dyn)

    def pad(c):
        return LinearConstraint(name=c.name, G=np.hstack([c.G, np.zeros((c.G.shape[0], m))]),
                                lower=c.lower, upper=c.upper)

    Gu = aug.groups["u"]
    initial = tuple(pad(c) for c in problem.initial)
    final = tuple(pad(c) for c in problem.final)
    if problem.initial_control is not None:
        u0 = np.array([np.nan if v is None else v for v in problem.initial_control], float)
        keep = np.isfinite(u0)
        if np.any(keep):
            initial += (LinearConstraint("initial controls", Gu[keep], u0[keep], u0[keep]),)
    if problem.final_control is not None:
        uf = np.array([np.nan if v is None else v for v in problem.final_control], float)
        keep = np.isfinite(uf)
        if np.any(keep):
            final += (LinearConstraint("final controls", Gu[keep], uf[keep], uf[keep]),)
    path = tuple(pad(c) for c in problem.path)
    path += (LinearConstraint("control bounds", Gu, problem.control_lower,
                              problem.control_upper),)
    nl = tuple(NonlinearPathConstraint(name=c.name, size=c.size, lower=c.lower, upper=c.upper,
                                       builder=(lambda b: lambda z, v: b(z[:n], z[n:]))(c.builder))
               for c in problem.nonlinear_path)
    plant = None
    if problem.plant is not None:
        p = problem.plant
        Bm = p.input_map
        if Bm.shape != (m, m):
            raise InputError("control-rate bounds need a square input map of the "
                             "verification plant", item=p.name, field="input_map")
        S = np.block([[p.state_map, np.zeros((p.state_map.shape[0], m))],
                      [np.zeros((m, p.state_map.shape[1])), Bm]])
        plant = VerificationPlant(dynamics=augmented_dynamics(p.dynamics), state_map=S,
                                  input_map=Bm, name=p.name)
    return SlewProblem(dynamics=aug, initial=initial, final=final,
                       control_lower=problem.control_rate_lower,
                       control_upper=problem.control_rate_upper, path=path,
                       nonlinear_path=nl, objective=problem.objective, time=problem.time,
                       name=problem.name, plant=plant)
