"""Figures for :mod:`flexdyn.lumped` results (FRFs, mode shapes, time histories)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from flexdyn.plotting import pyplot

__all__ = ["plot_frf", "plot_modes", "plot_time_histories"]


def _axes(ax, **kw):
    if ax is not None:
        return ax.figure, ax
    plt = pyplot()
    fig, ax = plt.subplots(**kw)
    return fig, ax


def plot_frf(result, *, ax=None, output: int | None = None, input: int | None = None):
    """Magnitude of a :class:`flexdyn.lumped.response.FRFResult` on log axes.

    All output/input pairs are drawn unless ``output``/``input`` select one; natural
    frequencies are marked by dotted vertical lines. Returns the figure.
    """
    fig, ax = _axes(ax, figsize=(7, 4.2))
    outs = range(result.values.shape[1]) if output is None else [output]
    ins = range(result.values.shape[2]) if input is None else [input]
    for i in outs:
        for j in ins:
            ax.loglog(result.omega, np.abs(result.values[:, i, j]),
                      label=f"{result.outputs[i]} / {result.inputs[j]}")
    for w in result.natural_frequencies:
        ax.axvline(w, color="0.7", lw=0.7, ls=":")
    ax.set_xlabel("frequency ω [rad/s]")
    ax.set_ylabel("|receptance| [m/N, or rad/(N m) for angles]")
    ax.set_title(f"{result.name}: receptance")
    if result.values.shape[1] * result.values.shape[2] <= 12:
        ax.legend(fontsize=7, ncol=2)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig


def plot_modes(result, *, ax=None, modes: Sequence[int] | None = None, per_axis: int = 4):
    """Mode shapes of a :class:`flexdyn.lumped.modal.ModalResult` against the coordinates.

    Up to ``per_axis`` modes share one axis; more (a ten-storey building) are drawn as
    small multiples, one panel per mode, so that each stays readable. Amplitudes are
    mass-normalized (``V^T M V = I``): SI units of the coordinate per kg^0.5.
    """
    idx = list(range(result.n) if modes is None else modes)
    x = np.arange(1, result.n + 1)
    ylabel = "mass-normalized amplitude [m/kg^0.5]"

    def label(i):
        w = result.omega[i]
        return f"mode {i + 1}: ω = {w:.5g} rad/s" if np.isfinite(w) else \
            f"mode {i + 1}: divergent"

    def ticks(a, small):
        a.set_xticks(x)
        a.set_xticklabels(result.system.dofs, rotation=45 if result.n > 6 else 0,
                          fontsize=6 if small else 8)
        a.axhline(0, color="k", lw=0.5)
        a.grid(True, alpha=0.3)

    if ax is not None or len(idx) <= per_axis:
        fig, ax = _axes(ax, figsize=(7, 4.2))
        for i in idx:
            ax.plot(x, result.modes[:, i], marker="o", label=label(i))
        ticks(ax, False)
        ax.set_ylabel(ylabel)
        ax.set_title(f"{result.system.name}: mode shapes")
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        return fig
    plt = pyplot()
    cols = min(len(idx), 5)
    rows = int(np.ceil(len(idx) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.4 * rows + 0.5), sharey=True,
                             squeeze=False)
    for a, i in zip(axes.flat, idx):
        a.plot(x, result.modes[:, i], marker="o", ms=3)
        a.set_title(label(i), fontsize=8)
        ticks(a, True)
    for a in list(axes.flat)[len(idx):]:
        a.set_visible(False)
    for a in axes[:, 0]:
        a.set_ylabel(ylabel, fontsize=7)
    fig.suptitle(f"{result.system.name}: mode shapes", fontsize=10)
    fig.tight_layout()
    return fig


def plot_time_histories(t, series: dict, *, title: str = "", ylabel: str = "",
                        ax=None, hlines: Sequence[float] = ()):
    """Plot named time series ``{label: values}`` on one axis; returns the figure."""
    fig, ax = _axes(ax, figsize=(7, 4.2))
    for label, y in series.items():
        ax.plot(t, y, label=label)
    for h in hlines:
        ax.axhline(h, color="r", lw=0.8, ls="--")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if len(series) > 1:
        ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig
