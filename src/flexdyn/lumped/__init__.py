"""Lumped-parameter systems (Gans 2015, Ch. 2–6).

Modules, one concept each:

- :mod:`~flexdyn.lumped.mck`        M–C–K systems from matrices or chains
- :mod:`~flexdyn.lumped.modal`      undamped/damped modes, Caughey test, truncation
- :mod:`~flexdyn.lumped.response`   receptance, FRF, residues, impulse and harmonic responses
- :mod:`~flexdyn.lumped.statespace` conversion to ``control.StateSpace``
- :mod:`~flexdyn.lumped.model_file` YAML model files (pydantic validation)
- :mod:`~flexdyn.lumped.lagrangian` equations of motion from T, V, F and the rate of work
  (sympy), equilibria, linearization, fast numeric right-hand sides
- :mod:`~flexdyn.lumped.motor`      DC motor models and motor-driven inputs
- :mod:`~flexdyn.lumped.chains`     planar pendulum / link chains as Lagrangian systems

Importing this package loads numpy and scipy only; the sympy-based names
(``derive_equations``, ``LagrangianSystem``, ``planar_chain`` …) are imported on first use.
"""

from __future__ import annotations

from flexdyn.lumped.mck import MCKSystem, chain_matrices
from flexdyn.lumped.modal import (ModalResult, TruncatedModel, caughey_residual,
                                  modal_analysis, modal_truncation)
from flexdyn.lumped.model_file import load_mck, mck_from_dict
from flexdyn.lumped.motor import DCMotor
from flexdyn.lumped.response import (FRFResult, Residues, frf, harmonic_response,
                                     impulse_matrix, modal_impulse, receptance, residues)
from flexdyn.lumped.statespace import to_statespace

_LAZY = {
    "derive_equations": "flexdyn.lumped.lagrangian",
    "LagrangianSystem": "flexdyn.lumped.lagrangian",
    "Linearization": "flexdyn.lumped.lagrangian",
    "NumericModel": "flexdyn.lumped.lagrangian",
    "planar_chain": "flexdyn.lumped.chains",
}

__all__ = ["MCKSystem", "chain_matrices", "ModalResult", "TruncatedModel", "caughey_residual",
           "modal_analysis", "modal_truncation", "load_mck", "mck_from_dict", "DCMotor",
           "FRFResult", "Residues", "frf", "harmonic_response", "impulse_matrix",
           "modal_impulse", "receptance", "residues", "to_statespace", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'flexdyn.lumped' has no attribute '{name}'")
