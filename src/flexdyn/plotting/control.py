"""Figures for :mod:`flexdyn.control` results (closed-loop histories, pole maps, sweeps)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from flexdyn.plotting import pyplot

__all__ = ["plot_closed_loop", "plot_poles", "plot_sweep", "save_figures", "unit_of", "UNITS"]


#: SI units of the state and input names the worked cases use (rates: per second)
UNITS = {"y": "m", "z": "m", "x": "m", "theta": "rad", "phi": "rad", "i": "A", "e": "V",
         "tau": "N m", "F": "N", "f": "N", "u": "V"}


def unit_of(name: str, units=None) -> str:
    """The unit of a state or input name: ``units[name]``, else the table :data:`UNITS`
    (a trailing ``'`` marks a deviation, same unit; a leading ``d`` a rate), else ``SI``.

    Examples
    --------
    >>> unit_of("theta"), unit_of("dtheta2"), unit_of("z'"), unit_of("dz'"), unit_of("q7")
    ('rad', 'rad/s', 'm', 'm/s', 'SI')
    """
    units = dict(units or {})
    if name in units:
        return units[name]
    import re

    base = re.sub(r"_?[0-9]+$", "", name.rstrip("'"))     # theta1 -> theta
    if base in UNITS:
        return UNITS[base]
    if base.startswith("d") and base[1:] in UNITS:
        return f"{UNITS[base[1:]]}/s"
    return "SI"


def plot_closed_loop(result, *, states: Sequence | None = None, degrees: Sequence = (),
                     limit: float | None = None, units=None):
    """Selected states (top) and the applied input (bottom) of a ``ClosedLoopResult``.

    ``degrees`` lists states shown in degrees; ``limit`` draws ±limit on the input axis;
    ``units`` maps state/input names to units (defaults: :func:`unit_of`). Reference
    trajectories and observer estimates are overlaid when present.
    """
    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    names = list(result.state_names) if states is None else list(states)
    for name in names:
        i = result.state_names.index(name) if not isinstance(name, int) else name
        label = result.state_names[i]
        scale = 180 / np.pi if label in degrees else 1.0
        unit = " [deg]" if label in degrees else f" [{unit_of(label, units)}]"
        line, = ax1.plot(result.t, scale * result.x[:, i], label=label + unit)
        if result.x_ref is not None:
            ax1.plot(result.t, scale * result.x_ref[:, i], ls="--", color=line.get_color(),
                     lw=0.9, label=f"{label} reference")
        if result.xhat is not None:
            ax1.plot(result.t, scale * result.xhat[:, i], ls=":", color=line.get_color(),
                     lw=0.9, label=f"{label} estimate (deviation)")
    ax1.legend(fontsize=7, ncol=2)
    ax1.grid(True, alpha=0.3)
    ax1.set_title(result.title)
    for j, name in enumerate(result.input_names):
        ax2.plot(result.t, result.u[:, j], label=f"{name} applied")
        if not np.allclose(result.u[:, j], result.u_design[:, j]):
            ax2.plot(result.t, result.u_design[:, j], ls="--", lw=0.8, label=f"{name} design")
    if limit is not None:
        for s in (-1, 1):
            ax2.axhline(s * limit, color="r", lw=0.8, ls="--")
    ax2.set_xlabel("time [s]")
    shown = [result.state_names[n] if isinstance(n, int) else n for n in names]
    ax1.set_ylabel("states [" + ", ".join(dict.fromkeys(
        "deg" if n in degrees else unit_of(n, units) for n in shown)) + "]")
    ax2.set_ylabel("input [" + ", ".join(sorted({unit_of(n, units) for n in result.input_names}))
                   + "]")
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_poles(groups: dict, *, title: str = "", ax=None):
    """Pole map: ``{label: complex array}`` in the complex plane."""
    plt = pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(5.5, 5))
    else:
        fig = ax.figure
    markers = "xo+sd^v"
    for k, (label, p) in enumerate(groups.items()):
        p = np.asarray(p)
        ax.plot(p.real, p.imag, markers[k % len(markers)], label=label, ms=8, mfc="none")
    ax.axvline(0, color="k", lw=0.5)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("Re s [rad/s]")
    ax.set_ylabel("Im s [rad/s]")
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def plot_sweep(x, series: dict, *, xlabel: str, ylabel: str, title: str = "", ax=None):
    """Curves ``{label: values}`` against a swept parameter (e.g. gains vs pole radius)."""
    plt = pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 4.2))
    else:
        fig = ax.figure
    for label, y in series.items():
        ax.plot(x, y, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def save_figures(makers: dict, directory) -> list:
    """Call each ``{file name: figure maker}``, save it as PNG in ``directory``, close it."""
    from pathlib import Path

    plt = pyplot()
    directory = Path(directory)
    paths = []
    for fname, make in makers.items():
        fig = make()
        path = directory / fname
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths
