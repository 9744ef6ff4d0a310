"""Conversion of M–C–K systems to python-control state-space models (Gans Ch. 6.1).

State ordering :math:`x = [q;\\ \\dot q]`; python-control is imported inside the function.
"""

from __future__ import annotations

import numpy as np

from flexdyn.errors import InputError
from flexdyn.lumped._checks import as_matrix
from flexdyn.lumped.mck import MCKSystem

__all__ = ["to_statespace"]


def to_statespace(system: MCKSystem, *, outputs="displacement", output_matrix=None):
    """Return a ``control.StateSpace`` for :math:`M\\ddot q + C\\dot q + Kq = Bu`.

    Parameters
    ----------
    system : MCKSystem
    outputs : {"displacement", "velocity", "acceleration", "state"}
        Which physical quantity the outputs measure.
    output_matrix : array_like, shape (p, n), optional
        Combination of coordinates to output (identity by default); ignored for
        ``outputs="state"``.

    Returns
    -------
    control.StateSpace
        ``A = [[0, I], [-M⁻¹K, -M⁻¹C]]``, ``B = [[0], [M⁻¹B]]``; accelerations have a
        direct term ``D = S M⁻¹ B``.
    """
    import control

    A, Bx = system.first_order()
    n, m = system.n, system.n_inputs
    S = np.eye(n) if output_matrix is None else as_matrix(output_matrix, field="output_matrix",
                                                          cols=n, error=InputError)
    p = S.shape[0]
    D = np.zeros((p, m))
    if outputs == "displacement":
        Cy = np.hstack([S, np.zeros((p, n))])
    elif outputs == "velocity":
        Cy = np.hstack([np.zeros((p, n)), S])
    elif outputs == "acceleration":
        Cy = S @ A[n:, :]
        D = S @ Bx[n:, :]
    elif outputs == "state":
        Cy, D = np.eye(2 * n), np.zeros((2 * n, m))
    else:
        raise InputError("expected displacement, velocity, acceleration or state",
                         field="outputs")
    names = list(system.dofs) + [f"d{d}" for d in system.dofs]
    return control.ss(A, Bx, Cy, D, states=names, name=system.name.replace(" ", "_"))
