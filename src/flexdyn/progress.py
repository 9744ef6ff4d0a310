"""Progress bars for long work (tqdm on stderr, silent when not a terminal)."""

from __future__ import annotations

from contextlib import contextmanager
import sys

__all__ = ["progress"]


@contextmanager
def progress(total: int | None, *, desc: str, enabled: bool | None = None):
    """Yield an object with ``update(n)``; draws a bar on a terminal only.

    Parameters
    ----------
    total : int or None
        Number of steps, if known.
    desc : str
        Label shown before the bar.
    enabled : bool or None
        Force the bar on/off; ``None`` means "only if stderr is a terminal".
    """
    from tqdm import tqdm

    disable = (not sys.stderr.isatty()) if enabled is None else (not enabled)
    bar = tqdm(total=total, desc=desc, disable=disable, file=sys.stderr, leave=False)
    try:
        yield bar
    finally:
        bar.close()
