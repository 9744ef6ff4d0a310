"""Progress on long work, on stderr.

Two forms: a tqdm bar, drawn only when stderr is a terminal; and, when asked for
(``--progress``), one plain line per stage or finished step -- readable in a CI log or
with stdout redirected, where a bar would be silent or garbled.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager

__all__ = ["progress", "Stages"]


class _Lines:
    """``update(n)`` prints ``DESC: k/TOTAL`` on stderr."""

    def __init__(self, total, desc):
        self.total, self.desc, self.n = total, desc, 0

    def update(self, n=1):
        self.n += n
        of = f"/{self.total}" if self.total else ""
        print(f"{self.desc}: {self.n}{of} done", file=sys.stderr, flush=True)

    def close(self):
        pass


@contextmanager
def progress(total: int | None, *, desc: str, enabled: bool | None = None,
             lines: bool = False):
    """Yield an object with ``update(n)``.

    Parameters
    ----------
    total : int or None
        Number of steps, if known.
    desc : str
        Label shown before the bar or at the start of each line.
    enabled : bool or None
        Force the bar on/off; ``None`` means "only if stderr is a terminal".
    lines : bool
        Print one line per finished step instead of a bar (whatever stderr is).
    """
    if lines:
        bar = _Lines(total, desc)
    else:
        from tqdm import tqdm

        # no monitor thread: a thread that does not block SIGTERM/SIGINT can take the
        # signal away from the main thread, which then may not notice it while it waits
        # (CPython only acts on a signal in the main thread)
        tqdm.monitor_interval = 0
        disable = (not sys.stderr.isatty()) if enabled is None else (not enabled)
        bar = tqdm(total=total, desc=desc, disable=disable, file=sys.stderr, leave=False)
    try:
        yield bar
    finally:
        bar.close()


class Stages:
    """One line per stage of a command on stderr, with the elapsed time (``--progress``).

    Examples
    --------
    >>> s = Stages("flexdyn eigenvalues", enabled=False)
    >>> s("model loaded")            # silent unless enabled
    """

    def __init__(self, desc: str, *, enabled: bool):
        import time

        self.desc, self.enabled, self._t0, self._clock = desc, enabled, time.perf_counter(), \
            time.perf_counter

    def __call__(self, message: str) -> None:
        if self.enabled:
            print(f"{self.desc}: {message} ({self._clock() - self._t0:.1f} s)",
                  file=sys.stderr, flush=True)
