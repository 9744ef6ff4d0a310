"""Figures of design studies: convergence, start versus optimum, Pareto fronts."""

from __future__ import annotations

import numpy as np

from flexdyn.plotting import pyplot
from flexdyn.plotting.tmm import save

__all__ = ["convergence", "eigenvalue_comparison", "step_comparison", "pareto", "save"]


def convergence(result, *, title=None):
    """Objective and largest scaled violation against the iterate number."""
    plt = pyplot()
    h = result.history
    it = np.arange(len(h))
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    a1.plot(it, [e["objective"] for e in h], "o-", ms=3)
    q = result.study.objective.quantity
    a1.set_ylabel(f"{q.label} [{q.unit}]" if q.unit else q.label)
    viol = np.array([e["max_violation"] for e in h], float)
    a2.semilogy(it, np.where(viol > 0, viol, np.nan), "o-", ms=3, color="C3")
    a2.set_ylabel("max violation (relative)")
    a2.set_xlabel("iterate")
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
    a1.set_title(title or f"{result.study.name}: {result.status}, {result.iterations} "
                 "iterations")
    fig.tight_layout()
    return fig


def eigenvalue_comparison(start, optimum, *, region, bounds=None, title=None):
    """Certified eigenvalues of the start and the optimum in one s-plane, with the
    damping-ratio and real-part limits."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 5))
    for ev, mk, lab in ((start, "o", "start"), (optimum, "x", "optimum")):
        ax.plot(ev.values.real, ev.values.imag, mk, ms=7, mew=2, mfc="none", label=lab)
    x0, x1, y0, y1 = region
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.6", lw=0.8)
    bounds = bounds or {}
    z = bounds.get("min_damping_ratio")
    if z is not None and 0 < z < 1:
        t = np.linspace(0, y1, 50)
        ax.plot(-t * z / np.sqrt(1 - z * z), t, "--", color="C2", lw=1,
                label=f"zeta = {z:g}")
    s = bounds.get("max_real_part")
    if s is not None:
        ax.axvline(s, ls=":", color="C3", lw=1, label=f"Re s = {s:g}")
    w = bounds.get("min_natural_frequency")
    if w is not None:
        th = np.linspace(np.pi / 2, np.pi, 60)
        ax.plot(w * np.cos(th), w * np.sin(th), "-.", color="C4", lw=1, label=f"|s| = {w:g}")
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("Re s [1/s]")
    ax.set_ylabel("Im s [rad/s]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.set_title(title or "certified eigenvalues: start and optimum")
    fig.tight_layout()
    return fig


def step_comparison(start, optimum, *, title=None):
    """Step responses of the start and the optimum."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for r, lab in ((start, "start"), (optimum, "optimum")):
        ax.plot(r.t, r.y, lw=1.3, label=lab)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"{optimum.label} [{optimum.units}]")
    ax.legend()
    ax.grid(True, alpha=0.3)
    ax.set_title(title or "step responses: start and optimum")
    fig.tight_layout()
    return fig


def pareto(front, *, title=None):
    """Optimal objective against the swept requirement bound (feasible points only)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    ok = [p for p in front.points if p["status"] == "optimal"]
    bad = [p for p in front.points if p["status"] != "optimal"]
    ax.plot([p["value"] for p in ok], [p["objective"] for p in ok], "o-", label="optimal")
    for p in bad:
        ax.axvline(p["value"], color="C3", lw=0.8, ls=":")
    if bad:
        ax.plot([], [], color="C3", ls=":", label="infeasible / not converged")
    ax.set_xlabel(front.path)
    ax.set_ylabel(front.objective_label)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or f"Pareto front: {front.objective_label} against {front.path}")
    fig.tight_layout()
    return fig
