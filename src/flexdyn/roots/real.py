"""Certified real eigenvalues from an exact counting function.

Given ``J(x)`` = number of eigenvalues strictly below ``x`` (non-decreasing, integer),
every eigenvalue in ``(lo, hi]`` is enclosed by bisection on ``J`` alone: an
interval ``[a, b]`` holds exactly ``J(b) - J(a)`` eigenvalues, so none can be missed
and none can be invented -- unlike sign-change or minimum searches on a
determinant, which miss double roots and report poles as roots. All active
intervals are bisected together (one batched call of ``J`` per round).

Three stages, each batched over all intervals:

* :func:`bisect_by_count` -- isolation (each interval holds one eigenvalue, or is a
  narrow cluster);
* :func:`illinois` -- superlinear refinement of isolated eigenvalues on a function with
  one sign change in each interval (the entire characteristic function);
* :func:`certify_brackets` -- the count *with rounding-error bounds* at both ends of
  every enclosure; an end whose count is not certain is moved outward until it is, and
  the enclosures follow from the certified counts alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Bracket", "bisect_by_count", "illinois", "brent", "certify_brackets",
           "refine_by_count"]


@dataclass(frozen=True)
class Bracket:
    """``multiplicity`` eigenvalues in ``[lower, upper]``; ``index`` is the first one's number."""

    lower: float
    upper: float
    multiplicity: int
    index: int
    #: best estimate (default: the enclosure's midpoint; one outside the enclosure is
    #: replaced by the nearest end)
    estimate: float | None = None
    #: estimates of each of the ``multiplicity`` eigenvalues of a cluster (``None``: all
    #: at ``value``)
    estimates: tuple | None = None

    def values(self):
        """``multiplicity`` estimates (a cluster's separate ones when known)."""
        if self.estimates is not None and len(self.estimates) == self.multiplicity:
            return [float(v) for v in self.estimates]
        return [self.value] * self.multiplicity

    @property
    def value(self) -> float:
        if self.estimate is not None:
            # an estimate the certified counts put outside: the nearest certified end
            return min(max(self.estimate, self.lower), self.upper)
        return 0.5 * (self.lower + self.upper)

    @property
    def half_width(self) -> float:
        return 0.5 * (self.upper - self.lower)


def bisect_by_count(count, lo: float, hi: float, *, rtol: float = 4e-15,
                    max_rounds: int = 400, j_lo=None, j_hi=None, isolate: bool = False):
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
    isolate : bool
        Stop splitting an interval as soon as it holds a single eigenvalue.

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
        if isolate:
            active &= (jb - ja) > 1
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


