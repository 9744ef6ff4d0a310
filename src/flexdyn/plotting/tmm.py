"""Figures for transfer-matrix results: Bode, Nyquist (polar), Popov (modified polar),
mode shapes. Each function takes a results object and returns the matplotlib Figure."""

from __future__ import annotations

import numpy as np

from flexdyn.plotting import pyplot

__all__ = ["bode", "nyquist", "popov", "mode_shapes", "save"]


def _hz(omega):
    return np.asarray(omega) / (2 * np.pi)


def save(fig, path, *, dpi=130):
    """Save and close a figure."""
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    pyplot().close(fig)


def bode(frf, *, title=None, resonances=None):
    """Log-magnitude and phase against frequency (Hz, log scale)."""
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5))
    f = _hz(frf.omega)
    mag = frf.magnitude
    with np.errstate(divide="ignore"):
        a1.semilogx(f, 20 * np.log10(mag), lw=1.2)
    a1.set_ylabel(f"|H| [dB re 1 {frf.units}]")
    a2.semilogx(f, frf.phase_deg, lw=1.2)
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("frequency [Hz]")
    if resonances is not None:
        for w in resonances:
            for ax in (a1, a2):
                ax.axvline(w / (2 * np.pi), color="0.8", lw=0.6, zorder=0)
    for ax in (a1, a2):
        ax.grid(True, which="both", alpha=0.3)
    a1.set_title(title or f"{frf.model_name}: {frf.label}")
    fig.tight_layout()
    return fig


def nyquist(frf, *, title=None):
    """Polar plot: Im H against Re H, arrows in the direction of increasing frequency."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    h = frf.response
    ok = np.isfinite(h)
    ax.plot(h.real[ok], h.imag[ok], lw=1.2)
    ax.plot([0], [0], "k+")
    ax.set_xlabel(f"Re H [{frf.units}]")
    ax.set_ylabel(f"Im H [{frf.units}]")
    ax.set_title(title or f"Nyquist: {frf.label}")
    ax.grid(True, alpha=0.3)
    ax.axis("equal")
    fig.tight_layout()
    return fig


def popov(frf, *, title=None):
    """Modified polar (Popov) plot: ``omega Im H`` against ``Re H``.

    Used with the Popov criterion for a nonlinear element in the loop (Book 1976,
    Table 1, III.A.3): the system is absolutely stable for sector nonlinearities
    ``[0, k]`` if a straight line through ``-1/k`` leaves the locus on its right.
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 5.0))
    h = frf.response
    ok = np.isfinite(h)
    ax.plot(h.real[ok], (frf.omega * h.imag)[ok], lw=1.2)
    ax.set_xlabel(f"Re H [{frf.units}]")
    ax.set_ylabel(f"omega Im H [{frf.units} rad/s]")
    ax.set_title(title or f"Popov (modified polar): {frf.label}")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


_MODE_LABELS = {"w": "w, deflection [m]", "psi": "psi, slope [rad]", "M": "M, moment [N m]",
                "V": "V, shear [N]"}


def mode_shapes(shapes, *, title=None, quantities=("w",)):
    """Deformed arm for each mode (one row per quantity, one curve per mode), axes in SI
    units for the stated normalization (max |w| = 1 m, or unit modal mass)."""
    plt = pyplot()
    rows = len(quantities)
    fig, axes = plt.subplots(rows, 1, sharex=True, figsize=(7, 2.6 * rows + 0.6), squeeze=False)
    modes = list(shapes)
    per_kg = bool(modes) and modes[0].normalization == "mass"
    for ax, q in zip(axes[:, 0], quantities):
        for m in modes:
            ax.plot(m.x, getattr(m, q), lw=1.3,
                    label=f"mode {m.number}: {m.omega / (2 * np.pi):.4g} Hz")
        ax.axhline(0, color="k", lw=0.5)
        label = _MODE_LABELS.get(q, q)
        ax.set_ylabel(label.replace("]", " / kg^0.5]") if per_kg else label, fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="best")
    axes[-1, 0].set_xlabel("x along the arm [m]")
    scale = "unit modal mass (1 kg)" if per_kg else "max |w| = 1 m"
    axes[0, 0].set_title(title or f"{shapes.model_name}: mode shapes, scaled to {scale}")
    fig.tight_layout()
    return fig


