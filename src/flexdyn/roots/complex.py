"""Certified complex roots of an entire function in a rectangle (argument principle).

``F`` is given in polar form -- ``F(s) -> (phase, log|F|)`` for an array of ``s`` -- so
that values of any magnitude are representable. The number of roots in a rectangle
is the winding number of ``F`` along its boundary, ``N = (1/2pi) sum Delta arg F``,
accumulated from samples refined until every step of the argument is below
``pi/4`` (a root close to the boundary shows up as a step that will not shrink, and
the rectangle is then moved slightly). Rectangles are split until each holds one
root (or is tiny and holds a multiple root); each single root is refined by the
secant method and must converge inside its own rectangle. So every root is
certified (its rectangle's winding number is one), none is missing (the counts
add up to the winding number of the whole region) and a false root cannot appear
(a root is only accepted inside a rectangle whose count is positive).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexdyn.errors import ConvergenceError, InputError

__all__ = ["ComplexRoot", "RootSearch", "roots_in_rectangle", "winding_number"]

_MAX_STEP = np.pi / 4


@dataclass(frozen=True)
class ComplexRoot:
    """A root with its multiplicity and the rectangle that certifies it."""

    value: complex
    multiplicity: int
    box: tuple          # (re_min, re_max, im_min, im_max)
    iterations: int


@dataclass(frozen=True)
class RootSearch:
    """All roots in a region and the bookkeeping that certifies them."""

    roots: tuple
    winding_number: int
    evaluations: int
    region: tuple


class _Counter:
    def __init__(self, F):
        self.F = F
        self.n = 0

    def __call__(self, s):
        s = np.asarray(s, dtype=complex)
        self.n += s.size
        with np.errstate(all="ignore"):
            return self.F(s)


def _edges(box):
    x0, x1, y0, y1 = box
    corners = [complex(x0, y0), complex(x1, y0), complex(x1, y1), complex(x0, y1)]
    return [(corners[i], corners[(i + 1) % 4]) for i in range(4)]


def winding_number(F, boxes, *, n0=32, max_points=40000, samples=None):
    """Winding numbers of ``F`` along the boundaries of several rectangles (batched).

    Samples are refined until every step of ``arg F`` is below ``pi/8``; then every
    interval is halved once more and the count must not change (a phase that wraps
    between two samples would otherwise go unnoticed). Returns an int array, -1 for a
    box whose boundary passes too close to a root.
    """
    F = F if isinstance(F, _Counter) else _Counter(F)
    params = [np.linspace(0.0, 4.0, 4 * n0 + 1) for _ in boxes]
    cache = [np.full(p.size, np.nan, complex) for p in params]
    logs = [np.full(p.size, np.nan) for p in params]
    verified = [None] * len(boxes)        # count at the previous (coarser) acceptance
    out = np.full(len(boxes), -1, dtype=int)
    pending = list(range(len(boxes)))
    while pending:
        pts, idx = [], []
        for b in pending:
            need = np.flatnonzero(np.isnan(cache[b]))
            idx.append(need)
            pts.append(_point(boxes[b], params[b][need]))
        allz = np.concatenate(pts) if pts else np.zeros(0, complex)
        ph, la = F(allz)
        k = 0
        nxt = []
        for b, ii in zip(pending, idx):
            m = ii.size
            p = ph[k:k + m]
            bad = ~np.isfinite(p) | ~np.isfinite(la[k:k + m]) | (np.abs(p) == 0)
            cache[b][ii] = np.where(bad, 0.0, p)
            logs[b][ii] = la[k:k + m]
            k += m
            vals = cache[b]
            if np.any(vals == 0):
                out[b] = -1          # F vanishes (or overflows) on the boundary
                continue
            d = np.angle(vals[1:] / vals[:-1])
            big = np.abs(d) > _MAX_STEP / 2
            t = params[b]
            if t.size > max_points:
                out[b] = -1
                continue
            if not np.any(big):
                total = np.sum(d) / (2 * np.pi)
                count = int(round(total))
                if abs(total - count) < 1e-3 and verified[b] == count:
                    out[b] = count
                    if samples is not None:
                        samples[b] = (_point(boxes[b], t), vals, logs[b])
                    continue
                verified[b] = count if abs(total - count) < 1e-3 else None
                big = np.ones(d.size, bool)      # verification: halve every interval
            else:
                verified[b] = None
            mids = 0.5 * (t[:-1] + t[1:])[big]
            newt = np.concatenate([t, mids])
            order = np.argsort(newt)
            params[b] = newt[order]
            cache[b] = np.concatenate([vals, np.full(mids.size, np.nan, complex)])[order]
            logs[b] = np.concatenate([logs[b], np.full(mids.size, np.nan)])[order]
            nxt.append(b)
        pending = nxt
    return out


def _moment_estimate(sample):
    """Root of a box holding one root: (1/2 pi i) closed-integral s dlog F, from samples."""
    z, ph, la = sample
    dlog = (la[1:] - la[:-1]) + 1j * np.angle(ph[1:] / ph[:-1])
    zm = 0.5 * (z[1:] + z[:-1])
    return complex(np.sum(zm * dlog) / (2j * np.pi))


def _point(box, t):
    """Boundary point at parameter t in [0, 4] (counter-clockwise from the lower left)."""
    x0, x1, y0, y1 = box
    t = np.asarray(t, dtype=float)
    e = np.minimum(np.floor(t).astype(int), 3)
    f = t - e
    re = np.select([e == 0, e == 1, e == 2, e == 3], [x0 + f * (x1 - x0), np.full_like(f, x1),
                                                      x1 - f * (x1 - x0), np.full_like(f, x0)])
    im = np.select([e == 0, e == 1, e == 2, e == 3], [np.full_like(f, y0), y0 + f * (y1 - y0),
                                                      np.full_like(f, y1), y1 - f * (y1 - y0)])
    return re + 1j * im


def _split(box, frac=0.5 + 1.0 / 64):
    x0, x1, y0, y1 = box
    xm = x0 + frac * (x1 - x0)
    ym = y0 + frac * (y1 - y0)
    return [(x0, xm, y0, ym), (xm, x1, y0, ym), (x0, xm, ym, y1), (xm, x1, ym, y1)]


def _secant(F, boxes, *, max_iter=60, starts=None):
    """Secant iterations from each box's centre (or ``starts``); returns roots and flags."""
    with np.errstate(all="ignore"):
        return _secant_impl(F, boxes, max_iter=max_iter, starts=starts)