def illinois(value, brackets, *, rtol: float = 4e-15, max_iter: int = 80,
             tail: float = 0.0):
    """Refine isolated (multiplicity one) brackets by the Illinois method.

    ``value(x) -> (sign, log|f|)`` must change sign exactly once in each such bracket
    (the entire characteristic function does at a simple eigenvalue). Brackets whose ends
    do not show a sign change are returned unchanged (certification decides); others are
    shrunk to ``rtol`` or until the function's rounding noise stops the iteration. With
    ``tail > 0`` the iteration stops once at most that fraction of the brackets is still
    active (the slow ones are left, narrowed as far as they got, to a later stage: one
    batched evaluation per round serves every bracket, so a few slow ones cost as much
    as all).
    """
    simple = [i for i, b in enumerate(brackets) if b.multiplicity == 1]
    if not simple:
        return list(brackets)
    a = np.array([brackets[i].lower for i in simple])
    b = np.array([brackets[i].upper for i in simple])
    sv, lv = value(np.concatenate([a, b]))
    m = a.size
    sa, sb, la, lb = np.sign(sv[:m]), np.sign(sv[m:]), lv[:m], lv[m:]
    ok = (sa * sb < 0) & np.isfinite(la) & np.isfinite(lb)
    last = np.zeros(m, dtype=int)
    stall = np.zeros(m, dtype=int)
    done = ~ok
    for _ in range(max_iter):
        act = ~done & ((b - a) > rtol * b)
        if not np.any(act) or np.count_nonzero(act) < tail * m:
            break
        i = np.flatnonzero(act)
        with np.errstate(over="ignore", invalid="ignore"):
            t = 1.0 / (1.0 + np.exp(lb[i] - la[i]))
        c = a[i] + (b[i] - a[i]) * t
        bis = ~np.isfinite(c) | (c <= a[i]) | (c >= b[i]) | (stall[i] >= 3)
        c = np.where(bis, 0.5 * (a[i] + b[i]), c)
        stall[i] = np.where(bis, 0, stall[i])
        # no representable point strictly inside: the bracket is as narrow as it gets
        flat = (c <= a[i]) | (c >= b[i])
        done[i[flat]] = True
        sc, lc = value(c)
        sc = np.sign(sc)
        w0 = b[i] - a[i]
        zero = ((sc == 0) | ~np.isfinite(lc)) & ~flat
        to_a = (sc == sa[i]) & ~zero & ~flat
        to_b = (sc == sb[i]) & ~zero & ~flat
        # exact zero (or no value): the root is c
        a[i[zero]] = c[zero]
        b[i[zero]] = c[zero]
        done[i[zero]] = True
        ia, ib = i[to_a], i[to_b]
        # Illinois: halve the retained end's value when the same end is kept twice
        lb[ia] = np.where(last[ia] == 1, lb[ia] - np.log(2.0), lb[ia])
        la[ib] = np.where(last[ib] == -1, la[ib] - np.log(2.0), la[ib])
        a[ia], la[ia], last[ia] = c[to_a], lc[to_a], 1
        b[ib], lb[ib], last[ib] = c[to_b], lc[to_b], -1
        stall[i] = np.where((b[i] - a[i]) > 0.5 * w0, stall[i] + 1, 0)
    out = list(brackets)
    for k, j in enumerate(simple):
        if ok[k]:
            br = brackets[j]
            out[j] = Bracket(lower=float(a[k]), upper=float(b[k]), multiplicity=1,
                             index=br.index)
    return out


