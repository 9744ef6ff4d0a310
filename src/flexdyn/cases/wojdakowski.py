"""Wojdakowski (2015), *Rapid slewing of flexible space structures*: models and P1-P12.

Source: the thesis, with the corrections listed in ``docs/sources.md``: the
12-state rows of eq. 4.16 (printed A lost rows), pole -0.0990 +- 0.4339i, mode-3
coefficient 3.2470, P11's final state ``V^-1 [0, 40, 0, 40] deg`` (printed ``V^T``),
and the DGM rate bound applied to the physical link rates ``V q_dot`` (the printed
modal form would zero the flexible rates).

Chapters III-IV use unit parameters; Chapter V degrees (converted to radians here),
rad/s and N m. In the 3-DOF slew the base is not actuated (``u = [0, f2, f3]``, thesis
Sec. IV.B): the controls are ``f2, f3``. The effort objective of P3/P4e/P5e/P6/P7 is
eq. 4.25, ``J = 200 int u^T u dt + t_f`` as printed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.slew.dynamics import (modal_rigid_flex_dynamics, modal_transformation,
                                   rigid_flex_dynamics)
from flexdyn.slew.gimbal import (DGM_V, dgm_elastic, dgm_linearized,
                                 dgm_modal_fictitious_eliminated, modal_to_physical)
from flexdyn.slew.problem import (Objective, SlewProblem, TimeSpec, VerificationPlant,
                                  group_constraint)

__all__ = ["THREE_DOF", "TABLE1", "TABLE2", "PROBLEMS", "ThesisValue", "two_dof_free",
           "two_dof_grounded", "three_dof_chain", "slew_model", "problem", "problem_names",
           "CONSERVATIVE_Q_BOUNDS", "NAIVE_Q_BOUNDS"]

DEG = np.pi / 180.0


def _chain(n_masses: int, grounded: bool):
    k = np.zeros((n_masses, n_masses))
    for i in range(n_masses - 1):
        k[i:i + 2, i:i + 2] += [[1, -1], [-1, 1]]
    if grounded:
        k[0, 0] += 1
    return np.eye(n_masses), k.copy(), k


def two_dof_free():
    """2-DOF free-free chain, m = c = k = 1 (thesis Ch. II F): ``(M, C, K)``."""
    return _chain(2, False)


def two_dof_grounded():
    """Grounded 2-DOF chain, all 1: ``K = C = [[2,-1],[-1,1]]`` (Ch. II I)."""
    return _chain(2, True)


def three_dof_chain():
    """Bus-azimuth-elevation chain, all 1 (eq. 3.1): ``(M, C, K)``."""
    return _chain(3, True)


THREE_DOF = three_dof_chain()
_B23 = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])  # forces on masses 2 and 3


def slew_model(*, modal: bool):
    """Slew model (eq. 3.9): physical 12 states (eq. 4.16) or modal (eq. 4.24)."""
    M, C, K = THREE_DOF
    build = modal_rigid_flex_dynamics if modal else rigid_flex_dynamics
    return build(M=M, C=C, K=K, B=_B23)


# modal box bounds for |x| <= 0.3 (eqs. 4.28-4.31)
NAIVE_Q_BOUNDS = np.array([0.1629, 0.1048, 0.0323])
CONSERVATIVE_Q_BOUNDS = np.array([0.0323, 0.0725, 0.0582])


@dataclass(frozen=True)
class ThesisValue:
    """A value of the thesis' Table 1/2 (as corrected in docs/sources.md)."""

    t_final: float
    note: str = ""


TABLE1 = {
    "P1": ThesisValue(33.8, "unconstrained flexibility, physical coordinates"),
    "P2": ThesisValue(33.8, "unconstrained flexibility, modal coordinates"),
    "P3": ThesisValue(33.8, "P2 + effort (eq. 4.25)"),
    "P4": ThesisValue(35.14, "zero terminal flex"),
    "P4e": ThesisValue(35.26, "zero terminal flex + effort"),
    "P5": ThesisValue(36.03, "P4 with ICs (0, -10, 10, 0, 0, 0.1)"),
    "P5e": ThesisValue(36.13, "P5 + effort"),
    "P6": ThesisValue(34.50, "zero terminal flex + conservative modal bounds (+ effort)"),
    "P7": ThesisValue(34.54, "zero terminal flex + exact |V q| <= 0.3 (+ effort)"),
}
TABLE2 = {
    "P10": ThesisValue(4.5, "DGM modal + fictitious torques, unconstrained"),
    "P11": ThesisValue(6.496, "DGM zero terminal flex"),
    "P12": ThesisValue(11.51, "DGM zero terminal flex + |q3|, |q4| <= 10 deg"),
}
COMPUTED_TORQUE = {"3dof": {"t_final": 38.1, "during": 0.143, "spillover": 0.118},
                   "dgm": {"t_final": 20.0}}


