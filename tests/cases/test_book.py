"""Book (1976) design study: the paper's findings, each checked (see flexdyn.cases.book for
the assumed arm; the paper's figure data are missing, so the checks are qualitative as the
paper states them, with thresholds stated here)."""

import numpy as np
import pytest

from flexdyn.analysis.eigenvalues import eigenvalues
from flexdyn.analysis.impulse import impulse_response
from flexdyn.cases import book
from flexdyn.model import load_model

REGION = (-400.0, 10.0, -1.3, 3000.0)
RIGID = -2 * np.pi * 10.0


def ev(r, kd_factor=1.0):
    return eigenvalues(book.chain(r, kd_factor=kd_factor), region=REGION).values


def test_example_files_are_the_case_models():
    nine = load_model("examples/book_arm_controlled.yaml")
    ref = book.chain(0.05)
    assert [e.type_name for e in nine.elements] == [e.type_name for e in ref.elements]
    np.testing.assert_allclose(ev(0.05), eigenvalues(nine, region=REGION).values, rtol=1e-10)
    j = nine.elements[0]
    # kp = J w^2 and kd = 2 zeta w J for the rigid inertia (10 Hz, zeta = 1)
    w = 2 * np.pi * 10
    assert j.design["kp"] == pytest.approx(j.design["rigid_inertia"] * w * w, rel=1e-14)
    assert j.design["kd"] == pytest.approx(2 * w * j.design["rigid_inertia"], rel=1e-14)


def test_finding_1_oscillatory_pair_and_overshoot_at_r_004():
    v = ev(0.04)
    d = book.dominant(v)
    assert d.imag > 0 and -d.real / abs(d) < 0.5          # oscillatory, well below zeta = 1
    five = book.chain(0.04, five=True)
    h = impulse_response(five, input="right:V", output="right:w", t_max=0.4)
    peak = np.max(h.y)
    assert np.min(h.y) < -0.1 * peak                     # overshoot: a negative lobe > 10 %
    assert h.error_estimate < 1e-3 * peak


def test_finding_2_pair_moves_left_and_real_root_approaches_rigid_value():
    radii = [0.03, 0.04, 0.05, 0.06]
    pairs = []
    for r in radii:
        v = ev(r)
        low = v[(v.imag > 1) & (np.abs(v) < 200)]
        assert low.size == 1
        pairs.append(low[0])
    assert all(np.diff([p.real for p in pairs]) < 0)     # moves left
    reals = []
    for r in (0.05, 0.06, 0.07, 0.08):
        d = book.dominant(ev(r))
        assert d.imag == 0.0                              # a real root dominates
        reals.append(d.real)
    assert all(np.diff(reals) < 0) and RIGID < reals[-1] < 0.75 * RIGID   # -> -62.8 rad/s


def test_finding_3_higher_mode_moves_away_and_stays_lightly_damped():
    mags, zetas = [], []
    for r in (0.03, 0.04, 0.05, 0.06, 0.08):
        v = ev(r)
        hi = v[(v.imag > 300)]
        m = hi[np.argmin(np.abs(hi))]
        mags.append(abs(m))
        zetas.append(-m.real / abs(m))
    assert all(np.diff(mags) > 0)
    assert max(zetas) < 0.2


def test_finding_4_damping_peaks_below_the_rigid_velocity_gain():
    factors = [0.4, 0.6, 0.8, 1.0, 1.2]
    z = []
    for f in factors:
        v = ev(0.04, kd_factor=f)
        p = v[(v.imag > 1) & (np.abs(v) < 200)][0]
        z.append(-p.real / abs(p))
    best = factors[int(np.argmax(z))]
    assert best < 1.0 and z[factors.index(1.0)] < max(z)