def brent(value, brackets, *, rtol: float = 4e-15, max_iter: int = 80, tail: float = 0.0):
    """Refine isolated (multiplicity one) brackets by Brent's method, all brackets batched.

    Brent's method (R. P. Brent, *Algorithms for Minimization without Derivatives*, 1973,
    ch. 4; the form of Press et al., *Numerical Recipes*, 2nd ed., sec. 9.3, ``zbrent``):
    inverse quadratic interpolation through the last three points, or the secant through
    two, accepted only when it falls well inside the bracket and shrinks the step faster
    than bisection, else bisection; a step is at least ``tol1 = 2 eps |b| + rtol |b| / 2``
    toward the bracket's other end, so the bracket itself (not only the iterate) collapses.
    Order about 1.8 per evaluation against Illinois' 1.4, and no one-sided stalls.

    ``value(x) -> (sign, log|f|)`` as for :func:`illinois` (ratios of values are formed
    from the logarithms, so values of any magnitude interpolate). Brackets whose ends show
    no sign change, and clusters, are returned unchanged; ``tail`` as for :func:`illinois`.
    A sign is only a guide here: the count certifies the result.
    """
    simple = [i for i, br in enumerate(brackets) if br.multiplicity == 1]
    if not simple:
        return list(brackets)
    lo = np.array([brackets[i].lower for i in simple])
    hi = np.array([brackets[i].upper for i in simple])
    sv, lv = value(np.concatenate([lo, hi]))
    m = lo.size
    a, b = lo.copy(), hi.copy()
    sa, sb = np.sign(sv[:m]), np.sign(sv[m:])
    la, lb = lv[:m].astype(float), lv[m:].astype(float)
    ok = (sa * sb < 0) & np.isfinite(la) & np.isfinite(lb)
    c, sc, lc = a.copy(), sa.copy(), la.copy()
    d = b - a
    e = d.copy()
    done = ~ok
    eps = np.finfo(float).eps

    def ratio(s1, l1, s2, l2):          # f1 / f2
        return s1 * s2 * np.exp(np.clip(l1 - l2, -700.0, 700.0))

    for _ in range(max_iter):
        # keep the root between b and c
        same = ~done & (sb == sc)
        c[same], sc[same], lc[same] = a[same], sa[same], la[same]
        d[same] = e[same] = b[same] - a[same]
        # b is the best point: |f(b)| <= |f(c)|
        sw = ~done & (lc < lb)
        a[sw], sa[sw], la[sw] = b[sw], sb[sw], lb[sw]
        b[sw], sb[sw], lb[sw] = c[sw], sc[sw], lc[sw]
        c[sw], sc[sw], lc[sw] = a[sw], sa[sw], la[sw]
        tol1 = 2.0 * eps * np.abs(b) + 0.5 * rtol * np.abs(b)
        xm = 0.5 * (c - b)
        done |= (np.abs(xm) <= tol1) | (sb == 0) | ~np.isfinite(lb)
        act = np.flatnonzero(~done)
        if act.size == 0 or act.size < tail * m:
            break
        i = act
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            s = ratio(sb[i], lb[i], sa[i], la[i])
            q_ = ratio(sa[i], la[i], sc[i], lc[i])
            r = ratio(sb[i], lb[i], sc[i], lc[i])
            two = a[i] == c[i]
            p = np.where(two, 2.0 * xm[i] * s,
                         s * (2.0 * xm[i] * q_ * (q_ - r) - (b[i] - a[i]) * (r - 1.0)))
            q = np.where(two, 1.0 - s, (q_ - 1.0) * (r - 1.0) * (s - 1.0))
            q = np.where(p > 0, -q, q)
            p = np.abs(p)
            min1 = 3.0 * xm[i] * q - np.abs(tol1[i] * q)
            min2 = np.abs(e[i] * q)
            interp = (np.abs(e[i]) >= tol1[i]) & (la[i] > lb[i]) & np.isfinite(p) \
                & np.isfinite(q) & (2.0 * p < np.minimum(min1, min2))
            step = np.where(interp, p / np.where(q == 0, 1.0, q), xm[i])
        e[i] = np.where(interp, d[i], xm[i])
        d[i] = step
        a[i], sa[i], la[i] = b[i], sb[i], lb[i]
        b[i] = b[i] + np.where(np.abs(d[i]) > tol1[i], d[i], np.copysign(tol1[i], xm[i]))
        sn, ln = value(b[i])
        sb[i], lb[i] = np.sign(sn), np.asarray(ln, dtype=float)
    out = list(brackets)
    for k, j in enumerate(simple):
        if ok[k]:
            x, y = min(b[k], c[k]), max(b[k], c[k])
            out[j] = Bracket(lower=float(max(x, lo[k])), upper=float(min(y, hi[k])),
                             multiplicity=1, index=brackets[j].index)
    return out


def refine_by_count(count, brackets, *, rtol: float = 4e-15, max_rounds: int = 200,
                    points: int = 1):
    """Continue k-section on the count inside every bracket (batched), to ``rtol``.

    Each round evaluates the count at ``points`` equally spaced interior points of every
    active bracket (all brackets in one batch) and keeps the part that still holds the
    bracket's eigenvalues: the new lower end is the last point whose count is at most the
    bracket's index, the new upper end the first whose count reaches index plus
    multiplicity. A round divides a width by ``points + 1``. The count's pivots carry the
    eigenvalue's position to the last digits the arithmetic allows; a function value (the
    characteristic determinant) is noisier near member poles, so the last digits come from
    the count.
    """
    if not brackets:
        return []
    a = np.array([b.lower for b in brackets])
    b = np.array([b.upper for b in brackets])
    ja = np.array([br.index for br in brackets], dtype=np.int64)
    jb = ja + np.array([br.multiplicity for br in brackets], dtype=np.int64)
    done = np.zeros(a.size, dtype=bool)
    frac = np.arange(1, points + 1) / (points + 1.0)
    for _ in range(max_rounds):
        act = np.flatnonzero(((b - a) > rtol * b) & ~done)
        if act.size == 0:
            break
        pts = a[act, None] + (b[act] - a[act])[:, None] * frac[None, :]
        moving = np.all((pts > a[act, None]) & (pts < b[act, None]), axis=1)
        done[act[~moving]] = True
        act, pts = act[moving], pts[moving]
        if act.size == 0:
            break
        jm = np.asarray(count(pts.ravel())).reshape(pts.shape)
        below = jm <= ja[act, None]        # the eigenvalues lie above these points
        above = jm >= jb[act, None]        # ... below these
        # last point below and first point above (counts are monotone up to rounding)
        k_lo = np.where(below.any(axis=1), points - 1 - np.argmax(below[:, ::-1], axis=1), -1)
        k_hi = np.where(above.any(axis=1), np.argmax(above, axis=1), points)
        new_a = np.where(k_lo >= 0, pts[np.arange(act.size), np.maximum(k_lo, 0)], a[act])
        new_b = np.where(k_hi < points, pts[np.arange(act.size), np.minimum(k_hi, points - 1)],
                         b[act])
        # a cluster that the points separate, or counts out of order: stop there
        split = k_hi < k_lo
        stuck = (new_a == a[act]) & (new_b == b[act])
        a[act[~split]] = new_a[~split]
        b[act[~split]] = new_b[~split]
        done[act[split | stuck]] = True
    return [Bracket(lower=float(x), upper=float(y), multiplicity=br.multiplicity,
                    index=br.index) for x, y, br in zip(a, b, brackets)]


#: distances (in units of the refined bracket's width) tried at once in the first round
FIRST_ROUND = 8.0 ** np.arange(6)


