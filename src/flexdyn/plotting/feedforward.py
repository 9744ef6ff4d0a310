"""Figures for the feed-forward study (:mod:`flexdyn.feedforward`).

Each function takes a results object and returns a matplotlib Figure:
``tracking`` (like the paper's Fig. 4), ``methods`` (all methods' errors),
``validation`` (Fig. 2: ``G~`` vs the FE prototype), ``zero_map``, ``convergence``.
"""

from __future__ import annotations

import textwrap

import numpy as np

from flexdyn.plotting import pyplot

__all__ = ["tracking", "methods", "validation", "zero_map", "convergence", "study_figures",
           "save"]


def save(fig, path, *, dpi=120):
    """Save and close a figure."""
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    pyplot().close(fig)


def _window(study):
    """Time window worth showing: from just before the earliest pre-action of a usable run
    to where every usable run has settled (its error below 1 % of its peak), plus 10 %."""
    usable = [(m, study.runs[_name(m)]) for m in study.metrics if m.usable]
    if not usable:
        run = next(iter(study.runs.values()))
        return run.t[0], run.t[-1]
    t0 = min(-m.pre_action_s for m, _ in usable)
    t_end = study.settings.reference.duration
    for _, run in usable:
        e = np.abs(run.error)
        peak = float(np.max(e)) if e.size else 0.0
        big = np.nonzero(e > 0.01 * peak)[0] if peak > 0 else np.zeros(0, int)
        if big.size:
            t_end = max(t_end, float(run.t[big[-1]]))
    t_end = min(t_end, float(usable[0][1].t[-1]))
    span = t_end - t0
    return t0 - 0.1 * span, t_end + 0.1 * span


def _name(m):
    return f"{m.method}+{m.loop}" if m.loop else m.method


