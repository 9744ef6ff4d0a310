"""Rigid bodies with offset centres of mass in planar frames and spatial chains.

References, sharing no code with flexdyn's rigid links or inertia matrices:

* the finite-element frame model of ``tests/reference/fe_frame.py``, whose rigid body is
  written from small-rotation kinematics (mass matrix at the left node, the right node a
  slave of the left one), converging at order h^4 -- at 64 elements per member the first
  six frequencies are within 3e-7 (measured 1.4e-7 to 2.0e-7), so 1e-6 is the tolerance;
* for a straight spatial chain, the decoupled problems: the frame model in the x-z plane
  (with the axial motion), the bending model of ``tests/reference/fe.py`` in the x-y plane and the closed-form torsion of a rod carrying a tip
  inertia, ``beta L tan(beta L) = rho Ip L / J_tip`` with ``beta = omega sqrt(rho Ip / GJ)``.

An offset ignored (``cg`` treated as 0) moves these frequencies by 3 % to 20 %, and the
tests check that the chosen cases are sensitive to it.
"""

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq

from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.model import Angle, Beam, Chain, Circle, Material, Rectangle, RigidBody
from tests.reference import fe, fe_frame

MAT = Material(E=2.0e11, G=8.0e10, density=7800.0)
LINK = Beam.from_section(length=1.0, section=Circle(radius=0.01), material=MAT)
MU = LINK.mass_per_length

CASES = {
    "tip body after an elbow": [LINK, Angle(angle_deg=60.0), LINK,
                                RigidBody(mass=0.5 * MU, inertia_cg=2e-3 * MU, length=0.2,
                                          cg=0.15)],
    "body between links": [LINK, RigidBody(mass=0.4 * MU, inertia_cg=1e-3 * MU, length=0.1,
                                           cg=0.07), Angle(angle_deg=45.0), LINK],
    "body at the tip of an L": [LINK, Angle(angle_deg=90.0), LINK,
                                RigidBody(mass=0.3 * MU, inertia_cg=5e-4 * MU, length=0.0,
                                          cg=-0.1)],
}


def _without_offsets(elements):
    return [dataclasses.replace(e, cg=0.0) if isinstance(e, RigidBody) else e
            for e in elements]


@pytest.mark.parametrize("name", list(CASES))
def test_frame_with_offset_rigid_body_against_finite_elements(name):
    chain = Chain(CASES[name], left="clamped", right="free", state="planar_frame")
    ours = natural_frequencies(chain, count=6).omega
    fe = fe_frame.frequencies(chain, per_member=64)[:6]
    assert_allclose(ours, fe, rtol=1e-6)
    # the case is sensitive to the offset (else it could not catch its loss)
    ignored = natural_frequencies(Chain(_without_offsets(CASES[name]), left="clamped",
                                        right="free", state="planar_frame"), count=6).omega
    assert np.max(np.abs(ignored / fe - 1)) > 1e-2


def _torsion_with_tip_inertia(GJ, rhoIp, L, J_tip, omega_max):
    c = np.sqrt(GJ / rhoIp)
    ratio = rhoIp * L / J_tip
    roots = []
    for n in range(200):
        lo, hi = n * np.pi + 1e-12, (n + 0.5) * np.pi - 1e-12    # x tan x increases here
        x = brentq(lambda x: x * np.tan(x) - ratio, lo, hi, xtol=1e-15, rtol=1e-15)
        w = x * c / L
        if w > omega_max:
            break
        roots.append(w)
    return np.array(roots)


def test_straight_spatial_chain_with_offset_tip_body():
    link = Beam.from_section(length=0.8, section=Rectangle(width=0.02, height=0.01),
                             material=MAT)
    body = RigidBody(mass=0.4 * link.mass_per_length * 0.8, inertia_cg=2e-4, length=0.05,
                     cg=0.12)
    w_max = 3000.0
    spatial = natural_frequencies(Chain([link, body], left="clamped", right="free",
                                        state="spatial"), omega_max=w_max).omega
    # x-z plane with the axial motion (frame model); x-y plane bending only (the
    # bending model of tests/reference/fe.py, its own rigid-body constraint)
    xz = fe_frame.frequencies(Chain([link, body], left="clamped", right="free",
                                    state="planar_frame"), per_member=64)
    other = Beam(length=0.8, EI=link.EI_z, mass_per_length=link.mass_per_length)
    xy = fe.frequencies(Chain([other, body], left="clamped", right="free"), per_member=64)
    torsion = _torsion_with_tip_inertia(link.GJ, link.polar_inertia_per_length, 0.8,
                                        body.inertia_cg, w_max)
    ref = np.sort(np.concatenate([xz[xz < w_max], xy[xy < w_max], torsion]))
    assert spatial.size == ref.size
    assert_allclose(spatial, ref, rtol=1e-6)
    ignored = natural_frequencies(Chain([link, dataclasses.replace(body, cg=0.0)],
                                        left="clamped", right="free", state="spatial"),
                                  omega_max=w_max).omega
    assert ignored.size != ref.size or np.max(np.abs(ignored / ref - 1)) > 1e-2