def time_response(resp, *, title=None, ax=None):
    """Impulse or step response against time, with its error estimate."""
    plt = pyplot()
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(7, 3.6))
    ax.plot(resp.t, resp.y, lw=1.3)
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"{resp.label} [{resp.units}]")
    ax.set_title(title or f"{resp.model_name}: {resp.kind} response (error estimate "
                 f"{resp.error_estimate:.1e})")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def eigenvalue_map(ev, *, title=None, ax=None, hz=False):
    """Eigenvalues in the s-plane with the search region."""
    plt = pyplot()
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(6, 5))
    k = 1 / (2 * np.pi) if hz else 1.0
    ax.plot(ev.values.real * k, ev.values.imag * k, "x", ms=8, mew=2)
    x0, x1, y0, y1 = (v * k for v in ev.region)
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.6", lw=0.8)
    ax.axvline(0, color="k", lw=0.5)
    unit = "Hz" if hz else "rad/s"
    ax.set_xlabel(f"Re s [{unit}]")
    ax.set_ylabel(f"Im s [{unit}]")
    ax.set_title(title or f"{ev.model_name}: {len(ev.values)} certified eigenvalues")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def root_locus(sweep, *, title=None, ax=None, hz=False, annotate=True):
    """Connected eigenvalue loci of a parameter sweep (upper half plane)."""
    plt = pyplot()
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(6.5, 5))
    k = 1 / (2 * np.pi) if hz else 1.0
    for L in sweep.loci:
        ok = np.isfinite(L)
        if not np.any(ok):
            continue
        line, = ax.plot(L.real[ok] * k, L.imag[ok] * k, "-", lw=1.0)
        ax.plot(L.real[ok] * k, L.imag[ok] * k, ".", color=line.get_color(), ms=5)
        if ok[0]:       # the open circle marks the parameter's first value only
            ax.plot(L.real[0] * k, L.imag[0] * k, "o", mfc="none", color=line.get_color(), ms=7)
        else:           # a locus that enters the region later starts with a triangle
            i0 = np.flatnonzero(ok)[0]
            ax.plot(L.real[i0] * k, L.imag[i0] * k, "^", mfc="none", color=line.get_color(),
                    ms=6)
    ax.axvline(0, color="k", lw=0.5)
    unit = "Hz" if hz else "rad/s"
    ax.set_xlabel(f"Re s [{unit}]")
    ax.set_ylabel(f"Im s [{unit}]")
    v = sweep.values
    ax.set_title(title or f"{sweep.model_name}: root locus, {sweep.path} = {v[0]:g} (o) to "
                 f"{v[-1]:g} (^: enters the region later)", fontsize=10)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def fft_samples(resp, *, title=None, max_points=4096):
    """Real and imaginary parts of the sampled frequency response fed to the inverse FFT
    (Book 1976, Fig. 7b), on the window line ``s = sigma + i k dw``.

    With more than a few thousand samples (an impulse response over 2^17 frequencies)
    a linear axis squeezes everything of interest into its first pixels: the axis is then
    logarithmic in ``k`` and every sample is kept in a decade-uniform thinning."""
    plt = pyplot()
    omega, H = resp.samples
    n = omega.size
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 4.5))
    if n > max_points:
        k = np.unique(np.geomspace(1, n - 1, max_points).astype(int))
        for a in (a1, a2):
            a.set_xscale("log")
    else:
        k = np.arange(n)
    a1.plot(k, H.real[k], lw=0.9)
    a2.plot(k, H.imag[k], lw=0.9)
    fed = "H(s)/s" if resp.kind == "step" else "H(s)"
    a1.set_ylabel(f"Re {fed}")
    a2.set_ylabel(f"Im {fed}")
    a2.set_xlabel(f"sample k (omega = k x {omega[1] - omega[0]:.4g} rad/s, sigma = "
                  f"{resp.sigma:.4g} 1/s; {n} samples"
                  + (", log axis)" if n > max_points else ")"))
    a1.set_title(title or f"{resp.model_name}: frequency-response samples arranged for the FFT")
    for a in (a1, a2):
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig


def _equal_3d(ax, points):
    """Equal scaling of the three axes: a cube of limits around the points, drawn as a
    cube (matplotlib's 3-D axes otherwise stretch each axis to the same length)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    half = 0.5 * float(np.max(hi - lo)) or 0.5
    mid = 0.5 * (lo + hi)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))


def deformed_arm(shapes, *, title=None, scale=None):
    """Each mode drawn as the deformed arm: the x-z plane for planar frames, 3-D for
    spatial chains (undeformed in grey)."""
    plt = pyplot()
    modes = list(shapes)
    spatial = modes[0].state_names and "v" in modes[0].state_names
    n = len(modes)
    cols = min(n, 3)
    rows = int(np.ceil(n / cols))
    fig = plt.figure(figsize=(4.2 * cols, 3.8 * rows))
    for i, m in enumerate(modes, start=1):
        P, D = m.position, m.displacement
        span = float(np.max(np.ptp(P, axis=0))) or 1.0
        k = scale if scale is not None else 0.2 * span / (np.max(np.linalg.norm(D, axis=1)) or 1)
        if spatial:
            ax = fig.add_subplot(rows, cols, i, projection="3d")
            ax.plot(P[:, 0], P[:, 1], P[:, 2], color="0.7", lw=1.0)
            Q = P + k * D
            ax.plot(Q[:, 0], Q[:, 1], Q[:, 2], lw=1.6)
            _equal_3d(ax, np.vstack([P, Q]))
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            ax.set_zlabel("z [m]")
        else:
            ax = fig.add_subplot(rows, cols, i)
            ax.plot(P[:, 0], P[:, 2], color="0.7", lw=1.0)
            Q = P + k * D
            ax.plot(Q[:, 0], Q[:, 2], lw=1.6)
            ax.set_xlabel("x [m]")
            ax.set_ylabel("z [m]")
            ax.set_aspect("equal", adjustable="datalim")
            ax.grid(True, alpha=0.3)
        ax.set_title(f"mode {m.number}: {m.omega / (2 * np.pi):.4g} Hz", fontsize=9)
    fig.suptitle(title or f"{shapes.model_name}: mode shapes (deformed arm)", fontsize=10)
    fig.tight_layout()
    return fig


def frequency_sweep(fs, *, title=None, hz=True):
    """Natural frequencies against the swept parameter (one line per mode)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    k = 1 / (2 * np.pi) if hz else 1.0
    for j in range(fs.omega.shape[1]):
        ax.plot(fs.values, fs.omega[:, j] * k, "o-", ms=3, lw=1.1, label=f"mode {j + 1}")
    ax.set_xlabel(fs.path)
    ax.set_ylabel(f"natural frequency [{'Hz' if hz else 'rad/s'}]")
    ax.set_yscale("log")
    ax.set_title(title or f"{fs.model_name}: certified natural frequencies", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig
