"""Certified real eigenvalues from an exact counting function.

Given ``J(x)`` = number of eigenvalues strictly below ``x`` (non-decreasing, integer),
every eigenvalue in ``(lo, hi]`` is enclosed by bisection on ``J`` alone: an
interval ``[a, b]`` holds exactly ``J(b) - J(a)`` eigenvalues, so none can be missed
and none can be invented -- unlike sign-change or minimum searches on a
determinant, which miss double roots and report poles as roots. All active
intervals are bisected together (one batched call of ``J`` per round).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Bracket", "bisect_by_count"]


@dataclass(frozen=True)
class Bracket:
    """``multiplicity`` eigenvalues in ``[lower, upper]``; ``index`` is the first one's number."""

    lower: float
    upper: float
    multiplicity: int
    index: int

    @property
    def value(self) -> float:
        return 0.5 * (self.lower + self.upper)

    @property
    def half_width(self) -> float:
        return 0.5 * (self.upper - self.lower)


def bisect_by_count(count, lo: float, hi: float, *, rtol: float = 4e-15,
                    max_rounds: int = 400, j_lo=None, j_hi=None):
    """Enclose every eigenvalue in ``(lo, hi]``.

    Parameters
    ----------
    count : callable
        ``count(x: ndarray) -> ndarray[int]``, vectorized.
    lo, hi : float
        ``0 <= lo < hi``.
    rtol : float
        Stop when an interval's width is below ``rtol * upper`` (a few ulps).
    j_lo, j_hi : int, optional
        Known counts at ``lo`` and ``hi``.

    Returns
    -------
    brackets : list of Bracket
        Ascending; a multiplicity above one is a multiple eigenvalue (or a cluster
        narrower than ``rtol``).
    evaluations : int
        Number of ``count`` evaluations (points).
    """
    evals = 0
    if j_lo is None or j_hi is None:
        j = count(np.array([lo, hi], dtype=float))
        evals += 2
        j_lo, j_hi = int(j[0]), int(j[1])
    a = np.array([lo], dtype=float)
    b = np.array([hi], dtype=float)
    ja = np.array([j_lo], dtype=np.int64)
    jb = np.array([j_hi], dtype=np.int64)
    keep = jb > ja
    a, b, ja, jb = a[keep], b[keep], ja[keep], jb[keep]
    for _ in range(max_rounds):
        active = (b - a) > rtol * b
        if not np.any(active):
            break
        aa, bb = a[active], b[active]
        geometric = (aa > 0) & (bb > 4.0 * aa)
        mid = np.where(geometric, np.sqrt(aa * bb), 0.5 * (aa + bb))
        # guard against midpoints that do not move (adjacent floats)
        stuck = (mid <= aa) | (mid >= bb)
        jm = count(mid)
        evals += mid.size
        jm = np.clip(jm, ja[active], jb[active])   # rounding may break monotonicity
        # left halves and right halves
        na = np.concatenate([aa, mid, a[~active]])
        nb = np.concatenate([mid, bb, b[~active]])
        nja = np.concatenate([ja[active], jm, ja[~active]])
        njb = np.concatenate([jm, jb[active], jb[~active]])
        if np.any(stuck):
            # cannot split further: keep the original interval
            s = np.flatnonzero(stuck)
            na[s], nb[s], nja[s], njb[s] = aa[s], bb[s], ja[active][s], jb[active][s]
            k = len(aa) + s
            nja[k] = njb[k]  # drop the duplicate (empty) right half
        keep = njb > nja
        a, b, ja, jb = na[keep], nb[keep], nja[keep], njb[keep]
        order = np.argsort(a)
        a, b, ja, jb = a[order], b[order], ja[order], jb[order]
        if np.all(stuck):
            break
    brackets = [Bracket(lower=float(x), upper=float(y), multiplicity=int(q - p), index=int(p))
                for x, y, p, q in zip(a, b, ja, jb)]
    return brackets, evals
