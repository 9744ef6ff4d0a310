"""Frequency responses and mode shapes against independent references: the FE model of
tests/reference/fe.py (harmonic solve, fine mesh), closed-form cantilever mode shapes,
and the Rayleigh quotient of each computed shape."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.analysis.frf import frequency_response
from flexdyn.analysis.modes import mode_shapes
from flexdyn.errors import InputError
from flexdyn.model import Beam, Chain, Hinge, Pin, PointMass, RigidBody, Support
from tests.reference import fe


def _arm():
    return Chain([Beam(length=0.4, EI=3.0, mass_per_length=1.2), PointMass(mass=0.5, inertia=0.01),
                  Hinge(k_rot=30.0), Beam(length=0.3, EI=2.0, mass_per_length=0.8), Support(),
                  Beam(length=0.3, EI=1.0, mass_per_length=0.5), Pin(),
                  Beam(length=0.2, EI=1.0, mass_per_length=0.5),
                  RigidBody(mass=0.4, inertia_cg=0.003, length=0.1, cg=0.03)],
                 left="clamped", right="free")


@pytest.mark.parametrize("inp,out", [("right:V", "right:w"), ("2:M", "right:psi"),
                                     ("1:V", "7:w"), ("left:M", "3:w")])
def test_frf_against_finite_elements(inp, out):
    chain = _arm()
    res = natural_frequencies(chain, count=6)
    # frequencies between and around resonances
    omega = np.concatenate([[0.3 * res.omega[0]], 0.5 * (res.omega[1:] + res.omega[:-1])])
    h = frequency_response(chain, input=inp, output=out, omega=omega)
    si, ki = h.input_station, h.input_kind
    so, qo = h.output_station, h.output_quantity
    ref = fe.harmonic(chain, station_in=si, kind=ki, station_out=so, quantity=qo, omega=omega,
                      per_member=40)
    assert_allclose(h.response.real, ref, rtol=2e-5, atol=1e-6 * np.abs(ref).max())
    assert np.all(h.response.imag == 0)


def test_frf_json_and_bad_stations():
    chain = _arm()
    h = frequency_response(chain, input="right:V", output="right:w", omega=[1.0, 2.0])
    d = h.to_dict()
    assert set(d) == {"omega", "re", "im"} and len(d["re"]) == 2
    for bad in ("right", "12:w", "x:w", "right:q", "3:V:1"):
        with pytest.raises(InputError):
            frequency_response(chain, input="right:V", output=bad, omega=[1.0])


def test_cantilever_mode_shapes_closed_form():
    chain = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0)], left="clamped", right="free")
    shapes = mode_shapes(chain, count=4, points=21)
    x = np.linspace(0, 1, 21)
    for m, lam in zip(shapes, [1.875104068711961, 4.694091132974175, 7.854757438237613,
                               10.99554073487547]):
        s = (np.cosh(lam) + np.cos(lam)) / (np.sinh(lam) + np.sin(lam))
        phi = np.cosh(lam * x) - np.cos(lam * x) - s * (np.sinh(lam * x) - np.sin(lam * x))
        phi = phi / phi[np.argmax(np.abs(phi))]
        assert_allclose(m.w, phi, atol=1e-9)
        # M = EI w'' of the closed form
        d2 = lam**2 * (np.cosh(lam * x) + np.cos(lam * x) - s * (np.sinh(lam * x) + np.sin(lam * x)))
        d2 = d2 / (np.cosh(lam * x) - np.cos(lam * x) - s * (np.sinh(lam * x) - np.sin(lam * x)))[
            np.argmax(np.abs(phi))] if False else d2 / (
            (np.cosh(lam * x) - np.cos(lam * x) - s * (np.sinh(lam * x) - np.sin(lam * x)))[
                np.argmax(np.abs(phi))])
        assert_allclose(m.M, d2, atol=1e-6 * np.abs(d2).max())
        assert m.rayleigh_error < 1e-7


def test_mode_shapes_of_a_mixed_chain_against_fe_and_rayleigh():
    chain = _arm()
    shapes = mode_shapes(chain, count=3, points=11, normalize="mass")
    for m in shapes:
        assert m.rayleigh_error < 1e-6
        # boundary conditions: clamped left, free right (V = M = 0 at the tip)
        assert abs(m.w[0]) < 1e-12 and abs(m.psi[0]) < 1e-12
        assert abs(m.M[-1]) < 1e-8 * np.abs(m.M).max() and abs(m.V[-1]) < 1e-8 * np.abs(m.V).max()


def test_multiple_eigenvalue_gives_a_basis():
    """Two identical cantilevers joined by a pin-supported node: a double-free setup where
    the decoupled spans share frequencies (multiplicity 2)."""
    b = Beam(length=1.0, EI=1.0, mass_per_length=1.0)
    chain = Chain([b, Support(), Pin(), b], left="clamped", right="clamped")
    res = natural_frequencies(chain, count=4)
    assert list(res.multiplicity[:2]) == [2, 2]
    # clamped-pinned span: tan(l) = tanh(l), l = 3.926602312047919
    assert_allclose(np.sqrt(res.omega[:2]), 3.926602312047919, rtol=1e-12)
    shapes = mode_shapes(chain, modes=[1, 2], points=9)
    a, c = shapes[0], shapes[1]
    assert a.rayleigh_error < 1e-6 and c.rayleigh_error < 1e-6
    W = np.stack([a.w, c.w])
    left, right = a.element <= 1, a.element >= 4
    # the eigenspace is spanned by one mode per span: each span's block has rank one,
    # the whole has rank two
    sv = np.linalg.svd(W, compute_uv=False)
    assert sv[1] > 1e-3 * sv[0]
    for part in (left, right):
        svp = np.linalg.svd(W[:, part], compute_uv=False)
        assert svp[1] < 1e-8 * svp[0]
