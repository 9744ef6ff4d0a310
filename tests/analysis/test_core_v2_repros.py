"""The reproducers of issue 10 (``../shared/repro/``, inlined here so that a fresh clone runs
them), each against a reference that shares no code with flexdyn.

* stubby pinned-free Timoshenko link (``stubby_timoshenko_chain.yaml``, L/h = 6): mode 2 is
  533.16640112562644 rad/s (the repro's closed-form frequency equation and 40-digit
  determinant); flexdyn's value within 1e-13 and inside its enclosure for every count 2..10
  (it once changed with ``--count``);
* two branches with leading point elements in parallel
  (``parallel_leading_point_elements.py``): every enclosure brackets a sign change of the
  independent determinant ``tests/reference/mp_chain.py`` (parallel elements by its own
  bookkeeping), and the values are the repro's expected ones;
* a parallel element in a planar frame (``parallel_in_planar_frame.yaml``): converged
  OpenSees values quoted in the repro, 6 digits;
* the slender steel-wire L-frame (``slender_wire_L_frame.yaml``, EA L^2 / EI = 1e6) and a
  straight frame member split into 2 and 8 pieces: inside the enclosures and within 1e-14
  of the 40-digit frame determinant of ``tests/reference/mp_frame.py`` / the closed forms
  of rod and cantilever (the L-frame's mode 1 was 4.6e-11 off while the sweep from its
  free end condensed the first member in stiffness form, EA / L cancelling against the
  member's inertia: it now takes the Riccati step from K = 0).
"""

from __future__ import annotations

import math

import mpmath as mp
import numpy as np
import pytest

from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.model import Beam, Chain, Hinge, Parallel, PointMass, chain_from_dict
from tests.reference import mp_chain, mp_frame

STUBBY = {"name": "stubby-link-chain", "boundary": {"left": "pinned", "right": "free"},
          "elements": [{"type": "timoshenko_beam", "length": 0.6, "EI": 333.3333333333333,
                        "kGA": 127500.0, "mass_per_length": 15.6,
                        "rotary_inertia_per_length": 0.013}]}
STUBBY_MODE_2 = 533.16640112562644


@pytest.mark.parametrize("count", range(2, 11))
def test_stubby_timoshenko_mode_2_does_not_depend_on_the_count(count):
    r = natural_frequencies(chain_from_dict(STUBBY), count=count)
    assert abs(r.omega[1] / STUBBY_MODE_2 - 1) < 1e-13
    assert r.lower[1] <= STUBBY_MODE_2 <= r.upper[1]


def test_parallel_branches_with_leading_point_elements():
    b = Beam(length=1.0, EI=1.0, mass_per_length=1.0)
    br = [Hinge(k_rot=10.0), PointMass(mass=0.0, inertia=0.05), b]
    r = natural_frequencies(Chain([Parallel(branches=[br, br])], left="clamped", right="free"),
                            count=5)
    ref_br = [("hinge", 10.0), ("mass", 0.0, 0.05), ("beam", 1.0, 1.0, 1.0)]
    ref = ("clamped", "free", [("parallel", [ref_br, ref_br])])
    for lo, hi in zip(r.lower, r.upper):
        assert mp_chain.sign(ref, lo) != mp_chain.sign(ref, hi), (lo, hi)
    np.testing.assert_allclose(r.omega, [2.94852, 14.61544, 14.65042, 24.95554, 25.20254],
                               rtol=5e-6)


def test_parallel_element_in_a_planar_frame_matches_opensees():
    beam = {"type": "beam", "length": 1.0, "EA": 100.0, "mass_per_length": 1.0}
    d = {"name": "parallel_in_planar_frame", "state": "planar_frame",
         "boundary": {"left": "clamped", "right": "free"},
         "elements": [{"type": "parallel", "branches": [[dict(beam, EI=1.0)], [dict(beam, EI=2.0)]]},
                      {"type": "angle", "angle_deg": 90}, dict(beam, EI=1.0)]}
    r = natural_frequencies(chain_from_dict(d), count=4)
    assert r.rigid_body_modes == 0
    np.testing.assert_allclose(r.omega, [1.84204, 3.87420, 12.8266, 17.4410], rtol=5e-6)


def _wire():
    A, I, E, rho = math.pi * 0.002**2, math.pi * 0.002**4 / 4, 2.0e11, 7800.0
    return E * A, E * I, rho * A


def _wire_frame():
    EA, EI, rhoA = _wire()
    sec = {"shape": "circle", "radius": 0.002}
    mat = {"E": 2.0e11, "G": 8.0e10, "density": 7800}
    d = {"name": "L_frame_slender_wire", "state": "planar_frame",
         "boundary": {"left": "clamped", "right": "free"},
         "elements": [{"type": "beam", "length": 1.0, "section": sec, "material": mat},
                      {"type": "angle", "angle_deg": 90},
                      {"type": "beam", "length": 1.0, "section": sec, "material": mat}]}
    r = natural_frequencies(chain_from_dict(d), count=4)
    items = [("member", 1.0, EA, EI, rhoA), ("corner", 90.0), ("member", 1.0, EA, EI, rhoA)]
    return r, items


def test_slender_wire_L_frame_enclosures_hold():
    """The certificate holds: every enclosure brackets a root of the 40-digit determinant.
    Mode 1's is below 1e-11 relative (it was 2.5e-8 while the free end's member was
    condensed in stiffness form, the counts near the root then uncertain); mode 2's is
    still 2.3e-9 wide (the member's phase there, 1.8, is too near the free end's first pole
    for the Riccati step)."""
    r, items = _wire_frame()
    for lo, hi in zip(r.lower, r.upper):
        assert mp.sign(mp_frame.determinant(items, lo)) != mp.sign(mp_frame.determinant(items, hi))
    width = (r.upper - r.lower) / r.omega
    assert width[0] < 1e-11 and np.all(width < 1e-8)


def test_slender_wire_L_frame_to_1e_14():
    """Mode 1 to 1e-14 (issue 10's acceptance; it was 4.6e-11 off), the others to 1e-12
    (mode 2: 6.5e-13)."""
    r, items = _wire_frame()
    for k, w in enumerate(r.omega):
        ref = mp_frame.root_near(items, w)
        assert abs(w / float(ref) - 1) < (1e-14 if k == 0 else 1e-12), (k, w, ref)


@pytest.mark.parametrize("pieces", [2, 8])
def test_a_straight_member_split_in_pieces_to_1e_14(pieces):
    """Rod (2k - 1) pi / 2 sqrt(EA / rhoA) and cantilever (cos x cosh x = -1) frequencies:
    short pieces exercise the rod's small-phase series."""
    EA, EI, rhoA = 100.0, 1.0, 1.0
    els = [{"type": "beam", "length": 1.0 / pieces, "EA": EA, "EI": EI, "mass_per_length": rhoA}
           for _ in range(pieces)]
    d = {"state": "planar_frame", "boundary": {"left": "clamped", "right": "free"},
         "elements": els}
    r = natural_frequencies(chain_from_dict(d), count=8)
    with mp.workdps(40):
        bend = [mp.findroot(lambda x: mp.cos(x) * mp.cosh(x) + 1, (2 * k - 1) * mp.pi / 2) ** 2
                for k in range(1, 9)]
        rod = [(2 * k - 1) * mp.pi / 2 * mp.sqrt(EA / rhoA) for k in range(1, 9)]
        ref = sorted(bend + rod)[:8]
    for w, lo, hi, x in zip(r.omega, r.lower, r.upper, ref):
        assert abs(w / float(x) - 1) < 1e-14, (w, x)
        assert lo <= x <= hi
