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


def test_misplaced_brackets_are_certified_outward_not_by_bisection_of_the_gap():
    """Refined brackets just *below* their roots (by 1e-10 relative: the uncertified
    count's rounding put them there, as in a 400-piece cantilever's 13th mode): every
    enclosure still holds its root, the estimate is the certified end nearest the root
    (within 2e-10), and the ends move outward in a few rounds (at most 8 calls per end;
    certified bisection of the gap to the next bracket took about 40 sequential rounds
    of 5 points). Catches: a wrong-side end left for the gap's bisection, a moved end
    that loses its certified count, an estimate outside the enclosure."""
    roots = np.cumsum(1.0 + np.arange(10) * 0.29)
    cnt = PivotCounter(roots, 1e-12)
    shift = 1.0 - 1e-10
    brs = [Bracket(lower=float(r * shift * (1 - 4e-16)), upper=float(r * shift),
                   multiplicity=1, index=i, estimate=float(r * shift))
           for i, r in enumerate(roots)]
    out, _ = certify_brackets(cnt, brs, lo=0.5, hi=roots[-1] + 1.0, j_lo=0,
                              j_hi=roots.size, lean=True)
    assert [b.index for b in out] == list(range(roots.size))
    lower = np.array([b.lower for b in out])
    upper = np.array([b.upper for b in out])
    assert np.all((lower < roots) & (roots < upper))
    values = np.array([b.value for b in out])
    np.testing.assert_allclose(values, roots, rtol=2e-10)
    assert np.all((lower <= values) & (values <= upper))
    assert cnt.calls <= 8 * 2 * roots.size


def _sin_exp(x):
    """``(sign, log|f|)`` of ``f(x) = sin(x) exp(20 x)`` (values up to 1e800: only ratios
    formed from the logarithms can interpolate them)."""
    x = np.asarray(x, dtype=float)
    return np.sign(np.sin(x)), np.log(np.abs(np.sin(x))) + 20.0 * x


def test_brent_brackets_roots_to_the_last_digits_in_few_evaluations():
    """Roots ``k pi`` of ``sin(x) exp(20 x)`` (closed form), brackets ``[k pi - 1.3,
    k pi + 0.9]``: every result contains its root, is at most 4e-15 relative wide (plus
    4 ulps), and Brent needs at most 19 evaluations per bracket (measured 18.0, as
    ``scipy.optimize.brentq`` on the same function; Illinois 30.2). A wrong
    interpolation formula would fall back to bisection (about 50 per bracket); a lost
    bracket end would miss the root."""
    from flexdyn.roots.real import brent, illinois

    k = np.arange(1, 31)
    roots = k * np.pi
    brs = [Bracket(lower=float(r - 1.3), upper=float(r + 0.9), multiplicity=1, index=i)
           for i, r in enumerate(roots)]
    calls = {"brent": 0, "illinois": 0}

    def counted(name):
        def f(x):
            calls[name] += np.size(x)
            return _sin_exp(x)
        return f

    out = brent(counted("brent"), brs, rtol=4e-15)
    lower = np.array([b.lower for b in out])
    upper = np.array([b.upper for b in out])
    assert np.all((lower <= roots) & (roots <= upper))
    assert np.all(upper - lower <= 4e-15 * roots + 4 * np.spacing(roots))
    illinois(counted("illinois"), brs, rtol=4e-15)
    assert calls["brent"] <= 19 * roots.size
    assert calls["brent"] < calls["illinois"]


def test_brent_leaves_clusters_and_brackets_without_a_sign_change_alone():
    """A cluster (multiplicity 2) and a bracket whose ends have the same sign come back
    unchanged; the simple bracket next to them is refined (root pi)."""
    from flexdyn.roots.real import brent

    brs = [Bracket(lower=2.0, upper=4.0, multiplicity=1, index=0),
           Bracket(lower=5.0, upper=7.0, multiplicity=2, index=1),
           Bracket(lower=7.0, upper=7.5, multiplicity=1, index=3)]
    out = brent(_sin_exp, brs)
    assert out[1] == brs[1] and out[2] == brs[2]
    assert out[0].lower <= np.pi <= out[0].upper and out[0].upper - out[0].lower < 1e-14


def test_count_and_value_count_the_closed_form_roots_and_change_sign_at_each():
    """A uniform cantilever in 7 pieces (reference: the roots of cos x cosh x = -1):
    at points between and around its first 12 frequencies the combined sweep's count is
    the number of roots below, ``F`` changes sign across every root and nowhere else, and
    ``(sign, log|F|)`` equal those of ``real_characteristic`` (the same function in
    another band's form: the Brent refinement mixes the two) to 1e-7 in ``log|F|`` (1e-6
    from a root ``F`` is cancellation-limited: 3e-9 measured, a root shift of 3e-15)."""
    n = 7
    prog = Chain([Beam(length=1.0 / n, EI=1.0, mass_per_length=1.0)] * n,
                 left="clamped", right="free").program
    ref = cantilever_roots(12) ** 2
    mids = np.concatenate([[0.5 * ref[0]], 0.5 * (ref[1:] + ref[:-1]),
                           ref * (1 - 1e-6), ref * (1 + 1e-6)])
    w = np.sort(mids)
    c, sg, lg = prog.count_and_value(w)
    np.testing.assert_array_equal(c, np.searchsorted(ref, w))
    flips = sg[1:] * sg[:-1] < 0
    np.testing.assert_array_equal(flips, np.diff(np.searchsorted(ref, w)) % 2 == 1)
    s2, l2 = prog.real_characteristic(w)
    np.testing.assert_array_equal(sg, s2)
    np.testing.assert_allclose(lg, l2, rtol=0, atol=1e-7)


def test_a_near_singular_pivot_amid_the_sweep_is_avoided_by_shifted_groups():
    """Uniform unit cantilever in 400 pieces, 28 modes. Its clamped end's first 80 pieces,
    held at station 80, have a natural frequency within about 1e-6 of the 23rd mode
    (``4.5 pi / 0.2 = 22.5 pi``), and likewise for the 28th: where that station is a pivot,
    the error bounds of every later step grow with the inverse of its distance, and the
    counts were certain only 4e-5 away. Re-evaluated with the groups shifted (level 3) the
    enclosures are as tight as their neighbours' (below 1e-8; measured 1.3e-9). Reference:
    cos x cosh x = -1; every root inside its enclosure."""
    n = 400
    chain = Chain([Beam(length=1.0 / n, EI=1.0, mass_per_length=1.0)] * n,
                  left="clamped", right="free")
    res = natural_frequencies(chain, count=28)
    ref = cantilever_roots(28) ** 2
    assert np.all((res.lower <= ref) & (ref <= res.upper))
    half = (res.upper - res.lower) / (2 * res.omega)
    assert half[22] < 1e-8 and half[27] < 1e-8, (half[22], half[27])