def _three_dof_problem(name: str, *, modal: bool, zero_flex: bool = False,
                       effort: float = 0.0, y0=(0.0, -10.0, 5.0, 0.0, 0.0, 0.1),
                       q_box=None, physical_bound=None, guess=34.0) -> SlewProblem:
    dyn = slew_model(modal=modal)
    y0 = np.asarray(y0, float)
    yf = np.array([0.0, 15.0, -15.0, 0.0, 0.1, 0.0])
    flex = "q" if modal else "x"
    flexd = "qdot" if modal else "xdot"
    initial = (group_constraint(dyn, on="X", lower=y0[:3], upper=y0[:3], name="initial X"),
               group_constraint(dyn, on="Xdot", lower=y0[3:], upper=y0[3:], name="initial Xdot"),
               group_constraint(dyn, on=flex, lower=0, upper=0, name=f"initial {flex}"),
               group_constraint(dyn, on=flexd, lower=0, upper=0, name=f"initial {flexd}"))
    final = [group_constraint(dyn, on="X", lower=yf[:3], upper=yf[:3], name="final X"),
             group_constraint(dyn, on="Xdot", lower=yf[3:], upper=yf[3:], name="final Xdot")]
    if zero_flex:
        final += [group_constraint(dyn, on=flex, lower=0, upper=0, name="zero terminal flex"),
                  group_constraint(dyn, on=flexd, lower=0, upper=0,
                                   name="zero terminal flex rate")]
    path = [group_constraint(dyn, on="Xdot", entries=[1, 2], lower=-0.75, upper=0.75,
                             name="|Xdot| <= 0.75")]
    if q_box is not None:
        path.append(group_constraint(dyn, on="q", lower=-np.asarray(q_box),
                                     upper=np.asarray(q_box), name="modal box |q| <= q_max"))
    if physical_bound is not None:
        path.append(group_constraint(dyn, on="x", lower=-physical_bound, upper=physical_bound,
                                     name=f"|V q| <= {physical_bound}"))
    return SlewProblem(dynamics=dyn, initial=initial, final=tuple(final),
                       control_lower=[-1.5, -1.5], control_upper=[1.5, 1.5], path=tuple(path),
                       objective=Objective(time=1.0, effort=effort),
                       time=TimeSpec(guess=guess, upper=200.0), name=name)


def _dgm_final_links(dyn):
    return (group_constraint(dyn, on="theta", lower=[0, 40 * DEG], upper=[0, 40 * DEG],
                             name="final link angles"),
            group_constraint(dyn, on="omega", lower=0, upper=0, name="final link rates"))


def _dgm_initial(dyn):
    return (group_constraint(dyn, on="theta", lower=[40 * DEG, 20 * DEG],
                             upper=[40 * DEG, 20 * DEG], name="initial link angles"),
            group_constraint(dyn, on="omega", lower=0, upper=0, name="initial link rates"),
            group_constraint(dyn, on="phi", lower=[40 * DEG, 20 * DEG],
                             upper=[40 * DEG, 20 * DEG], name="initial rotor angles"),
            group_constraint(dyn, on="phidot", lower=0, upper=0, name="initial rotor rates"))


def _dgm_zero_flex(dyn):
    return (group_constraint(dyn, on="phi", lower=[0, 40 * DEG], upper=[0, 40 * DEG],
                             name="zero terminal flex (rotor angles)"),
            group_constraint(dyn, on="phidot", lower=0, upper=0,
                             name="zero terminal flex (rotor rates)"))


def _dgm_physical(name, dyn, *, guess=6.5) -> SlewProblem:
    return SlewProblem(dynamics=dyn, initial=_dgm_initial(dyn),
                       final=_dgm_final_links(dyn) + _dgm_zero_flex(dyn),
                       control_lower=[-1.5, -1.5], control_upper=[1.5, 1.5],
                       path=(group_constraint(dyn, on="omega", lower=-1, upper=1,
                                              name="|omega| <= 1 rad/s"),),
                       time=TimeSpec(guess=guess, upper=100.0), name=name)


