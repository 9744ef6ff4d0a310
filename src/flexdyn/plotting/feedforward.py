"""Figures for the feed-forward study (:mod:`flexdyn.feedforward`).

Each function takes a results object and returns a matplotlib Figure:
``tracking`` (like the paper's Fig. 4), ``methods`` (all methods' errors),
``validation`` (Fig. 2: ``G~`` vs the FE prototype), ``zero_map``, ``convergence``.
"""

from __future__ import annotations

import numpy as np

from flexdyn.plotting import pyplot

__all__ = ["tracking", "methods", "validation", "zero_map", "convergence", "study_figures",
           "save"]


def save(fig, path, *, dpi=120):
    """Save and close a figure."""
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    pyplot().close(fig)


def _window(study):
    """Time window worth showing: from just before the earliest pre-action to the end."""
    pre = max((m.pre_action_s for m in study.metrics if m.peak_torque < 1e3), default=0.0)
    run = next(iter(study.runs.values()))
    return -pre - 0.3, run.t[-1]


def tracking(study, *, method: str = "steering"):
    """Tip position, tracking error and torque with feed-forward + PD vs PD alone."""
    plt = pyplot()
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7.5, 8))
    ff = study.runs.get(f"{method}+pd")
    fb = study.runs.get("feedback+pd")
    base = ff or fb
    ax[0].plot(base.t, base.y_ref, "k--", lw=1.2, label="reference y*")
    if ff is not None:
        ax[0].plot(ff.t, ff.y, lw=1.2, label=f"{method} + PD")
        ax[1].plot(ff.t, 1e3 * ff.error, lw=1.1, label=f"{method} + PD")
        ax[2].plot(ff.t, ff.u, lw=1.1, label=f"{method} + PD")
    if fb is not None:
        ax[0].plot(fb.t, fb.y, lw=1.0, label="PD alone")
        ax2 = ax[1].twinx()
        ax2.plot(fb.t, 1e3 * fb.error, color="C1", lw=0.9, alpha=0.7)
        ax2.set_ylabel("PD alone error [mm]", color="C1")
        ax[2].plot(fb.t, fb.u, lw=1.0, label="PD alone")
    ax[0].set_ylabel("tip position [m]")
    ax[1].set_ylabel(f"{method} + PD error [mm]")
    ax[2].set_ylabel("hub torque [N m]")
    ax[2].set_xlabel("time [s] (reference starts at 0)")
    for a in ax:
        a.grid(True, alpha=0.3)
    ax[0].legend(loc="best", fontsize=8)
    ax[2].legend(loc="best", fontsize=8)
    ax[0].set_title(f"{study.settings.name}: tracking with feed-forward and PD (cf. paper Fig. 4)")
    ax[2].set_xlim(*_window(study))
    fig.tight_layout()
    return fig


def methods(study):
    """``|y - y*|`` of every run (log scale)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for name, run in study.runs.items():
        ax.semilogy(run.t, np.maximum(np.abs(run.error), 1e-12), lw=0.9, label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("|tip error| [m]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("tracking error on the FE plant")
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
    ax[1].plot(c.t, c.y_fe, lw=1.6, label=f"FE ({c.n_elements} elements)")
    ax[1].plot(c.t, c.y_modal, "--", lw=1.2, label=f"G~ (N_m = {c.n_modes}, {c.form})")
    ax[1].set_ylabel("tip position [m]")
    ax[1].legend(fontsize=8)
    ax[2].plot(c.t, c.y_fe - c.y_rigid, lw=1.6, label="FE")
    ax[2].plot(c.t, c.y_modal - c.y_rigid, "--", lw=1.2, label="G~")
    ax[2].set_ylabel("elastic tip deflection [m]")
    ax[2].set_xlabel("time [s]")
    ax[2].legend(fontsize=8)
    for a in ax:
        a.grid(True, alpha=0.3)
    ax[0].set_title(f"G~ vs FE (cf. paper Fig. 2): relative RMS difference "
                    f"{100 * c.rel_rms_total:.3f} %, elastic {100 * c.rel_rms_elastic:.2f} %")
    fig.tight_layout()
    return fig


def zero_map(study):
    """z-plane: poles, zeros of the matched and ZOH models, zeros after the perturbation (27)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 6))
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), "k-", lw=0.6)
    p = study.nominal.poles
    ax.plot(p.real, p.imag, "kx", label="poles")
    zm = study.matched_model.zeros
    ax.plot(zm.real, zm.imag, "o", mfc="none", label="zeros, matched")
    zz = study.zoh_model.zeros
    ax.plot(zz.real, zz.imag, "s", mfc="none", label="zeros, ZOH")
    if study.design is not None and study.epsilon:
        zp = study.design.model.zeros
        ax.plot(zp.real, zp.imag, "^", mfc="none", label=f"zeros, eps = {study.epsilon:.3g}")
    lim = 2.0
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("discrete poles and zeros (|z| <= 2 shown)")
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
