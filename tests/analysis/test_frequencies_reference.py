"""Natural frequencies of general chains against independent references.

* an mpmath transfer-matrix determinant with 60 digits (tests/reference/mp_tmm.py):
  each frequency must be bracketed by a sign change within +-1e-10 (relative), and the
  determinant must change sign between consecutive frequencies (nothing missed);
* a finite-element model written for the tests (tests/reference/fe.py), which must
  converge to our values at the expected order h^4.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.model import Beam, Chain, PointMass
from flexdyn.tmm.program import count_below
from tests.reference import fe, mp_tmm
from tests.reference.chains import random_chain


def _check_against_mp(chain, res, rel=1e-10):
    for w in res.omega:
        assert mp_tmm.brackets_root(chain, w, rel=rel), w
    mids = 0.5 * (res.omega[1:] + res.omega[:-1])
    signs = [mp_tmm.sign(chain, w) for w in mids]
    assert all(signs[i] != signs[i + 1] for i in range(len(signs) - 1))


@pytest.mark.parametrize("seed,left,right,timo", [(3, "clamped", "free", False),
                                                  (4, "free", "free", False),
                                                  (5, "pinned", "sliding", True)])
def test_random_chains_against_high_precision_determinant(seed, left, right, timo):
    chain = random_chain(seed, n=12, left=left, right=right, timoshenko=timo)
    res = natural_frequencies(chain, count=20)
    _check_against_mp(chain, res)


@pytest.mark.slow
@pytest.mark.parametrize("seed,timo", [(11, False), (12, True)])
def test_200_element_chains_against_high_precision_determinant(seed, timo):
    chain = random_chain(seed, n=100, left="clamped", right="free", timoshenko=timo)
    assert chain.n_elements >= 150
    res = natural_frequencies(chain, count=20)
    _check_against_mp(chain, res, rel=1e-9)


def test_stepped_200_element_chain_against_high_precision_determinant():
    """200 stepped EB sections with tip mass: acceptance bar 1e-9 (here bracketed to 1e-10)."""
    rng = np.random.default_rng(7)
    els = [Beam(length=0.005, EI=float(1 + rng.random()), mass_per_length=float(1 + rng.random()))
           for _ in range(199)] + [PointMass(mass=0.3, inertia=0.002)]
    chain = Chain(els, left="clamped", right="free")
    res = natural_frequencies(chain, count=6)
    _check_against_mp(chain, res)


def test_fe_converges_at_order_four():
    chain = random_chain(2, n=4, left="clamped", right="free", releases=False)
    exact = natural_frequencies(chain, count=4).omega
    errors = []
    for per in (4, 8, 16):
        f = fe.frequencies(chain, per_member=per)[:4]
        assert np.all(f >= exact * (1 - 1e-8))       # Rayleigh-Ritz upper bounds (to rounding)
        errors.append(np.max(f[1:] / exact[1:] - 1))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 4.0) < 0.35), orders


def _rigid_and_flexible(f, first):
    gap = f < 1e-2 * first
    return int(np.sum(gap)), f[~gap]


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000),
       bcs=st.sampled_from([("clamped", "free"), ("free", "free"), ("pinned", "pinned"),
                            ("sliding", "free"), ("clamped", "pinned")]))
def test_completeness_count_on_random_chains(seed, bcs):
    """Property: count, rigid modes and frequencies agree with an independent FE model."""
    chain = random_chain(seed, n=5, left=bcs[0], right=bcs[1])
    res = natural_frequencies(chain, count=8)
    f = fe.frequencies(chain, per_member=24)
    rigid, flex = _rigid_and_flexible(f, res.omega[0])
    assert rigid == res.rigid_body_modes
    assert np.allclose(flex[:8], res.omega, rtol=2e-4)
    # and the count itself at points between the frequencies
    probes = 0.5 * (res.omega[1:] + res.omega[:-1])
    assert list(count_below(chain.program, probes)) == list(range(res.rigid_body_modes + 1,
                                                          res.rigid_body_modes + 8))