def certify_brackets(certified, brackets, *, lo: float, hi: float, j_lo: int, j_hi: int,
                     max_rounds: int = 80, lean: bool = False):
    """Enclosures from certified counts at the brackets' ends.

    Parameters
    ----------
    certified : callable
        ``certified(x) -> (J, certain)``, vectorized.
    brackets : list of Bracket
        Ascending, disjoint (from isolation and refinement with an uncertified count).
    lo, hi : float
        Points whose counts ``j_lo``, ``j_hi`` are already certified.
    lean : bool
        Spend as few evaluations as possible (for programs whose evaluations are costly
        compared with a round's overhead): the first round tries every end where it is,
        and an end that is not certain is moved once to where its margin ratio says it
        should be (a pivot that vanishes at the eigenvalue grows about linearly with the
        distance from it while its error bound stays), instead of trying every end at
        :data:`FIRST_ROUND` distances at once; an end that had to move is tightened by
        one more such prediction instead of three points.

    Returns
    -------
    brackets : list of Bracket
        Every bracket's ends have certain counts; the multiplicities are their
        differences; a bracket whose end had to move is *widened* (possibly merged with a
        neighbour, then reported as one enclosure holding both); eigenvalues that the
        uncertified count put elsewhere are enclosed by certified bisection.
    widened : int
        Number of enclosures that were widened.
    """
    if not brackets:
        return [], 0
    pts = [(lo, j_lo, True, 0)]
    for b in brackets:
        pts.append((b.lower, None, False, -1))
        pts.append((b.upper, None, False, +1))
    pts.append((hi, j_hi, True, 0))
    x = np.array([p[0] for p in pts])
    direction = np.array([p[3] for p in pts])
    J = np.array([p[1] if p[1] is not None else -1 for p in pts], dtype=np.int64)
    known = np.array([p[2] for p in pts])
    width0 = np.array([max(b.upper - b.lower, 8 * np.finfo(float).eps * b.upper)
                       for b in brackets for _ in range(2)])
    width = np.concatenate([[0.0], width0, [0.0]])
    moved = np.zeros(x.size, dtype=bool)
    step = np.maximum(width, 1e-14 * np.abs(x))     # current outward step of each point
    x_prev = x.copy()                               # last uncertain position
    ends = np.flatnonzero(~known)
    est = np.concatenate([[lo], [b.value for b in brackets for _ in range(2)], [hi]])
    ratio = np.zeros(x.size)
    predicted = np.zeros(x.size, dtype=bool)
    looped = np.zeros(x.size, dtype=bool)
    if lean and ends.size:
        _lean_first_rounds(certified, x, J, known, ratio, moved, predicted, x_prev, step,
                           est, direction, ends, lo, hi, j_lo, j_hi)
    elif ends.size:
        # first round: every end at several distances at once (one batch), the innermost
        # certain one kept -- most ends are settled here
        cand = np.clip(x[ends, None] + direction[ends, None] * step[ends, None] *
                       FIRST_ROUND[None, :], lo, hi)
        try:        # a cheap screen (no re-evaluation of what is not certain) if offered
            j, ok = certified(cand.ravel(), reevaluate=False)[:2]
        except TypeError:
            j, ok = certified(cand.ravel())[:2]
        j, ok = np.asarray(j).reshape(cand.shape), np.asarray(ok).reshape(cand.shape)
        anyok = ok.any(axis=1)
        k = np.argmax(ok, axis=1)
        rows = np.arange(ends.size)
        hit = ends[anyok]
        kk = k[anyok]
        x[hit] = cand[rows[anyok], kk]
        J[hit] = j[rows[anyok], kk]
        known[hit] = True
        inner = kk > 0
        moved[hit[inner]] = True
        x_prev[hit[inner]] = cand[rows[anyok][inner], kk[inner] - 1]
        miss = ends[~anyok]
        moved[miss] = True
        x_prev[miss] = x[miss] = cand[rows[~anyok], -1]
        step[miss] = step[miss] * FIRST_ROUND[-1]
        J[ends[(x[ends] <= lo)]], known[ends[(x[ends] <= lo)]] = j_lo, True
        J[ends[(x[ends] >= hi)]], known[ends[(x[ends] >= hi)]] = j_hi, True
    expect = np.concatenate([[j_lo], [v for b in brackets for v in
                                      (b.index, b.index + b.multiplicity)], [j_hi]])
    for _ in range(max_rounds):
        _outside(x, J, known, moved, looped, x_prev, step, direction, expect, width, lo, hi,
                 j_lo, j_hi)
        todo = np.flatnonzero(~known)
        if todo.size == 0:
            break
        try:
            j, ok, ratio_ = certified(x[todo], ratio=True)
        except TypeError:                           # a counter without margins
            j, ok = certified(x[todo])
            ratio_ = np.full(todo.size, 4.0)
        J[todo] = j
        known[todo] = ok
        ratio[todo] = ratio_
        bad = todo[~ok]
        if bad.size == 0:
            continue        # (ends certain on the wrong side move on in the next round)
        moved[bad] = True
        looped[bad] = True
        # the margin grows about linearly with the distance from the eigenvalue: move so
        # far that it should suffice (at least doubling the step), never by more than 1000x
        r = ratio_[~ok]
        grow = np.clip(2.0 * np.where(np.isfinite(r), r, 1000.0), 2.0, 1000.0)
        x_prev[bad] = x[bad]
        step[bad] = step[bad] * grow
        x[bad] = np.clip(x[bad] + direction[bad] * step[bad], lo, hi)
        # a point pushed onto lo or hi takes their certified count
        at_lo, at_hi = bad[x[bad] <= lo], bad[x[bad] >= hi]
        J[at_lo], known[at_lo] = j_lo, True
        J[at_hi], known[at_hi] = j_hi, True
    # tighten: bisect between the last uncertain position and the certain one (a few
    # batched rounds; each halves the overshoot of the last outward step)
    tight = np.flatnonzero(moved & known & (x > lo) & (x < hi))
    if lean and tight.size:
        _lean_tighten(certified, x, J, ratio, est, direction, tight[~predicted[tight]],
                      x_prev, looped)
    elif tight.size:
        # one batched round: three points between the last uncertain position and the
        # certain one, the innermost certain one (with the same count) kept
        f = np.array([0.25, 0.5, 0.75])
        trial = x_prev[tight, None] + (x[tight] - x_prev[tight])[:, None] * f[None, :]
        try:        # the cheap screen: a point it does not certify is simply not used
            j, ok = certified(trial.ravel(), reevaluate=False)[:2]
        except TypeError:
            j, ok = certified(trial.ravel())[:2]
        j, ok = np.asarray(j).reshape(trial.shape), np.asarray(ok).reshape(trial.shape)
        good = ok & (j == J[tight, None])
        anyg = good.any(axis=1)
        kg = np.argmax(good, axis=1)
        x[tight[anyg]] = trial[np.flatnonzero(anyg), kg[anyg]]
    if not np.all(known):
        from flexdyn.errors import NumericalError

        raise NumericalError("the count could not be certified near "
                             f"{x[~known][0]:.6g} (pivots too ill-conditioned in double "
                             "precision)", status="uncertain-count",
                             advice="the model is too ill-conditioned at this frequency")
    # intervals between consecutive certain points, in order of position
    order = np.argsort(x, kind="stable")
    xs, Js = x[order], J[order]
    if np.any(np.diff(Js) < 0):
        from flexdyn.errors import NumericalError

        raise NumericalError("certified counts are not monotone (a rounding-error bound "
                             "failed)", status="inconsistent-count",
                             advice="report this model: it defeats the error analysis")
    out, widened = [], 0
    brk_of = {}
    for i in range(len(pts)):
        brk_of[i] = (i - 1) // 2 if 0 < i < len(pts) - 1 else None
    for p in range(len(xs) - 1):
        m = int(Js[p + 1] - Js[p])
        if m <= 0:
            continue
        a_, b_ = float(xs[p]), float(xs[p + 1])
        i0, i1 = order[p], order[p + 1]
        same = brk_of[i0] is not None and brk_of[i0] == brk_of[i1] and direction[i0] == -1
        if same:
            if moved[i0] or moved[i1]:
                widened += 1
            src = brackets[brk_of[i0]]
            out.append(Bracket(lower=a_, upper=b_, multiplicity=m, index=int(Js[p]),
                               estimate=src.value if m == src.multiplicity else None))
        else:
            widened += 1
            # merged brackets (ends widened past each other): one certified enclosure for
            # the cluster, keeping each eigenvalue's estimate from the refinement when they
            # account for it exactly
            inside = [br for br in brackets if a_ <= br.value <= b_]
            ests = [v for br in inside for v in br.values()]
            if len(ests) == m:
                out.append(Bracket(lower=a_, upper=b_, multiplicity=m, index=int(Js[p]),
                                   estimates=tuple(sorted(ests))))
            else:
                # the uncertified count put eigenvalues elsewhere: enclose them again with
                # certified counts only
                out.extend(_certified_bisection(certified, a_, b_, int(Js[p]), int(Js[p + 1])))
    return out, widened


