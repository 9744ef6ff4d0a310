"""Convergence of the truncated transfer function (25) to the exact one as ``N_m`` grows.

Reference: the transfer-matrix core (exact, no modal truncation), torque ``"0:M"`` to
tip ``"right:w"`` of the same pinned-free Timoshenko link. Error measure on a band
``0.05 omega_1 <= omega <= omega_max`` (default: midway between ``omega_4`` and
``omega_5``, the band the paper's ``N_m = 4`` model is meant for), leaving out
``+/- 1 %`` around every natural frequency::

    e(N_m) = max_omega |G~_Nm(j omega) - G(j omega)| / |G_flex(0)|

with ``G_flex(0)`` the elastic static compliance
(:func:`flexdyn.feedforward.timoshenko_modal.static_flexibility`). Columns: the plain
modal truncation, the static correction, (25) as printed, and (25) with its constant
offset ``G_0 L`` removed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.feedforward.link import RotatingLink
from flexdyn.feedforward.timoshenko_modal import link_modes, paper_offset, static_flexibility

__all__ = ["ConvergenceTable", "frf_convergence", "arm_convergence", "COLUMNS"]

COLUMNS = ("modal", "static", "paper", "paper_minus_offset")


@dataclass(frozen=True, eq=False)
class ConvergenceTable:
    """Errors of ``G~`` against the transfer-matrix response for several ``N_m``.

    Attributes
    ----------
    n_modes : ndarray of int
    errors : dict
        Column name (see :data:`COLUMNS`) -> ndarray of errors, same length as ``n_modes``.
    omega : ndarray
        Evaluation frequencies (rad/s).
    offset : float
        ``G_0 L / |G_flex(0)|``: where the printed (25) stalls.
    """

    n_modes: np.ndarray
    errors: dict
    omega: np.ndarray
    offset: float
    scale_name: str = "|G_flex(0)|"

    def table(self) -> str:
        cols = list(self.errors)
        lines = [f"G~ vs transfer-matrix FRF, max |error| / {self.scale_name} over "
                 f"{self.omega.min():.4g}..{self.omega.max():.4g} rad/s"
                 + (f" (offset G0 L/|G_flex(0)| = {self.offset:.2e})" if self.offset else ""),
                 f"{'N_m':>4} " + " ".join(f"{c:>19}" for c in cols)]
        for i, n in enumerate(self.n_modes):
            lines.append(f"{n:4d} " + " ".join(f"{self.errors[c][i]:19.3e}" for c in cols))
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {"n_modes": self.n_modes.tolist(),
                "errors": {k: v.tolist() for k, v in self.errors.items()},
                "omega_min": float(self.omega.min()), "omega_max": float(self.omega.max()),
                "offset": self.offset}

    def plot(self, **kw):
        from flexdyn.plotting import feedforward as F

        return F.convergence(self, **kw)


def frf_convergence(*, link: RotatingLink, n_modes=(1, 2, 4, 8, 16, 32, 64),
                    omega_max: float | None = None, points: int = 600) -> ConvergenceTable:
    """Table of :data:`COLUMNS` errors against ``N_m`` (see the module docstring)."""
    from flexdyn.analysis.frf import frequency_response

    n_modes = np.array(sorted(set(int(n) for n in n_modes)))
    model = link_modes(link=link, n_modes=int(max(n_modes.max(), 5)))
    w = model.omega
    if omega_max is None:
        omega_max = 0.5 * (w[3] + w[4])
    grid = np.linspace(0.05 * w[0], omega_max, points)
    keep = np.ones(grid.size, bool)
    for wn in w:
        keep &= np.abs(grid - wn) > 0.01 * wn
    grid = grid[keep]
    exact = frequency_response(link.chain(), input="0:M", output="right:w", omega=grid).response
    scale = abs(static_flexibility(link=link))
    s = 1j * grid
    off = paper_offset(link=link)
    errors = {c: np.zeros(n_modes.size) for c in COLUMNS}
    for i, n in enumerate(n_modes):
        for form in ("modal", "static", "paper"):
            err = model.transfer(s, n_modes=int(n), form=form) - exact
            errors[form][i] = np.max(np.abs(err)) / scale
            if form == "paper":
                errors["paper_minus_offset"][i] = np.max(np.abs(err - off)) / scale
    return ConvergenceTable(n_modes=n_modes, errors=errors, omega=grid, offset=off / scale)


def arm_convergence(*, arm, n_modes=(1, 2, 4, 8, 16), points: int = 400) -> ConvergenceTable:
    """The certified modal model of a model-file arm against its exact FRF as ``N_m`` grows.

    Columns ``modal`` (no static correction) and ``static``; band ``0.05 omega_1`` to
    midway between ``omega_4`` and ``omega_5`` (``+/- 1 %`` around each frequency left
    out); errors relative to the largest ``|H|`` on the band. A damped chain is compared
    on its undamped counterpart (the design models neglect damping; the truncation is
    what this table measures).
    """
    from flexdyn.analysis.modal_model import modal_model
    from flexdyn.analysis.ports import input_port, open_chain, output_port, transfer
    from flexdyn.feedforward.models import _design_chain

    n_modes = np.array(sorted(set(int(n) for n in n_modes)))
    base, _ = _design_chain(arm.chain, arm.input)
    big = modal_model(base, inputs=[arm.input], outputs=[arm.output],
                      modes=int(max(n_modes.max(), 5)))
    w = np.abs(big.eigenvalues)
    top = 0.5 * (w[3] + w[4]) if w.size >= 5 else 0.9 * w[-1]
    grid = np.linspace(0.05 * w[0], top, points)
    keep = np.ones(grid.size, bool)
    for wn in w:
        keep &= np.abs(grid - wn) > 0.01 * wn
    grid = grid[keep]
    ip = input_port(base, arm.input)
    exact = transfer(open_chain(base, [ip]), input=ip,
                     outputs=[output_port(base, arm.output)], s=1j * grid)[:, 0]
    scale = float(np.max(np.abs(exact)))
    errors = {"modal": np.zeros(n_modes.size), "static": np.zeros(n_modes.size)}
    for i, n in enumerate(n_modes):
        for col, sc in (("modal", False), ("static", True)):
            mm = modal_model(base, inputs=[arm.input], outputs=[arm.output], modes=int(n),
                             static_correction=sc)
            errors[col][i] = np.max(np.abs(mm.response(grid)[:, 0, 0] - exact)) / scale
    return ConvergenceTable(n_modes=n_modes, errors=errors, omega=grid, offset=0.0,
                            scale_name="max |G|")