def _secant_impl(F, boxes, *, max_iter, starts):
    boxes = list(boxes)
    c = np.array([complex(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3])) for b in boxes])
    size = np.array([max(b[1] - b[0], b[3] - b[2]) for b in boxes])
    if starts is not None:
        st = np.array(starts, dtype=complex)
        ok = np.isfinite(st) & np.array([b[0] <= z.real <= b[1] and b[2] <= z.imag <= b[3]
                                         for b, z in zip(boxes, st)])
        c = np.where(ok, st, c)
        size = np.where(ok, 1e-3 * size, size)
    s0 = c
    s1 = c + 0.05 * size * (1 + 0.5j)
    ph0, la0 = F(s0)
    ph1, la1 = F(s1)
    ref = la0.copy()
    f0 = ph0 * np.exp(la0 - ref)
    f1 = ph1 * np.exp(la1 - ref)
    done = np.zeros(len(boxes), bool)
    iters = np.zeros(len(boxes), int)
    scale = np.maximum(np.abs(c), size)
    for _ in range(max_iter):
        act = ~done
        if not np.any(act):
            break
        denom = f1[act] - f0[act]
        safe = np.where(denom != 0, denom, 1.0)
        step = np.where(denom != 0, f1[act] * (s1[act] - s0[act]) / safe, 0.0)
        s2 = s1[act] - step
        ph, la = F(s2)
        f2 = ph * np.exp(la - ref[act])
        iters[act] += 1
        idx = np.flatnonzero(act)
        converged = (np.abs(step) <= 4e-16 * scale[act]) | (f2 == 0) | \
            ((np.abs(step) <= 1e-13 * scale[act]) & (np.abs(f2) <= np.abs(f1[act])))
        s0[idx], f0[idx] = s1[idx], f1[idx]
        s1[idx], f1[idx] = s2, f2
        # rescale to keep values representable
        big = np.abs(f1[idx]) > 1e100
        if np.any(big):
            j = idx[big]
            f0[j] /= np.abs(f1[j])
            f1[j] /= np.abs(f1[j])
        done[idx[converged]] = True
        done[idx[~np.isfinite(s2)]] = True
    inside = np.array([b[0] <= z.real <= b[1] and b[2] <= z.imag <= b[3]
                       for b, z in zip(boxes, s1)])
    return s1, done & inside & np.isfinite(s1), iters