#: lean certification: an end whose predicted distance is this many times the median of
#: all predicted distances is first tried at the median (with re-evaluation)
FAR = 100.0

#: an end whose certain count shows its eigenvalue outside the refined bracket (the
#: uncertified count's rounding put it there) moves outward by this many bracket widths,
#: growing by this factor each round
OUTSIDE_STEP = 64.0


def _outside(x, J, known, moved, looped, x_prev, step, direction, expect, width, lo, hi,
             j_lo, j_hi):
    """Ends certain with a count that puts their bracket's eigenvalue beyond them (upper
    end: ``J < index + multiplicity``; lower end: ``J > index``): the end becomes the
    bracket's other end where that is exact (``J`` equals the other end's expected count,
    a certified, tighter bound) and moves outward, uncertain again, to be evaluated in the
    next round; its step grows geometrically (arrays updated in place). Certified
    bisection of the whole gap to the next bracket would cost dozens of rounds."""
    n = x.size
    up = np.arange(2, n - 1, 2)
    low = up - 1
    for me, other, sign in ((up, low, +1), (low, up, -1)):
        wrong = known[me] & ((J[me] - expect[me]) * sign < 0)
        if not np.any(wrong):
            continue
        me, other = me[wrong], other[wrong]
        # the eigenvalue is beyond ``me``: ``me`` is a certified bound on the other side
        swap = J[me] == expect[other]
        o, m_ = other[swap], me[swap]
        x[o], J[o], known[o] = x[m_], J[m_], True
        x_prev[me] = x[me]
        step[me] = np.maximum(step[me] * OUTSIDE_STEP, OUTSIDE_STEP * width[me])
        x[me] = np.clip(x[me] + direction[me] * step[me], lo, hi)
        known[me] = False
        moved[me] = True
        looped[me] = True
        # a point pushed onto lo or hi takes their certified count
        at_lo, at_hi = me[x[me] <= lo], me[x[me] >= hi]
        J[at_lo], known[at_lo] = j_lo, True
        J[at_hi], known[at_hi] = j_hi, True


