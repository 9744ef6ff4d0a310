"""State-space control design on python-control types (Gans 2015, Ch. 7–11).

Modules, one concept each:

- :mod:`~flexdyn.control.controllability`  rank decisions with a stated tolerance
- :mod:`~flexdyn.control.poles`            Butterworth pole patterns
- :mod:`~flexdyn.control.placement`        exact SISO placement (companion form / Ackermann),
  MIMO via ``control.place``, placement with one zero gain (Strategy C)
- :mod:`~flexdyn.control.pid`              PID by pole placement
- :mod:`~flexdyn.control.observer`         observers, combined system, robust eigenvalues
- :mod:`~flexdyn.control.integral`         integral augmentation
- :mod:`~flexdyn.control.saturation`       tanh / clip limiting
- :mod:`~flexdyn.control.tracking`         reference dynamics (E, g_r), reference input,
  quintic references
- :mod:`~flexdyn.control.simulate`         closed-loop simulation of nonlinear plants
- :mod:`~flexdyn.control.feedback_linearization` SISO input–output linearization (sympy)
- :mod:`~flexdyn.control.computed_torque`  computed torque for revolute chains (sympy)

Importing this package loads numpy and scipy only.
"""

from __future__ import annotations

from flexdyn.control.controllability import (RankDecision, controllability,
                                             controllability_matrix, observability,
                                             observability_matrix)
from flexdyn.control.integral import augment_integral
from flexdyn.control.observer import (CombinedSystem, clustered_eigenvalues, combined_system,
                                      observer_gain)
from flexdyn.control.pid import PIDGains, pid_by_pole_placement
from flexdyn.control.placement import (CompanionForm, characteristic_coefficients,
                                       companion_form, place, place_siso, place_with_zero_gain)
from flexdyn.control.poles import butterworth_poles
from flexdyn.control.saturation import ClipLimiter, TanhLimiter
from flexdyn.control.tracking import (QuinticReference, ReferenceDynamicsDesign,
                                      reference_dynamics, reference_input)

_LAZY = {
    "simulate_closed_loop": "flexdyn.control.simulate",
    "ClosedLoopResult": "flexdyn.control.simulate",
    "StateFeedback": "flexdyn.control.simulate",
    "LinearObserver": "flexdyn.control.simulate",
    "FeedbackLinearization": "flexdyn.control.feedback_linearization",
    "feedback_linearization": "flexdyn.control.feedback_linearization",
    "ComputedTorque": "flexdyn.control.computed_torque",
    "computed_torque": "flexdyn.control.computed_torque",
}

__all__ = ["RankDecision", "controllability", "controllability_matrix", "observability",
           "observability_matrix", "augment_integral", "CombinedSystem",
           "clustered_eigenvalues", "combined_system", "observer_gain", "PIDGains",
           "pid_by_pole_placement", "CompanionForm", "characteristic_coefficients",
           "companion_form", "place", "place_siso", "place_with_zero_gain",
           "butterworth_poles", "ClipLimiter", "TanhLimiter", "QuinticReference",
           "ReferenceDynamicsDesign", "reference_dynamics", "reference_input", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'flexdyn.control' has no attribute '{name}'")