def _dgm_fictitious(name, *, zero_flex: bool, flex_bound_deg=None, guess=6.5) -> SlewProblem:
    dyn = dgm_modal_fictitious_eliminated()
    final = _dgm_final_links(dyn)
    if zero_flex:
        final = final + _dgm_zero_flex(dyn)
    else:  # rotors free at t_f within +-180 deg and +-180 deg/s (eq. 5.30)
        final = final + (
            group_constraint(dyn, on="phi", lower=-180 * DEG, upper=180 * DEG,
                             name="final rotor angles (free, +-180 deg)"),
            group_constraint(dyn, on="phidot", lower=-180 * DEG, upper=180 * DEG,
                             name="final rotor rates (free, +-180 deg/s)"))
    path = [group_constraint(dyn, on="omega", lower=-1, upper=1, name="|omega| <= 1 rad/s")]
    if flex_bound_deg is not None:
        b = flex_bound_deg * DEG
        path.append(group_constraint(dyn, on="q_flex", lower=-b, upper=b,
                                     name=f"|q3|, |q4| <= {flex_bound_deg} deg"))
    plant = VerificationPlant(dynamics=dgm_elastic(), state_map=modal_to_physical(),
                              input_map=np.eye(2), name="nonlinear DGM (eq. 5.19)")
    return SlewProblem(dynamics=dyn, initial=_dgm_initial(dyn), final=final,
                       control_lower=[-1.5, -1.5], control_upper=[1.5, 1.5],
                       path=tuple(path), time=TimeSpec(guess=guess, upper=100.0), name=name,
                       plant=plant)


def problem(name: str) -> SlewProblem:
    """The thesis problem ``name`` (``"P1"`` ... ``"P12"``, ``"P4e"``, ``"P5e"``, ``"P6naive"``)."""
    eff = 200.0
    builders = {
        "P1": lambda: _three_dof_problem("P1", modal=False),
        "P2": lambda: _three_dof_problem("P2", modal=True),
        "P3": lambda: _three_dof_problem("P3", modal=True, effort=eff, guess=40.0),
        "P4": lambda: _three_dof_problem("P4", modal=True, zero_flex=True),
        "P4e": lambda: _three_dof_problem("P4e", modal=True, zero_flex=True, effort=eff,
                                          guess=40.0),
        "P5": lambda: _three_dof_problem("P5", modal=True, zero_flex=True,
                                         y0=(0, -10, 10, 0, 0, 0.1), guess=36.0),
        "P5e": lambda: _three_dof_problem("P5e", modal=True, zero_flex=True, effort=eff,
                                          y0=(0, -10, 10, 0, 0, 0.1), guess=40.0),
        "P6": lambda: _three_dof_problem("P6", modal=True, zero_flex=True,
                                         q_box=CONSERVATIVE_Q_BOUNDS, guess=36.0),
        "P6naive": lambda: _three_dof_problem("P6naive", modal=True, zero_flex=True,
                                              q_box=NAIVE_Q_BOUNDS, guess=36.0),
        "P7": lambda: _three_dof_problem("P7", modal=True, zero_flex=True,
                                         physical_bound=0.3, guess=36.0),
        "P8": lambda: _dgm_physical("P8", dgm_elastic()),
        "P9": lambda: _dgm_physical("P9", dgm_linearized()),
        "P10": lambda: _dgm_fictitious("P10", zero_flex=False, guess=4.5),
        "P11": lambda: _dgm_fictitious("P11", zero_flex=True, guess=6.5),
        "P12": lambda: _dgm_fictitious("P12", zero_flex=True, flex_bound_deg=10, guess=11.5),
    }
    if name not in builders:
        raise KeyError(f"unknown problem {name!r}; known: {', '.join(builders)}")
    return builders[name]()


def problem_names() -> tuple[str, ...]:
    """Names accepted by :func:`problem`."""
    return ("P1", "P2", "P3", "P4", "P4e", "P5", "P5e", "P6", "P6naive", "P7", "P8", "P9",
            "P10", "P11", "P12")


PROBLEMS = problem_names()

# modal data of the 3-DOF chain (for tests against the thesis' eq. 3.4-3.6, corrected)
def three_dof_modes():
    """``(ModalResult, V)`` of the 3-DOF chain (thesis scaling of the mode shapes)."""
    M, C, K = THREE_DOF
    return modal_transformation(M=M, C=C, K=K)


__all__ += ["three_dof_modes", "COMPUTED_TORQUE", "DEG", "DGM_V"]
