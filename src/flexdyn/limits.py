"""Size limits checked before any allocation, so that a typo (``--count 1000000000``) or a
hostile file (a YAML alias bomb) gets one line naming the limit instead of exhausting the
machine's memory.

Each limit is far above what the analyses are used for and low enough that the work it
allows fits in a few hundred megabytes. They are checked where the user's number enters
(command-line options, model files); :func:`check_limit` raises the one-line error.
"""

from __future__ import annotations

from flexdyn.errors import InputError

__all__ = ["MAX_FREQUENCIES", "MAX_MODE", "MAX_POINTS_PER_MEMBER", "MAX_OMEGA_POINTS",
           "MAX_MODAL_MODES", "MAX_YAML_NODES", "MAX_LUMPED_POINTS", "MAX_SIMULATION_SAMPLES",
           "check_limit", "limit_message"]

#: natural frequencies in one call (``--count``; about 1 s and 10 MB at the limit)
MAX_FREQUENCIES = 100_000
#: highest mode number of a mode shape (``--mode``)
MAX_MODE = 1_000
#: points per member of a mode shape (``--points``)
MAX_POINTS_PER_MEMBER = 10_000
#: frequencies of one frequency response (``--omega MIN:MAX:POINTS``; ~2 kB each)
MAX_OMEGA_POINTS = 100_000
#: modes (pairs) of an exported modal state-space model (``export-ss --modes``)
MAX_MODAL_MODES = 200
#: nodes of a YAML document after its aliases are expanded (a 1.3 kB alias bomb expands
#: to millions of elements)
MAX_YAML_NODES = 1_000_000
#: frequency points of a lumped model's FRF figure (``lumped --points``)
MAX_LUMPED_POINTS = 100_000
#: samples of one simulated time history (feed-forward ``settle`` / sampling time)
MAX_SIMULATION_SAMPLES = 100_000


def limit_message(value, *, limit, what) -> str:
    """``got VALUE; flexdyn's limit on WHAT is LIMIT`` (the one wording of every limit)."""
    return f"got {value}; flexdyn's limit on {what} is {limit}"


def check_limit(value: int, *, limit: int, item: str, what: str, low: int = 1,
                source: str | None = None) -> int:
    """Return ``value`` if ``low <= value <= limit``; else raise a one-line InputError.

    Examples
    --------
    >>> check_limit(5, limit=10, item="--count", what="the number of frequencies")
    5
    >>> check_limit(11, limit=10, item="--count", what="the number of frequencies")
    Traceback (most recent call last):
    ...
    flexdyn.errors.InputError: --count: got 11; flexdyn's limit on the number of frequencies is 10
    """
    if value > limit:
        raise InputError(limit_message(value, limit=limit, what=what), source=source, item=item)
    if value < low:
        raise InputError(f"at least {low} {what}, got {value}", source=source, item=item)
    return value
