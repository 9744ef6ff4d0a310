"""Design optimization over exact models with certified constraints and exact gradients.

A study (:mod:`~flexdyn.optimize.spec` for the file form) chooses numeric model fields
(:mod:`~flexdyn.optimize.design`) to minimize a quantity (:mod:`~flexdyn.optimize.
quantities`) subject to requirements (:mod:`~flexdyn.optimize.constraints`); eigenvalue
sensitivities come from the entire characteristic function or the mode shapes' energies
(:mod:`~flexdyn.optimize.sensitivity`, :mod:`~flexdyn.optimize.energies`); the solver
(:mod:`~flexdyn.optimize.solver`) re-checks every iterate and the written optimum.
"""

from flexdyn.optimize.constraints import Bound, RegionConstraint
from flexdyn.optimize.design import Design, Link, Variable
from flexdyn.optimize.quantities import (Field, FRFPeak, Frequency, Mass, MemberMass, Ratio,
                                         SettlingTime, SlewTime, StaticDeflection, TipInertia,
                                         WeightedSum)
from flexdyn.optimize.result import OptimizationResult
from flexdyn.optimize.sensitivity import (RootSensitivity, contour_gradients,
                                          energy_gradients, frequency_gradients)
from flexdyn.optimize.solver import optimize
from flexdyn.optimize.spec import load_study, study_from_dict
from flexdyn.optimize.study import Objective, Study

__all__ = ["Study", "Objective", "Variable", "Link", "Design", "Bound", "RegionConstraint",
           "Mass", "MemberMass", "Field", "Ratio", "TipInertia", "Frequency", "SettlingTime", "StaticDeflection", "FRFPeak",
           "SlewTime", "WeightedSum", "optimize", "OptimizationResult", "load_study",
           "study_from_dict", "RootSensitivity", "contour_gradients", "energy_gradients",
           "frequency_gradients"]
