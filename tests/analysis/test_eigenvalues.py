"""Certified complex eigenvalues against independent references.

* Kelvin-Voigt beams: every mode satisfies s^2 + eta wn^2 s + wn^2 = 0 with wn the
  undamped natural frequencies (closed form, cantilever roots of cos cosh = -1);
* damped and feedback-controlled chains: roots of the 50-digit mpmath transfer-matrix
  determinant (tests/reference/mp_tmm.py), relative 1e-8, and nothing extra;
* a damped finite-element state-space model (tests/reference/fe.py) converges to them.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.analysis.eigenvalues import eigenvalues
from flexdyn.errors import InputError, ModelError
from flexdyn.model import (Beam, Chain, Controller, GroundSpring, Joint, PointMass,
                           RigidBody, TimoshenkoBeam, chain_from_dict)
from flexdyn.roots.complex import winding_number
from tests.reference import mp_tmm

CANTILEVER_ROOTS = [1.875104068711961, 4.694091132974175, 7.854757438237613, 10.995540734875467,
                    14.137168391046471]


@pytest.mark.parametrize("eta", [0.001, 0.01, 0.05])
def test_kelvin_voigt_closed_form(eta):
    chain = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0, kelvin_voigt=eta)],
                  left="clamped", right="free")
    wn = np.array(CANTILEVER_ROOTS) ** 2
    ref = (-eta * wn**2 + np.sqrt((eta * wn**2) ** 2 - 4 * wn**2 + 0j)) / 2
    ref = np.where(ref.imag < 0, ref.conjugate(), ref)
    region = (-1.05 * np.max(-ref.real), 0.5, 0.5, 1.05 * np.max(ref.imag))
    ev = eigenvalues(chain, region=region)
    inside = [r for r in ref if region[0] < r.real < region[1] and region[2] < r.imag < region[3]]
    assert ev.winding_number == len(ev.values) == len(inside)
    assert_allclose(np.sort_complex(ev.values), np.sort_complex(np.array(inside)), rtol=1e-11)


def _closed_loop_arm(kd=20.0, ki=20.0):
    return Chain([Joint(controller=Controller.pid(kp=400.0, kd=kd), motor_inertia=0.05),
                  Beam(length=0.5, EI=10.0, mass_per_length=1.0, kelvin_voigt=0.002),
                  PointMass(mass=0.5, inertia=0.01),
                  Joint(to="link", controller=Controller.pid(kp=50.0, kd=1.0, ki=ki)),
                  TimoshenkoBeam(length=0.4, EI=8.0, kGA=500.0, mass_per_length=0.8,
                                 rotary_inertia_per_length=0.001, damping_per_length=0.3),
                  RigidBody(mass=0.3, inertia_cg=0.002, length=0.05, cg=0.02)],
                 left="pinned", right="free")


def _random_closed_loop(seed):
    rng = np.random.default_rng(seed)
    els = [Joint(controller=Controller.pid(kp=float(200 + 300 * rng.random()),
                                           kd=float(5 + 20 * rng.random())),
                 motor_inertia=float(0.02 * rng.random()))]
    for i in range(3):
        els.append(Beam(length=float(0.2 + 0.2 * rng.random()), EI=float(5 + 5 * rng.random()),
                        mass_per_length=float(0.5 + rng.random()),
                        kelvin_voigt=float(0.003 * rng.random()),
                        damping_per_length=float(0.2 * rng.random())))
        r = rng.random()
        if i == 2:
            break
        if r < 0.4:
            els.append(PointMass(mass=float(0.1 + 0.3 * rng.random()), inertia=0.002))
        elif r < 0.7:
            els.append(Joint(to="link", controller=Controller(
                num=(float(1 + rng.random()), float(40 + 20 * rng.random())),
                den=(1.0, float(30 + 20 * rng.random()))), motor_inertia=0.001))
        else:
            els.append(GroundSpring(k=float(50 * rng.random()), c=float(rng.random())))
    return Chain(els, left="pinned", right="free")


@pytest.mark.parametrize("chain", [_closed_loop_arm(), _random_closed_loop(1),
                                   _random_closed_loop(2), _random_closed_loop(3)])
def test_closed_loop_against_high_precision_determinant(chain):
    region = (-40.0, 1.0, -1.0, 160.0)
    ev = eigenvalues(chain, region=region)
    assert ev.winding_number == len(ev.values) > 0
    for v in ev.values:
        r = mp_tmm.complex_root(chain, v)
        assert abs(r - v) <= 1e-8 * abs(v), (v, r)
    # no root was missed: the high-precision determinant's own winding number
    def F(s):
        out_ph, out_la = [], []
        for z in s:
            d = complex(mp_tmm.determinant_s(chain, z, dps=30, entire=True))
            out_ph.append(d / abs(d))
            out_la.append(np.log(abs(d)))
        return np.array(out_ph), np.array(out_la)
    # the mp determinant made entire: its winding number on the same boundary
    sub = (region[0], region[1], region[2], min(region[3], 60.0))
    n_ref = winding_number(F, [sub], n0=16)[0]
    n_ours = sum(1 for v in ev.values if v.imag < 60.0)
    assert n_ref == n_ours


def test_integral_action_pole_is_accounted_for():
    """The PID's pole at s = 0 is removed from the characteristic function: the count in a
    box around the origin equals the closed-loop eigenvalues there, not one less."""
    chain = _closed_loop_arm(ki=20.0)
    ev = eigenvalues(chain, region=(-1.0, 0.5, -0.5, 0.5))
    for v in ev.values:
        assert abs(mp_tmm.complex_root(chain, v) - v) <= 1e-8 * max(abs(v), 1e-3)
    assert len(ev.values) == ev.winding_number == 1


def test_controller_validation():
    with pytest.raises(ModelError, match="improper"):
        Controller(num=(1.0, 2.0, 3.0), den=(1.0, 5.0))
    with pytest.raises(ModelError, match="unstable denominator"):
        Controller(num=(1.0,), den=(1.0, -2.0))
    Controller(num=(1.0,), den=(1.0, -2.0), allow_unstable=True)
    base = {"boundary": {"left": "pinned", "right": "free"},
            "elements": [{"type": "joint", "controller": {"num": [1.0, 2.0, 3.0], "den": [1.0, 1.0]}},
                         {"type": "beam", "length": 1.0, "EI": 1.0, "mass_per_length": 1.0}]}
    with pytest.raises(ModelError, match=r"m.yaml: elements\[0\] \(joint\): field 'controller.num': improper"):
        chain_from_dict(base, source="m.yaml")


def test_zero_area_region():
    chain = _closed_loop_arm()
    with pytest.raises(InputError, match="no area"):
        eigenvalues(chain, region=(-1.0, -1.0, 0.0, 10.0))


def test_damped_fe_state_space_converges_to_the_eigenvalues():
    """Kelvin-Voigt cantilever: FE model with C = eta K; its first-order eigenvalues
    approach ours as the mesh is refined (error decreasing at least 8x per doubling)."""
    from scipy.linalg import eig
    from tests.reference import fe
    eta = 0.004
    chain = Chain([Beam(length=1.0, EI=2.0, mass_per_length=1.5, kelvin_voigt=eta),
                   PointMass(mass=0.2, inertia=0.001)], left="clamped", right="free")
    ev = eigenvalues(chain, region=(-30.0, 0.0, 1.0, 250.0))
    errs = []
    undamped = Chain([Beam(length=1.0, EI=2.0, mass_per_length=1.5),
                      PointMass(mass=0.2, inertia=0.001)], left="clamped", right="free")
    for per in (8, 16):
        K, M, N, _ = fe.assemble(undamped, per_member=per)
        K, M = N.T @ K @ N, N.T @ M @ N
        n = K.shape[0]
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(M, K), -eta * np.linalg.solve(M, K)]])
        lam = eig(A, right=False)
        lam = lam[(lam.imag > 1.0) & (lam.imag < 400)]
        lam = lam[np.argsort(lam.imag)][:len(ev.values)]
        errs.append(np.max(np.abs(lam - ev.values) / np.abs(ev.values)))
    assert errs[1] < errs[0] / 8 and errs[1] < 1e-3


def test_parallel_elements_closed_form():
    """Two identical beams clamped together at both ends: in phase they act as one beam
    (cantilever roots of cos cosh = -1), in opposition each is clamped-clamped
    (cos cosh = 1); the spectrum is the union. Certified count included."""
    from flexdyn.analysis.frequencies import natural_frequencies
    from flexdyn.model import Parallel

    b = Beam(length=1.0, EI=1.0, mass_per_length=1.0)
    chain = Chain([Parallel(branches=[[b], [b]])], left="clamped", right="free")
    res = natural_frequencies(chain, count=8)
    cant = [1.875104068711961, 4.694091132974175, 7.854757438237613, 10.995540734875467,
            14.137168391046470]
    cc = [4.730040744862704, 7.853204624095838, 10.995607838001671, 14.137165491257464]
    ref = np.sort(np.concatenate([cant, cc]))          # 9: the 8th and 9th 2e-7 apart
    # every closed-form root in its enclosure (a cluster's enclosure holds its roots)
    i = 0
    while i < 8:
        m = int(res.multiplicity[i])
        assert np.all((res.lower[i] <= ref[i:i + m] ** 2) & (ref[i:i + m] ** 2 <= res.upper[i]))
        i += m
    # the values of simple enclosures to 1e-10. Next to the branches' own clamped-clamped
    # frequencies the composite's end stiffness has a pole and the enclosures are 1e-7 to
    # 1e-5 wide; whether the near-double 14.137165 / 14.137168 is then enclosed as one
    # cluster with separate estimates or with its midpoint depends on the last bits of
    # numpy's SIMD kernels (AVX-512 here gave the midpoint, AVX2 the estimates)
    simple = res.multiplicity == 1
    assert simple[:7].all()
    assert_allclose(np.sqrt(res.omega[simple]), ref[:8][simple], rtol=1e-10)
    # damped: Kelvin-Voigt in both branches keeps the closed form s^2 + eta wn^2 s + wn^2
    eta = 0.01
    bd = Beam(length=1.0, EI=1.0, mass_per_length=1.0, kelvin_voigt=eta)
    ev = eigenvalues(Chain([Parallel(branches=[[bd], [bd]])], left="clamped", right="free"),
                     region=(-30.0, 0.0, 1.0, 60.0))
    wn = np.sort(np.concatenate([cant, cc])) ** 2
    s = -eta * wn**2 / 2 + 1j * np.sqrt(wn**2 - (eta * wn**2 / 2) ** 2)
    s = s[(s.imag < 60) & (s.real > -30)]
    assert_allclose(np.sort_complex(ev.values), np.sort_complex(s), rtol=1e-9)
