"""Planar three-link chain under computed torque (Gans §11.2, Ex. 11.4 and 11.6)."""

from __future__ import annotations

import numpy as np

from flexdyn.cases.gans.result import CaseResult
from flexdyn.control.computed_torque import computed_torque, quintic_joint_reference
from flexdyn.control.simulate import simulate_closed_loop
from flexdyn.lumped.chains import planar_chain

__all__ = ["three_link_case"]


def three_link_case() -> CaseResult:
    """m = l = g = 1 uniform rods, absolute angles from the horizontal.

    Ex. 11.4: from horizontal (all 0) to erect (all π/2), ζ = 0.8, ω_n = 1.
    Ex. 11.6: folded (π/2, −π/2, π/2) to all π/4 along quintics in 11 time units, ζ = 1/2.
    """
    nm = planar_chain(masses=[1] * 3, lengths=[1] * 3, g=1).numeric()
    names = ("theta1", "theta2", "theta3", "dtheta1", "dtheta2", "dtheta3")
    law = computed_torque(nm, zeta=0.8, omega_n=1.0, target=[np.pi / 2] * 3)
    erect = simulate_closed_loop(plant=nm, x0=np.zeros(6), t_span=(0, 15), feedback=law,
                                 rtol=1e-10, atol=1e-12, state_names=names,
                                 input_names=("tau01", "tau12", "tau23"),
                                 title="Ex. 11.4: raising the chain, zeta = 0.8, omega_n = 1")
    e_ref = law.error_closed_form(erect.t, [-np.pi / 2] * 3, [0.0] * 3)
    start, stop = [np.pi / 2, -np.pi / 2, np.pi / 2], [np.pi / 4] * 3
    law2 = computed_torque(nm, zeta=0.5, omega_n=1.0,
                           reference=quintic_joint_reference(start=start, stop=stop,
                                                             duration=11.0))
    smooth = simulate_closed_loop(plant=nm, x0=np.r_[start, 0, 0, 0], t_span=(0, 14),
                                  feedback=law2, rtol=1e-10, atol=1e-12, state_names=names,
                                  input_names=("tau01", "tau12", "tau23"),
                                  title="Ex. 11.6: smooth change of position, zeta = 0.5")
    qr = np.array([law2.reference(tk)[0] for tk in smooth.t])
    nums = {"Ex 11.4 overshoot of theta1 [rad]": float(erect.x[:, 0].max() - np.pi / 2),
            "Ex 11.4 max |error - closed form|": float(np.max(np.abs(
                erect.x[:, :3] - np.pi / 2 - e_ref))),
            "Ex 11.4 initial torques": erect.u[0],
            "Ex 11.6 max tracking error": float(np.max(np.abs(smooth.x[:, :3] - qr))),
            "Ex 11.6 initial torques": smooth.u[0],
            "Ex 11.6 final torques": smooth.u[-1]}
    figs = {"three_link_erect.png": lambda: erect.plot(states=list(names[:3])),
            "three_link_smooth.png": lambda: smooth.plot(states=list(names[:3]))}
    return CaseResult(name="three-link",
                      title="Planar three-link chain, computed torque (Gans Ex. 11.4, 11.6)",
                      numbers=nums, figures=figs, results={"erect": erect, "smooth": smooth},
                      notes=("no tiny initial angles are needed (the book's footnote 2): the "
                             "mass matrix is regular at zero angles.",))
