"""The lean strategy of :func:`natural_frequencies` (long chains, many modes: fewer
evaluations, more rounds) against closed forms, and its certification logic on a counter
whose pivots are known exactly.

Which bugs these catch: a count cut at ``count`` that drops a frequency or certifies the
completeness bound on the wrong side of the next one; a predicted end placed on the wrong
side of its eigenvalue (containment fails); tightening that keeps a point whose count
differs; pairing of a bracket's two ends that mixes brackets.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest

import flexdyn.analysis.frequencies as freq
from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.model import Beam, Chain
from flexdyn.roots.real import Bracket, certify_brackets


def cantilever_roots(n):
    """sqrt(omega) of the unit cantilever: cos x cosh x = -1 (40 digits, mpmath)."""
    with mp.workdps(40):
        return np.array([float(mp.findroot(lambda x: mp.cos(x) + 1 / mp.cosh(x),
                                           (2 * k - 1) * mp.pi / 2)) for k in range(1, n + 1)])


def test_a_cantilever_in_400_pieces_takes_the_lean_path_and_holds(monkeypatch):
    """Uniform unit cantilever cut into 400 equal members, 12 modes (12 x 7 x 400 points x
    operations per round: the lean strategy). Reference: the roots of cos x cosh x = -1;
    each inside its enclosure, values within 1e-13 (measured 1.2e-14), none missing
    (complete below the bound, and the bound below the 13th frequency)."""
    seen = {}
    real = freq.certify_brackets

    def spy(*a, **k):
        seen["lean"] = k.get("lean")
        return real(*a, **k)

    monkeypatch.setattr(freq, "certify_brackets", spy)
    n = 400
    chain = Chain([Beam(length=1.0 / n, EI=1.0, mass_per_length=1.0)] * n,
                  left="clamped", right="free")
    res = natural_frequencies(chain, count=12)
    assert seen["lean"] is True
    ref = cantilever_roots(13) ** 2
    assert res.omega.size == 12
    assert np.all((res.lower <= ref[:12]) & (ref[:12] <= res.upper))
    np.testing.assert_allclose(res.omega, ref[:12], rtol=1e-13)
    assert ref[11] < res.bound < ref[12]


class PivotCounter:
    """A counter whose only small pivot is ``(x - root)`` scaled: ``J`` = number of roots
    below ``x``; the margin ratio at ``x`` is ``B / |x - nearest root|`` relative (the
    linear law), with a second, ill-conditioned pivot of ratio 0.95..0.99 near the roots
    listed in ``stiff`` (not following that law), and noise below ``1e-14`` relative
    (where the pivot's value is rounding and its ratio means nothing)."""

    def __init__(self, roots, B, stiff=()):
        self.roots = np.asarray(roots, dtype=float)
        self.B = B
        self.stiff = set(stiff)
        self.rng = np.random.default_rng(1)
        self.calls = 0

    def __call__(self, x, ratio=False, reevaluate=True):
        x = np.atleast_1d(np.asarray(x, dtype=float))
        self.calls += x.size
        J = np.searchsorted(self.roots, x, side="left")
        k = np.argmin(np.abs(x[:, None] - self.roots[None, :]), axis=1)
        d = np.abs(x - self.roots[k]) / self.roots[k]
        noisy = d < 1e-14
        r = self.B / np.maximum(d, 1e-300)
        r[noisy] = self.B / (10.0 ** self.rng.uniform(-17, -13, noisy.sum()))
        for i in np.flatnonzero(np.isin(k, list(self.stiff))):
            if d[i] < 1e-6:
                r[i] = max(r[i], 0.99 if reevaluate is False else 0.95)
        ok = r < 1.0
        return (J, ok, r) if ratio else (J, ok)


@pytest.mark.parametrize("stiff", [(), (3, 7)])
def test_lean_certification_contains_every_root_and_stays_near_the_minimum(stiff):
    """Every enclosure holds its root; ends are within a factor 4 of the least certifiable
    distance ``B`` (relative) where the linear law holds; the counter is called at most
    6 times per end (the old first round alone tried 6 distances per end)."""
    roots = np.cumsum(1.0 + np.arange(12) * 0.37)
    B = 3e-10
    cnt = PivotCounter(roots, B, stiff)
    # refined brackets a few ulps wide around each root (as Illinois leaves them)
    brs = [Bracket(lower=float(np.nextafter(r, 0) * (1 - 2e-16)),
                   upper=float(np.nextafter(r, np.inf) * (1 + 2e-16)),
                   multiplicity=1, index=i) for i, r in enumerate(roots)]
    out, widened = certify_brackets(cnt, brs, lo=0.5, hi=roots[-1] + 1.0, j_lo=0,
                                    j_hi=roots.size, lean=True)
    assert [b.index for b in out] == list(range(roots.size))
    lower = np.array([b.lower for b in out])
    upper = np.array([b.upper for b in out])
    assert np.all((lower < roots) & (roots < upper))
    rel = np.maximum(roots - lower, upper - roots) / roots
    assert np.all(rel >= B)                      # the counter certifies nothing closer
    linear = np.array([i not in stiff for i in range(roots.size)])
    assert np.all(rel[linear] <= 4 * B)
    assert widened == roots.size
    assert cnt.calls <= 6 * 2 * roots.size