def _styles(n):
    """Distinct colour and line style for each of ``n`` curves (no colour repeats before
    20 curves: tab20, solid / dashed alternating)."""
    plt = pyplot()
    cmap = plt.get_cmap("tab20")
    return [(cmap(i % 20), "-" if (i // 20) % 2 == 0 else "--") for i in range(n)]


def tracking(study, *, method: str = "steering", loop: str | None = None):
    """Tip position, tracking error and torque with feed-forward + feedback vs feedback alone."""
    plt = pyplot()
    loop = loop or study.default_loop
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7.5, 8))
    ff = study.runs.get(f"{method}+{loop}") or study.runs.get(method)
    fb = study.runs.get(f"feedback+{loop}")
    base = ff or fb
    ff_label = f"{method} + {loop}" if f"{method}+{loop}" in study.runs else method
    ax[0].plot(base.t, base.y_ref, "k--", lw=1.2, label="reference y*")
    if ff is not None:
        ax[0].plot(ff.t, ff.y, color="C0", lw=1.2, label=ff_label)
        ax[1].plot(ff.t, 1e3 * ff.error, color="C0", lw=1.1, label=ff_label)
        ax[2].plot(ff.t, ff.u, color="C0", lw=1.1, label=ff_label)
    if fb is not None:
        ax[0].plot(fb.t, fb.y, color="C1", lw=1.0, label=f"{loop} alone")
        ax2 = ax[1].twinx()
        ax2.plot(fb.t, 1e3 * fb.error, color="C1", lw=0.9, alpha=0.7)
        ax2.set_ylabel(f"{loop} alone error [mm]", color="C1")
        ax[2].plot(fb.t, fb.u, color="C1", lw=1.0, label=f"{loop} alone")
    ax[0].set_ylabel("tip position [m]")
    ax[1].set_ylabel(f"{ff_label} error [mm]")
    ax[2].set_ylabel("hub torque [N m]")
    ax[2].set_xlabel("time [s] (reference starts at 0)")
    for a in ax:
        a.grid(True, alpha=0.3)
    ax[0].legend(loc="best", fontsize=8)
    ax[2].legend(loc="best", fontsize=8)
    ax[0].set_title(f"{study.settings.name}: tracking with feed-forward and feedback "
                    "(cf. paper Fig. 4)")
    ax[2].set_xlim(*_window(study))
    fig.tight_layout()
    return fig


def methods(study):
    """``|y - y*|`` of every run (log scale); unusable runs are left out (listed)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8.5, 5))
    shown = [m for m in study.metrics if m.usable]
    left = [_name(m) for m in study.metrics if not m.usable]
    for (m, (color, ls)) in zip(shown, _styles(len(shown))):
        run = study.runs[_name(m)]
        tag = "" if m.loop is None else (" (stable)" if m.stable else " (UNSTABLE)")
        ax.semilogy(run.t, np.maximum(np.abs(run.error), 1e-12), color=color, ls=ls, lw=0.9,
                    label=_name(m) + tag)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("|tip error| [m]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    title = f"tracking error on the simulation plant ({study.plant_description.split(':')[0]})"
    if left:
        title += "\nnot shown (unusable): " + ", ".join(left)
    ax.set_title(title, fontsize=9)
    ax.set_xlim(*_window(study))
    fig.tight_layout()
    return fig


def validation(comparison):
    """Torque, tip response of ``G~`` and of the FE model, and their elastic parts."""
    plt = pyplot()
    c = comparison
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7.5, 7.5))
    ax[0].plot(c.t, c.u, lw=1.2)
    ax[0].set_ylabel("torque [N m]")
    ax[1].plot(c.t, c.y_fe, lw=1.6, label=c.plant_name)
    ax[1].plot(c.t, c.y_modal, "--", lw=1.2, label=f"G~ (N_m = {c.n_modes}, {c.form})")
    ax[1].set_ylabel("tip position [m]")
    ax[1].legend(fontsize=8)
    ax[2].plot(c.t, c.y_fe - c.y_rigid, lw=1.6, label=c.plant_name)
    ax[2].plot(c.t, c.y_modal - c.y_rigid, "--", lw=1.2, label="G~")
    ax[2].set_ylabel("elastic tip deflection [m]")
    ax[2].set_xlabel("time [s]")
    ax[2].legend(fontsize=8)
    for a in ax:
        a.grid(True, alpha=0.3)
    # wrapped, so that the layout fits a long title in the figure's width
    ax[0].set_title(textwrap.fill(f"G~ vs {c.plant_name} (cf. paper Fig. 2): relative RMS "
                                  f"difference {100 * c.rel_rms_total:.3f} %, elastic "
                                  f"{100 * c.rel_rms_elastic:.2f} %", 90), fontsize=9)
    fig.tight_layout()
    return fig


def zero_map(study):
    """z-plane: poles, zeros of the matched and ZOH models, zeros after the perturbation (27);
    left the whole picture (``|z| <= 2``), right a zoom on ``z = 1`` where the poles and
    zeros of the slow modes crowd."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.5))
    th = np.linspace(0, 2 * np.pi, 2000)
    p = study.nominal.poles
    zm = study.matched_model.zeros
    zz = study.zoh_model.zeros
    zp = study.design.model.zeros if (study.design is not None and study.epsilon) else None
    pts = [np.abs(v - 1.0) for v in (p, zm, zz) if v.size]
    near = np.concatenate(pts) if pts else np.array([0.1])
    near = near[(near > 0) & (near < 0.5)]
    r = 1.5 * float(np.max(near)) if near.size else 0.1
    for ax, (lo_x, hi_x, lo_y, hi_y) in zip(axes, ((-2, 2, -2, 2), (1 - r, 1 + r, -r, r))):
        ax.plot(np.cos(th), np.sin(th), "k-", lw=0.6)
        ax.plot(p.real, p.imag, "kx", label="poles")
        ax.plot(zm.real, zm.imag, "o", mfc="none", label="zeros, matched")
        ax.plot(zz.real, zz.imag, "s", mfc="none", label="zeros, ZOH")
        if zp is not None:
            ax.plot(zp.real, zp.imag, "^", mfc="none", label=f"zeros, eps = {study.epsilon:.3g}")
        ax.set_xlim(lo_x, hi_x)
        ax.set_ylim(lo_y, hi_y)
        ax.set_aspect("equal")
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("Re z")
        ax.set_ylabel("Im z")
    axes[0].legend(fontsize=8)
    axes[0].set_title("discrete poles and zeros (|z| <= 2 shown)")
    axes[1].set_title(f"zoom: |z - 1| <= {r:.3g}")
    fig.tight_layout()
    return fig


def convergence(table):
    """Error of ``G~`` against the transfer-matrix FRF versus ``N_m``."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for name, err in table.errors.items():
        ax.loglog(table.n_modes, err, "o-", label=name)
    ax.axhline(table.offset, color="0.6", ls=":", label="G0 L offset of (25)")
    ax.set_xlabel("N_m")
    ax.set_ylabel("max |G~ - G| / |G_flex(0)|")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("convergence of G~(s) to the transfer-matrix response")
    fig.tight_layout()
    return fig


def study_figures(study) -> dict:
    """All figures of a study, by name."""
    figs = {"tracking": tracking(study), "methods": methods(study),
            "validation": validation(study.validation), "zeros": zero_map(study)}
    if study.convergence is not None:
        figs["convergence"] = convergence(study.convergence)
    return figs
