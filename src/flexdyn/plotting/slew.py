"""Figures of slew solutions and baselines (all matplotlib code of flexdyn.slew).

Every axis carries its unit (SI, from the dynamics' ``state_units``/``control_units``;
"model units" where the model does not say). With control-rate bounds the controls are
continuous states of the augmented problem: the controls panel shows them under the
original names (``u1``), and a panel of their rates (``du1/dt``) follows.
"""

from __future__ import annotations

import numpy as np

from flexdyn.plotting import pyplot

__all__ = ["plot_solution", "plot_baseline"]


def _label(what: str, unit: str) -> str:
    return f"{what} [{unit or 'model units'}]"


def _common_unit(units) -> str:
    units = set(units)
    return units.pop() if len(units) == 1 else ""


def _state_panels(dyn, n_states: int, limit: int = 8) -> list:
    """``[(unit, [state indices])]``: the first ``limit`` states grouped by their unit."""
    idx = list(range(min(n_states, limit)))
    units = tuple(dyn.state_units or ())
    if len(units) < n_states:
        return [("", idx)]
    panels = {}
    for i in idx:
        panels.setdefault(units[i], []).append(i)
    return list(panels.items())


def plot_solution(solution, *, path=None, points: int = 800):
    """States, controls (and their rates), deflection of a :class:`SlewSolution`.

    Saves to ``path`` if given; returns the figure.
    """
    plt = pyplot()
    prob = solution.problem
    orig = solution.original  # the rate-bounded problem, if it was augmented
    model = (orig or prob).dynamics
    n, m = model.n_states, model.n_controls
    t = np.linspace(0.0, solution.t_final, points)
    X = solution.state(t)
    t_in = np.minimum(t, solution.t_final * (1 - 1e-12))
    U = solution.control(t_in)
    panels = _state_panels(model, n)
    rows = len(panels) + 1 + (orig is not None) + bool(model.deflection)
    fig, axes = plt.subplots(rows, 1, figsize=(8, 2.4 * rows), sharex=True)
    axes = np.atleast_1d(axes)
    r = 0
    for unit, idx in panels:
        for i in idx:
            axes[r].plot(t, X[i], label=model.state_names[i])
        axes[r].set_ylabel(_label("states", unit))
        axes[r].legend(fontsize=7, ncol=4)
        r += 1
    cunit = _common_unit(model.control_unit(k) for k in range(m))
    for k, name in enumerate(model.control_names):
        if orig is None:
            axes[r].step(t, U[k], where="post", label=name)
        else:
            axes[r].plot(t, U[k], label=name)
    axes[r].set_ylabel(_label("controls", cunit))
    axes[r].legend(fontsize=7)
    r += 1
    if orig is not None:
        R = solution.control_rate(t_in)
        for k, name in enumerate(prob.dynamics.control_names):
            axes[r].step(t, R[k], where="post", label=name)
        axes[r].set_ylabel(_label("control rates", f"{cunit}/s" if cunit else ""))
        axes[r].legend(fontsize=7)
        r += 1
    if model.deflection:
        D = model.group(model.deflection) @ X[:n]
        for k in range(D.shape[0]):
            axes[r].plot(t, D[k], label=f"{model.deflection}[{k}]")
        axes[r].set_ylabel(_label("deflection", model.unit_of(model.deflection)))
        axes[r].legend(fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{prob.name}: t_f = {solution.t_final:.6g} s ({solution.status})")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig


def plot_baseline(result, *, dynamics, path=None):
    """Controls and deflection of a :class:`~flexdyn.slew.baselines.BaselineResult`."""
    plt = pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for k in range(result.controls.shape[0]):
        axes[0].plot(result.t, result.controls[k], label=f"u{k + 1}")
    cunit = _common_unit(dynamics.control_unit(k) for k in range(result.controls.shape[0]))
    axes[0].set_ylabel(_label("controls", cunit))
    axes[0].legend(fontsize=7)
    D = dynamics.group(dynamics.deflection) @ result.states
    for k in range(D.shape[0]):
        axes[1].plot(result.t, D[k], label=f"deflection[{k}]")
    for ax in axes:
        ax.axvline(result.maneuver_time, color="k", ls="--", lw=0.8)
    axes[1].set_ylabel(_label("deflection", dynamics.unit_of(dynamics.deflection)))
    axes[1].set_xlabel("t [s]")
    fig.suptitle(f"{result.name}: maneuver {result.maneuver_time:.4g} s")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig
