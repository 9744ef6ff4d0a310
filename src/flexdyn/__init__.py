"""flexdyn: dynamics and control of flexible mechanical systems.

The top-level package is deliberately light: importing it loads nothing heavy
(numpy is loaded by the subpackages that need it). Public entry points:

- :mod:`flexdyn.model`     elements, sections, chains, model files
- :mod:`flexdyn.analysis`  natural frequencies, frequency responses, mode shapes
- :mod:`flexdyn.lumped`    M-C-K systems and Lagrangian modeling
- :mod:`flexdyn.control`   state-space control design
- :mod:`flexdyn.slew`      minimum-time slewing (optimal control)
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
