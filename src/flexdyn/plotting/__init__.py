"""All matplotlib code of flexdyn lives in this package.

Numerical modules never import matplotlib; results objects' ``.plot()`` methods
delegate here. Modules: one per area (e.g. ``plotting.tmm`` for transfer-matrix
results, ``plotting.lumped``, ``plotting.slew``).
"""

from __future__ import annotations

__all__ = ["pyplot", "FIGURE_SUFFIXES"]


def pyplot():
    """Return ``matplotlib.pyplot`` using the non-interactive Agg backend when no display."""
    import os

    import matplotlib

    if not os.environ.get("DISPLAY") and not os.environ.get("MPLBACKEND"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


#: file suffixes a figure can be saved to (matplotlib's Agg, PDF, SVG and PS backends)
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".svgz", ".eps", ".ps", ".jpg", ".jpeg", ".tif",
                   ".tiff", ".webp")
