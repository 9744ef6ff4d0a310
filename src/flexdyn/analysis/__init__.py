"""Analyses of chains: functions taking a model and returning immutable results objects.

Every public analysis is importable from here::

    from flexdyn.analysis import natural_frequencies, frequency_response, mode_shapes

The modules are imported on first use (PEP 562 ``__getattr__``), so that
``import flexdyn.analysis`` stays cheap for quick commands.
"""

from __future__ import annotations

import importlib
import sys
import types

#: public name -> module that defines it
_EXPORTS = {
    "natural_frequencies": "frequencies", "NaturalFrequencies": "frequencies",
    "frequency_response": "frf", "FrequencyResponse": "frf",
    "mode_shapes": "modes", "ModeShape": "modes", "ModeShapes": "modes",
    "eigenvalues": "eigenvalues", "Eigenvalues": "eigenvalues",
    "impulse_response": "impulse", "step_response": "impulse", "TimeResponse": "impulse",
    "modal_model": "modal_model", "ModalModel": "modal_model",
    "run_sweep": "sweep", "Sweep": "sweep", "frequency_sweep": "sweep",
    "FrequencySweep": "sweep",
}

__all__ = sorted(_EXPORTS)


# Two functions share their module's name (``eigenvalues``, ``modal_model``). Importing
# the submodule would bind the module object to the package attribute and shadow the
# function; the package keeps the function instead (the modules stay importable by
# their full names through ``sys.modules``).
_SHADOWED = {name for name, module in _EXPORTS.items() if name == module}


class _Package(types.ModuleType):
    def __setattr__(self, name, value):
        if name in _SHADOWED and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


def __getattr__(name):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