#: lean certification: an end that is not certain moves to this many times its margin
#: ratio times its distance from the eigenvalue's estimate
PREDICT = 2.0
#: ... and an end certain with a margin ratio below :data:`TIGHT_ABOVE` is tried once at
#: this many times its ratio times its distance (where the ratio should be about 0.8)
TIGHTEN = 1.25
TIGHT_ABOVE = 0.6


def _screen(certified, x):
    """``(J, certain, ratio)`` by the cheap screen (no re-evaluation) where offered."""
    try:
        j, ok, ratio = certified(x, ratio=True, reevaluate=False)
    except TypeError:
        try:
            j, ok, ratio = certified(x, ratio=True)
        except TypeError:
            j, ok = certified(x)
            ratio = np.full(np.size(x), 4.0)
    return np.asarray(j), np.asarray(ok, dtype=bool), np.asarray(ratio, dtype=float)


def _predicted(x, est, direction, idx, factor, lo, hi):
    """Ends ``idx`` at ``factor`` times their distance from their estimate (at least a
    few ulps), kept within ``[lo, hi]``."""
    dist = np.maximum(np.abs(x[idx] - est[idx]), 8 * np.finfo(float).eps * np.abs(x[idx]))
    return np.clip(est[idx] + direction[idx] * dist * factor, lo, hi)


def _lean_first_rounds(certified, x, J, known, ratio, moved, predicted, x_prev, step, est,
                       direction, ends, lo, hi, j_lo, j_hi):
    """The cheap screen at every bracket's lower end, then at the predicted distance for
    the ends that are not certain (arrays updated in place). (The refined brackets are a
    few ulps wide: a long chain's ends are almost never certain there, and the two ends of
    a bracket -- the same eigenvalue, the same slope -- need about the same distance, so
    one screen per bracket predicts both.)"""
    first = ends[direction[ends] < 0]
    J[first], known[first], ratio[first] = _screen(certified, x[first])
    miss = ends[~known[ends] | (direction[ends] > 0)]
    if not miss.size:
        return
    # the distance needed is about ratio x distance; near the eigenvalue the pivot is
    # rounding noise and its ratio can be far too large or too small
    eps8 = 8 * np.finfo(float).eps
    dist_all = np.maximum(np.abs(x - est), eps8 * np.abs(x))
    need = np.full(x.size, np.inf)
    r = ratio[first]
    need[first] = np.where(np.isfinite(r), r, 1e3) * dist_all[first]
    need[2:-1:2] = need[1:-1:2]                         # the upper ends: their partner's
    dist = dist_all[miss]
    grow = np.clip(PREDICT * need[miss] / dist, 2.0, 1e9)
    cand = _predicted(x, est, direction, miss, grow, lo, hi)
    # an end predicted far beyond the others (a near-singular pivot amid the sweep makes
    # its margin grow with the distance squared) is first tried at a typical distance with
    # the count's re-evaluation in other forms, where such a pivot is not a pivot
    rel = np.abs(cand - est[miss]) / np.abs(est[miss])
    far = rel > FAR * np.median(rel)
    if np.any(far):
        f = miss[far]
        near = _predicted(x, est, direction, f,
                          np.maximum(np.median(rel) * np.abs(est[f]) / dist_all[f], 2.0),
                          lo, hi)
        try:
            jn, okn, rn = certified(near, ratio=True)
        except TypeError:
            jn, okn = certified(near)[:2]
            rn = np.full(near.size, 4.0)
        okn = np.asarray(okn, dtype=bool)
        if np.any(okn):
            g = f[okn]
            x_prev[g] = x[g]
            x[g], J[g], known[g], ratio[g] = near[okn], np.asarray(jn)[okn], True, \
                np.asarray(rn)[okn]
            moved[g] = True
            keep = ~np.isin(miss, g)
            miss, cand = miss[keep], cand[keep]
            if not miss.size:
                return
    x_prev[miss] = x[miss]
    step[miss] = np.maximum(step[miss], np.abs(cand - x[miss]))
    x[miss] = cand
    moved[miss] = True
    J[miss], known[miss], ratio[miss] = _screen(certified, cand)
    # an end certain with a margin ratio near one needs no tightening
    predicted[miss] = known[miss] & (ratio[miss] > TIGHT_ABOVE)
    J[miss[cand <= lo]], known[miss[cand <= lo]] = j_lo, True
    J[miss[cand >= hi]], known[miss[cand >= hi]] = j_hi, True


def _lean_tighten(certified, x, J, ratio, est, direction, idx, x_prev, looped):
    """Ends ``idx`` (certain, moved) tried where their margin ratio says the margin just
    suffices and, for those the prediction did not settle (``looped``: a pivot that does
    not follow the linear law), also halfway (geometrically) back to their last uncertain
    position; each keeps the innermost candidate the cheap screen certifies with the same
    count."""
    eps8 = 8 * np.finfo(float).eps
    cand, owner = [], []
    r = ratio[idx]
    near = idx[r <= TIGHT_ABOVE]
    if near.size:
        cand.append(_predicted(x, est, direction, near,
                               np.maximum(TIGHTEN * ratio[near], 1e-3), -np.inf, np.inf))
        owner.append(near)
    back = idx[looped[idx]]
    if back.size:
        d = np.maximum(np.abs(x[back] - est[back]), eps8 * np.abs(x[back]))
        dp = np.maximum(np.abs(x_prev[back] - est[back]), eps8 * np.abs(x[back]))
        ok_ = dp < d
        back, d, dp = back[ok_], d[ok_], dp[ok_]
        cand.append(est[back] + direction[back] * np.sqrt(d * dp))
        owner.append(back)
    if not cand:
        return
    cand, owner = np.concatenate(cand), np.concatenate(owner)
    j, ok, _ = _screen(certified, cand)
    good = ok & (j == J[owner])
    for c, o in zip(cand[good], owner[good]):
        if abs(c - est[o]) < abs(x[o] - est[o]):
            x[o] = c


def _certified_bisection(certified, a, b, ja, jb, rtol=4e-15, max_rounds=200):
    """Bisection on the certified count; a midpoint whose count is not certain is moved,
    and an interval whose interior has no certain point is kept as it is."""
    stack = [(a, b, ja, jb)]
    out = []
    for _ in range(max_rounds * 8):
        if not stack:
            break
        a_, b_, ja_, jb_ = stack.pop()
        if (b_ - a_) <= rtol * b_ or jb_ - ja_ == 0:
            if jb_ > ja_:
                out.append(Bracket(lower=a_, upper=b_, multiplicity=jb_ - ja_, index=ja_))
            continue
        cands = a_ + (b_ - a_) * np.array([0.5, 0.381966, 0.618034, 0.25, 0.75])
        j, ok = certified(cands)
        good = np.flatnonzero(ok)
        if good.size == 0:
            out.append(Bracket(lower=a_, upper=b_, multiplicity=jb_ - ja_, index=ja_))
            continue
        c, jc = float(cands[good[0]]), int(j[good[0]])
        stack.append((c, b_, jc, jb_))
        stack.append((a_, c, ja_, jc))
    out.sort(key=lambda br: br.lower)
    return out