def roots_in_rectangle(F, region, *, min_size=None, max_boxes=20000,
                       conjugate_symmetric=False) -> RootSearch:
    """Every root of the entire function ``F`` in ``region = (re_min, re_max, im_min, im_max)``.

    With ``conjugate_symmetric`` (``F(conj s) = conj F(s)``, real coefficients) a simple
    root whose conjugate lies in its own certifying box is exactly real.

    Raises
    ------
    InputError
        For a region with zero or negative area.
    ConvergenceError
        If a root lies on the region's boundary or a search does not settle.
    """
    x0, x1, y0, y1 = (float(v) for v in region)
    if not (np.isfinite([x0, x1, y0, y1]).all() and x1 > x0 and y1 > y0):
        raise InputError(f"the region {region!r} has no area (need RE_MIN < RE_MAX and "
                         "IM_MIN < IM_MAX)", item="--region")
    F = _Counter(F)
    span = max(x1 - x0, y1 - y0)
    scale = max(span, abs(x0), abs(x1), abs(y0), abs(y1))
    min_size = min_size if min_size is not None else 1e-11 * scale
    box = (x0, x1, y0, y1)
    samples = {}
    total = int(winding_number(F, [box], samples=samples)[0])
    sample_of = {box: samples.get(0)}
    if total < 0:
        raise ConvergenceError(f"a root lies on (or extremely close to) the boundary of the "
                               f"region {region!r}", status="root-on-boundary",
                               advice="enlarge or shift the region slightly")
    roots = []
    active = [(box, total)] if total > 0 else []
    rounds = 0
    while active:
        rounds += 1
        if rounds > 200 or len(active) > max_boxes:
            raise ConvergenceError("the root search did not separate the roots",
                                   status="no-separation",
                                   advice="too many or too close eigenvalues in the region "
                                          "(an accumulation point?); shrink the region")
        singles = [b for b, n in active if n == 1]
        accepted = set()
        if singles:
            starts = [(_moment_estimate(sample_of[b]) if sample_of.get(b) is not None
                       else np.nan) for b in singles]
            z, ok, it = _secant(F, singles, starts=starts)
            for b, zz, good, k in zip(singles, z, ok, it):
                if good and conjugate_symmetric and abs(zz.imag) < min(-b[2], b[3]):
                    # F(conj s) = conj F(s): the conjugate of zz is in the same box, whose
                    # winding number is one, so the root is real
                    zz = complex(zz.real, 0.0)
                if good:
                    roots.append(ComplexRoot(value=complex(zz), multiplicity=1, box=b,
                                             iterations=int(k)))
                    accepted.add(b)
        children = []
        for b, n in active:
            if b in accepted:
                continue
            if max(b[1] - b[0], b[3] - b[2]) < min_size:
                c = complex(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]))
                roots.append(ComplexRoot(value=c, multiplicity=n, box=b, iterations=0))
                continue
            placed = False
            for dense in (1, 4):
                n_here = n if dense == 1 else int(winding_number(F, [b], n0=32 * dense)[0])
                for frac in (0.5 + 1.0 / 64, 0.5 - 1.0 / 37, 0.5 + 1.0 / 11):
                    kids = _split(b, frac)
                    ks = {}
                    w = winding_number(F, kids, samples=ks, n0=32 * dense)
                    if np.all(w >= 0) and int(np.sum(w)) == n_here:
                        for i, (k, m) in enumerate(zip(kids, w)):
                            if m > 0:
                                children.append((k, int(m)))
                                sample_of[k] = ks.get(i)
                        if n_here != n:
                            if b == box:
                                total = n_here
                            else:
                                raise ConvergenceError(
                                    "inconsistent root counts between a rectangle and its "
                                    "parts", status="inconsistent-count",
                                    advice="the function varies too fast; shrink the region")
                        placed = True
                        break
                if placed:
                    break
            if not placed:
                raise ConvergenceError(
                    f"the root counts of the rectangle Re [{b[0]:.6g}, {b[1]:.6g}] x Im "
                    f"[{b[2]:.6g}, {b[3]:.6g}] and of its parts disagree",
                    status="inconsistent-count",
                    advice="an accumulation point of eigenvalues (e.g. s = -1/eta for "
                           "Kelvin-Voigt damping) or a root close to the boundary; move or "
                           "shrink the region")
        active = children
    roots.sort(key=lambda r: (r.value.imag, r.value.real))
    if sum(r.multiplicity for r in roots) != total:
        raise ConvergenceError("the roots found do not add up to the winding number",
                               status="inconsistent-count")
    return RootSearch(roots=tuple(roots), winding_number=total, evaluations=F.n,
                      region=(x0, x1, y0, y1))
