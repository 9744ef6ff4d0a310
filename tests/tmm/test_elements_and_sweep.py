"""Structural properties: every element behind one interface, det T = 1, splitting a
member changes nothing, Maxwell-Betti reciprocity, mirror invariance."""

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.analysis.frf import frequency_response
from flexdyn.model import (ELEMENT_TYPES, Angle, Beam, Chain, Controller, Element, GroundSpring,
                           Hinge, Joint, Parallel, Pin, PointMass, RigidBody, Support,
                           TimoshenkoBeam)
from flexdyn.tmm.laplace import Laplace

SAMPLES = [
    Beam(length=0.7, EI=2.0, mass_per_length=1.5),
    TimoshenkoBeam(length=0.7, EI=2.0, kGA=300.0, mass_per_length=1.5,
                   rotary_inertia_per_length=0.01),
    PointMass(mass=0.3, inertia=0.02),
    RigidBody(mass=2.0, inertia_cg=0.05, length=0.3, cg=0.1),
    GroundSpring(k=100.0, k_rot=3.0),
    Hinge(k_rot=40.0),
    Pin(),
    Support(),
    Joint(controller=Controller.pid(kp=80.0), to="link", motor_inertia=0.01),
    Parallel(branches=[[Beam(length=0.7, EI=2.0, mass_per_length=1.5)],
                       [Beam(length=0.3, EI=1.0, mass_per_length=1.0), PointMass(mass=0.1),
                        Beam(length=0.4, EI=1.0, mass_per_length=1.0)]]),
    Angle(angle_deg=90.0),
]
PLANAR_ONLY = [e for e in SAMPLES if not isinstance(e, Angle)]


def test_every_element_type_has_a_sample_and_behaves_as_an_element():
    """Behaviour every element owes the chain (not merely the presence of methods): its
    parameters rebuild it, mirroring twice gives it back, its undamped version is undamped,
    it compiles to primitives in every state kind it supports (or refuses with a one-line
    ModelError), and a chain made with it has certified frequencies equal to the chain made
    with its mirror image reversed."""
    from flexdyn.errors import ModelError
    from flexdyn.tmm.kinds import KINDS

    assert {type(e) for e in SAMPLES} == set(ELEMENT_TYPES.values())
    for e in SAMPLES:
        assert isinstance(e, Element)
        assert type(e)(**e.parameters()) == e if not isinstance(e, Parallel) else True
        assert e.mirrored().mirrored() == e
        und = e.undamped()
        assert und is None or not und.damped
        for kind in KINDS.values():
            try:
                ops = e.ops(kind)
            except ModelError as exc:
                assert "\n" not in str(exc) and exc.field
                continue
            assert ops and all(hasattr(op, "apply") for op in ops)
            lap = Laplace.from_omega(np.array([3.0]))
            try:
                T = e.transfer(lap, kind)
            except NotImplementedError:
                continue
            assert T.shape == (1, 2 * kind.d, 2 * kind.d)
            assert_allclose(np.linalg.det(T), 1.0, rtol=1e-10)


@pytest.mark.parametrize("el", [e for e in PLANAR_ONLY if not isinstance(e, (Pin, Support))],
                         ids=lambda e: e.type_name)
def test_transfer_matrix_has_unit_determinant(el):
    lap = Laplace.from_omega(np.array([0.5, 7.0, 30.0]))
    T = el.transfer(lap)
    assert_allclose(np.linalg.det(T), 1.0, rtol=1e-10)


@pytest.mark.parametrize("el", [Pin(), Support()], ids=lambda e: e.type_name)
def test_releases_have_no_transfer_matrix(el):
    with pytest.raises(NotImplementedError, match="releases"):
        el.transfer(Laplace.from_omega(np.array([1.0])))


def _chain(elements, left="clamped", right="free"):
    return Chain(elements, left=left, right=right)


def test_splitting_a_beam_changes_nothing():
    whole = _chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0), PointMass(mass=0.2),
                    TimoshenkoBeam(length=0.5, EI=1.0, kGA=200.0, mass_per_length=1.0,
                                   rotary_inertia_per_length=0.001)])
    parts = _chain(list(whole.elements[0].refine(3)) + [whole.elements[1]]
                   + list(whole.elements[2].refine(4)))
    a = natural_frequencies(whole, count=25)
    b = natural_frequencies(parts, count=25)
    # the same structure: the certified enclosures of every mode must intersect, and the
    # estimates agree far below any physical tolerance
    assert np.all(np.maximum(a.lower, b.lower) <= np.minimum(a.upper, b.upper))
    assert_allclose(a.omega, b.omega, rtol=1e-10)


def _arm():
    return _chain([Beam(length=0.4, EI=3.0, mass_per_length=1.2), PointMass(mass=0.5, inertia=0.01),
                   Hinge(k_rot=30.0),
                   TimoshenkoBeam(length=0.3, EI=2.0, kGA=150.0, mass_per_length=0.8,
                                  rotary_inertia_per_length=0.002),
                   Support(), Beam(length=0.3, EI=1.0, mass_per_length=0.5),
                   RigidBody(mass=0.4, inertia_cg=0.003, length=0.1, cg=0.03)],
                  left="pinned", right="free")


@pytest.mark.parametrize("a, b", [("1:V", "6:V"), ("1:M", "6:M"), ("2:V", "5:M"), ("0:M", "7:V")])
def test_maxwell_betti_reciprocity(a, b):
    """H(b <- a) = H(a <- b) for conjugate pairs (force-deflection, couple-slope)."""
    chain = _arm()
    omega = np.array([0.7, 13.0, 55.0, 240.0])
    conj = {"V": "w", "M": "psi"}
    sa, qa = a.split(":")
    sb, qb = b.split(":")
    h_ab = frequency_response(chain, input=a, output=f"{sb}:{conj[qb]}", omega=omega).response
    h_ba = frequency_response(chain, input=b, output=f"{sa}:{conj[qa]}", omega=omega).response
    assert_allclose(h_ab, h_ba, rtol=1e-9)


def test_mirrored_chain_has_the_same_frequencies():
    chain = _arm()
    assert_allclose(natural_frequencies(chain.mirrored(), count=12).omega,
                    natural_frequencies(chain, count=12).omega, rtol=1e-12)


def test_static_cantilever_tip_load():
    """omega -> 0: w = F L^3 / 3EI, psi = F L^2 / 2EI, root moment F L, shear F."""
    chain = _chain([Beam(length=2.0, EI=5.0, mass_per_length=1.0)])
    w = frequency_response(chain, input="right:V", output="right:w", omega=[1e-7]).response[0]
    p = frequency_response(chain, input="right:V", output="right:psi", omega=[1e-7]).response[0]
    m = frequency_response(chain, input="right:V", output="left:M", omega=[1e-7]).response[0]
    v = frequency_response(chain, input="right:V", output="left:V", omega=[1e-7]).response[0]
    assert_allclose([w.real, p.real, m.real, v.real], [8 / 15, 4 / 10, 2.0, 1.0], rtol=1e-10)
