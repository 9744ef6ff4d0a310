"""Figures of slew solutions and baselines (all matplotlib code of flexdyn.slew)."""

from __future__ import annotations

import numpy as np

from flexdyn.plotting import pyplot

__all__ = ["plot_solution", "plot_baseline"]


def plot_solution(solution, *, path=None, points: int = 800):
    """States, controls and deflection (if the model has one) of a :class:`SlewSolution`.

    Saves to ``path`` if given; returns the figure.
    """
    plt = pyplot()
    prob = solution.problem
    dyn = prob.dynamics
    t = np.linspace(0.0, solution.t_final, points)
    X = solution.state(t)
    U = solution.control(np.minimum(t, solution.t_final * (1 - 1e-12)))
    rows = 3 if dyn.deflection else 2
    fig, axes = plt.subplots(rows, 1, figsize=(8, 2.6 * rows), sharex=True)
    for i, name in enumerate(dyn.state_names[: min(dyn.n_states, 8)]):
        axes[0].plot(t, X[i], label=name)
    axes[0].set_ylabel("states")
    axes[0].legend(fontsize=7, ncol=4)
    for k, name in enumerate(dyn.control_names):
        axes[1].step(t, U[k], where="post", label=name)
    axes[1].set_ylabel("controls")
    axes[1].legend(fontsize=7)
    if dyn.deflection:
        D = dyn.group(dyn.deflection) @ X
        for k in range(D.shape[0]):
            axes[2].plot(t, D[k], label=f"{dyn.deflection}[{k}]")
        axes[2].set_ylabel("deflection")
        axes[2].legend(fontsize=7)
    axes[-1].set_xlabel("t")
    fig.suptitle(f"{prob.name}: t_f = {solution.t_final:.6g} ({solution.status})")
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
    axes[0].set_ylabel("controls")
    axes[0].legend(fontsize=7)
    D = dynamics.group(dynamics.deflection) @ result.states
    for k in range(D.shape[0]):
        axes[1].plot(result.t, D[k], label=f"deflection[{k}]")
    for ax in axes:
        ax.axvline(result.maneuver_time, color="k", ls="--", lw=0.8)
    axes[1].set_ylabel("deflection")
    axes[1].set_xlabel("t")
    fig.suptitle(f"{result.name}: maneuver {result.maneuver_time:.4g}")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig
