"""The result object returned by every Gans case."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

__all__ = ["CaseResult"]


def _fmt(v) -> str:
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_fmt(x) for x in np.ravel(np.asarray(v, dtype=object))) + "]"
    if isinstance(v, complex) or isinstance(v, np.complexfloating):
        z = complex(v)
        return f"{z.real:.6g}{z.imag:+.6g}j"
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.6g}"
    return str(v)


@dataclass(frozen=True, eq=False)
class CaseResult:
    """Key numbers and figure makers of one worked case.

    Attributes
    ----------
    name : str
        Command-line name (``flexdyn case NAME``).
    title : str
        Book reference, e.g. "S3 crane: 5 m move (Gans §8.3.1)".
    numbers : dict
        Ordered key numbers (floats, arrays, complex arrays).
    figures : dict
        ``{file name: callable returning a matplotlib figure}``; called only by
        :meth:`plot` so that computing a case never imports matplotlib.
    results : dict
        Underlying result objects (simulations, modal results …).
    """

    name: str
    title: str
    numbers: dict
    figures: dict = field(default_factory=dict)
    results: dict = field(default_factory=dict)
    notes: tuple = ()

    def report(self) -> str:
        """Human-readable lines: title, then ``key: value``."""
        lines = [self.title]
        width = max((len(k) for k in self.numbers), default=0)
        for k, v in self.numbers.items():
            lines.append(f"  {k:<{width}} : {_fmt(v)}")
        for n in self.notes:
            lines.append(f"  note: {n}")
        return "\n".join(lines)

    def plot(self, directory: str | Path) -> list[Path]:
        """Write every figure as PNG into ``directory`` (delegates to
        :func:`flexdyn.plotting.control.save_figures`); returns the paths."""
        from flexdyn.plotting.control import save_figures

        return save_figures(self.figures, Path(directory))

    def to_dict(self) -> dict[str, Any]:
        """Numbers as JSON-friendly values (complex → [re, im])."""
        def conv(v):
            a = np.asarray(v)
            if np.iscomplexobj(a):
                return np.stack([a.real, a.imag], axis=-1).tolist()
            return a.tolist() if a.ndim else a.item()

        return {"name": self.name, "title": self.title,
                "numbers": {k: conv(v) for k, v in self.numbers.items()}}


Maker = Callable[[], Any]
