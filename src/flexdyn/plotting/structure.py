"""Figures of structures (node-member graphs): mode shapes over the undeformed geometry."""

from __future__ import annotations

import numpy as np

from flexdyn.plotting import pyplot

__all__ = ["structure_modes"]


def structure_modes(result, *, modes=None, scale=0.15):
    """One panel per mode: the undeformed members (grey) and the mode shape (x-z plane for
    planar kinds, an x-y-z view for spatial ones), node translations scaled to ``scale``
    times the structure's size."""
    plt = pyplot()
    shown = [m for m in result if modes is None or m.number in modes]
    spatial = result.state == "spatial"
    n = len(shown)
    fig = plt.figure(figsize=(4.2 * n, 4.0))
    for k, m in enumerate(shown, start=1):
        ax = fig.add_subplot(1, n, k, projection="3d" if spatial else None)
        pts = np.concatenate([p for p, _ in m.members])
        size = float(np.max(np.ptp(pts, axis=0))) or 1.0
        for p, u in m.members:
            q = p + scale * size * u
            if spatial:
                ax.plot(p[:, 0], p[:, 1], p[:, 2], color="0.7", lw=1)
                ax.plot(q[:, 0], q[:, 1], q[:, 2], color="C0", lw=2)
            else:
                ax.plot(p[:, 0], p[:, 2], color="0.7", lw=1)
                ax.plot(q[:, 0], q[:, 2], color="C0", lw=2)
        if not spatial:
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("z [m]")
        ax.set_title(f"mode {m.number}: {m.omega / (2 * np.pi):.5g} Hz")
    fig.suptitle(f"{result.model_name}: mode shapes")
    fig.tight_layout()
    return fig
