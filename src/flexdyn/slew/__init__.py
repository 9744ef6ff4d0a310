"""Minimum-time slewing of flexible structures (optimal control, verified).

Problem (:mod:`~flexdyn.slew.problem`), method (:class:`~flexdyn.slew.solve.Collocation`)
and solution (:class:`~flexdyn.slew.solution.SlewSolution`) are kept apart, after rockit.
"""

from flexdyn.slew.chain import ArmVerification, problem_from_chain
from flexdyn.slew.dynamics import (LinearDynamics, NonlinearDynamics, mck_dynamics,
                                   modal_dynamics, modal_rigid_flex_dynamics,
                                   modal_transformation, rigid_flex_dynamics)
from flexdyn.slew.problem import (LinearConstraint, NonlinearPathConstraint, Objective,
                                  SlewProblem, TimeSpec, VerificationPlant)
from flexdyn.slew.solution import SlewSolution
from flexdyn.slew.solve import Collocation, solve
from flexdyn.slew.verify import Verification, propagate, verify

__all__ = [
    "problem_from_chain", "ArmVerification",
    "LinearDynamics", "NonlinearDynamics", "mck_dynamics", "modal_dynamics", "modal_transformation",
    "modal_rigid_flex_dynamics", "rigid_flex_dynamics",
    "LinearConstraint", "NonlinearPathConstraint", "Objective", "SlewProblem", "TimeSpec",
    "VerificationPlant", "SlewSolution", "Collocation", "solve", "Verification", "propagate",
    "verify",
]
