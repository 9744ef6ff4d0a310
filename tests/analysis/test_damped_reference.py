"""Damped and controlled chains against the independent reference ``tests/reference/mp_chain.py``.

That reference shares nothing with flexdyn: plain tuples, classical transfer matrices in
mpmath, Kelvin-Voigt written from ``sigma = E (eps + eta eps_dot)``, the joint from the motor's
own mechanics (PD law on the motor angle, gear ``n``, shaft ``ks``).

* A stubby Kelvin-Voigt Timoshenko cantilever (``kGA L^2 / EI = 30``): every stiffness is
  multiplied by ``1 + eta s`` and the inertia is not, so each undamped frequency ``w_k``
  gives exactly the pair ``s^2 + eta w_k^2 s + w_k^2 = 0`` (closed form once ``w_k`` is
  known; ``w_k`` from sign changes of the reference's real determinant). Tolerance 1e-10
  relative, and the count in the region equals the closed form's.
* A pinned arm with a PD joint behind a gear and a flexible shaft, a damped beam and a tip
  mass: each eigenvalue is within 1e-9 (relative) of a root of the reference's complex
  determinant found from it, the root lies in flexdyn's certified box, and the reference's
  own argument principle (an adaptive phase walk written here) counts the same number.

Bugs caught: Kelvin-Voigt not applied to the shear stiffness, motor inertia as ``Jm s``,
gear ratio dropped on the shaft branch, a derivative gain of the wrong sign.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest

from flexdyn.analysis.eigenvalues import eigenvalues
from flexdyn.model import Beam, Chain, Controller, Joint, PointMass, TimoshenkoBeam
from tests.reference import mp_chain

# stubby Timoshenko cantilever, L/h about 4
L, EI, rhoA, rhoI, ETA = 0.3, 1.0, 1.0, 2.0e-3, 1.0e-3
KGA = 30.0 * EI / L**2


def _mp_undamped_frequencies(chain, omega_max, n_grid):
    """Sign changes of the reference's real determinant on a grid, refined by bisection."""
    grid = np.linspace(1e-3, omega_max, n_grid)
    signs = [mp.sign(mp_chain.determinant(chain, w)) for w in grid]
    roots = []
    for a, b, sa, sb in zip(grid[:-1], grid[1:], signs[:-1], signs[1:]):
        if sa != sb:
            roots.append(float(mp.findroot(lambda w: mp_chain.determinant(chain, w),
                                           (mp.mpf(a), mp.mpf(b)), solver="anderson")))
    return np.array(roots)


def test_kelvin_voigt_timoshenko_cantilever_matches_the_closed_form():
    chain = Chain([TimoshenkoBeam(length=L, EI=EI, kGA=KGA, mass_per_length=rhoA,
                                  rotary_inertia_per_length=rhoI, kelvin_voigt=ETA)],
                  left="clamped", right="free")
    ref_chain = ("clamped", "free", [("timo", L, EI, KGA, rhoA, rhoI)])
    wk = _mp_undamped_frequencies(ref_chain, 700.0, 160)
    assert len(wk) >= 3
    s = (-ETA * wk**2 + np.sqrt((ETA * wk**2) ** 2 - 4 * wk**2 + 0j)) / 2
    region = (-1.2 * ETA * wk[-1] ** 2 / 2, 1.0, -1.0, float(wk[-1]) + 1.0)
    ev = eigenvalues(chain, region=region)
    up = ev.values[ev.values.imag > 1e-9]
    assert len(up) == len(s), (ev.values, s)
    np.testing.assert_allclose(np.sort_complex(up), np.sort_complex(s), rtol=1e-10)
    # the damped reference determinant vanishes there too (KV on EI and on kGA)
    kv = ("clamped", "free", [("timo_kv", L, EI, KGA, rhoA, rhoI, ETA)])
    for v in s:
        d = abs(complex(mp_chain.determinant_s(kv, complex(v))))
        d1 = abs(complex(mp_chain.determinant_s(kv, complex(v) * (1 + 1e-6))))
        assert d < 1e-3 * d1


# pinned arm: PD joint to ground behind gear and shaft, damped beam, tip mass
KP, KD, JM, N, KS = 200.0, 4.0, 0.02, 5.0, 300.0
BL, BEI, BRHO, BETA = 0.6, 12.0, 1.2, 5.0e-4
TM, TJ = 0.4, 0.003
REGION = (-120.0, 1.0, -1.0, 600.0)


def _flexdyn_arm():
    return Chain([Joint(controller=Controller.pid(kp=KP, kd=KD), to="ground", motor_inertia=JM,
                        gear_ratio=N, shaft_stiffness=KS),
                  Beam(length=BL, EI=BEI, mass_per_length=BRHO, kelvin_voigt=BETA),
                  PointMass(mass=TM, inertia=TJ)], left="pinned", right="free")


REF_ARM = ("pinned", "free", [("pd_joint", "ground", KP, KD, JM, N, KS),
                              ("beam_kv", BL, BEI, BRHO, BETA), ("mass", TM, TJ)])


def _ref(s):
    return mp_chain.determinant_s(REF_ARM, s)


def _reference_count(region, max_points=20000):
    """Argument principle on the reference determinant: walk the boundary, halving each
    step until the phase of ``D`` turns by less than pi/4 along it."""
    x0, x1, y0, y1 = region
    corners = [complex(x0, y0), complex(x1, y0), complex(x1, y1), complex(x0, y1)]
    total, n_eval = 0.0, 0
    for a, b in zip(corners, corners[1:] + corners[:1]):
        pts = list(np.linspace(a, b, 33))
        vals = [complex(_ref(p)) for p in pts]
        i = 0
        while i < len(pts) - 1:
            dphi = np.angle(vals[i + 1] / vals[i])
            if abs(dphi) > np.pi / 4:
                m = (pts[i] + pts[i + 1]) / 2
                pts.insert(i + 1, m)
                vals.insert(i + 1, complex(_ref(m)))
                n_eval += 1
                assert n_eval < max_points, "reference phase walk did not converge"
                continue
            total += dphi
            i += 1
    return total / (2 * np.pi)


@pytest.fixture(scope="module")
def arm_eigenvalues():
    return eigenvalues(_flexdyn_arm(), region=REGION)


def test_pd_joint_with_gear_and_shaft_against_the_reference_roots(arm_eigenvalues):
    ev = arm_eigenvalues
    assert len(ev.values) >= 4  # two beam modes, the motor mode, ...
    for v, box in zip(ev.values, ev.boxes):
        with mp.workdps(40):
            r = complex(mp.findroot(_ref, mp.mpc(v), verify=False))
        # a root of the reference: |D| there is far below |D| a relative 1e-6 away
        assert abs(complex(_ref(r))) < 1e-6 * abs(complex(_ref(r * (1 + 1e-6))))
        assert abs(r - v) <= 1e-9 * abs(v), (v, r)
        assert box[0] <= r.real <= box[1] and box[2] <= r.imag <= box[3], (r, box)


def test_pd_joint_with_gear_and_shaft_misses_no_root(arm_eigenvalues):
    n_ref = _reference_count(REGION)
    assert abs(n_ref - round(n_ref)) < 1e-6
    assert round(n_ref) == arm_eigenvalues.winding_number == len(arm_eigenvalues.values)
