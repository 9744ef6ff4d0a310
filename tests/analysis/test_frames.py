"""Arms that are not straight: planar frames and spatial chains.

References: the bending and axial closed forms (a straight frame is the bending chain
plus an independent rod); the planar-bending analysis itself for each decoupled plane of
a straight spatial chain; a finite-element frame model written for the tests
(tests/reference/fe_frame.py) for the L-frame and the elbow sweep, converging at order
h^4; invariance of every frequency under a rigid rotation of the whole arm.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.analysis.eigenvalues import eigenvalues
from flexdyn.analysis.frequencies import natural_frequencies
from flexdyn.errors import ModelError
from flexdyn.model import (Angle, Beam, Chain, Circle, Controller, Joint, Material, PointMass,
                           Rectangle, TimoshenkoBeam)
from tests.reference import fe_frame

MAT = Material(E=2.0e11, G=8.0e10, density=7800.0)
LINK = Beam.from_section(length=1.0, section=Circle(radius=0.01), material=MAT)


def test_straight_frame_is_bending_plus_rod():
    frame = natural_frequencies(Chain([LINK], left="clamped", right="free",
                                      state="planar_frame"), omega_max=30000.0)
    bend = natural_frequencies(Chain([LINK], left="clamped", right="free"), omega_max=30000.0)
    c = np.sqrt(LINK.EA / LINK.mass_per_length)
    axial = np.array([(2 * n - 1) * np.pi / 2 * c for n in range(1, 10)])
    ref = np.sort(np.concatenate([bend.omega, axial[axial < 30000.0]]))
    assert frame.omega.size == ref.size
    assert_allclose(frame.omega, ref, rtol=1e-12)


def test_L_frame_against_finite_elements_converging():
    chain = Chain([LINK, Angle(angle_deg=90.0), LINK], left="clamped", right="free")
    assert chain.state == "planar_frame"
    ours = natural_frequencies(chain, count=8).omega
    errs = []
    for per in (4, 8, 16, 32):
        fe = fe_frame.frequencies(chain, per_member=per)[:8]
        errs.append(np.max(np.abs(fe[2:] / ours[2:] - 1)))
        assert np.all(fe >= ours * (1 - 2e-8))        # upper bounds, up to FE rounding
    assert errs[-1] < 1.2e-5
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders[1:] > 3.5), orders          # asymptotic order 4 once resolved


@pytest.mark.parametrize("deg", [0.0, 45.0, 90.0, 135.0, 180.0])
def test_elbow_sweep_against_finite_elements(deg):
    chain = Chain([LINK, Angle(angle_deg=deg), PointMass(mass=0.2, inertia=1e-4), LINK],
                  left="clamped", right="free", state="planar_frame")
    ours = natural_frequencies(chain, count=6).omega
    fe = fe_frame.frequencies(chain, per_member=24)[:6]
    assert_allclose(fe, ours, rtol=2e-5)


def test_straight_spatial_chain_is_four_decoupled_problems():
    link = Beam.from_section(length=0.8, section=Rectangle(width=0.02, height=0.01),
                             material=MAT)
    spatial = natural_frequencies(Chain([link], left="clamped", right="free", state="spatial"),
                                  omega_max=8000.0)
    xz = natural_frequencies(Chain([link], left="clamped", right="free"), omega_max=8000.0).omega
    other = Beam(length=0.8, EI=link.EI_z, mass_per_length=link.mass_per_length)
    xy = natural_frequencies(Chain([other], left="clamped", right="free"), omega_max=8000.0).omega
    c_ax = np.sqrt(link.EA / link.mass_per_length)
    c_t = np.sqrt(link.GJ / link.polar_inertia_per_length)
    rods = [(2 * n - 1) * np.pi / 2 * c / 0.8 for c in (c_ax, c_t) for n in range(1, 20)]
    ref = np.sort(np.concatenate([xz, xy, [r for r in rods if r < 8000.0]]))
    assert spatial.omega.size == ref.size
    assert_allclose(spatial.omega, ref, rtol=1e-11)


def test_planar_L_inside_a_spatial_chain():
    """An L in the x-z plane: the spatial spectrum contains the planar-frame spectrum."""
    frame = Chain([LINK, Angle(angle_deg=90.0), LINK], left="clamped", right="free")
    spatial = Chain([LINK, Angle(angle_deg=90.0), LINK], left="clamped", right="free",
                    state="spatial")
    f = natural_frequencies(frame, count=6).omega
    s = natural_frequencies(spatial, omega_max=f[-1] * 1.001).omega
    for w in f:
        assert np.min(np.abs(s - w)) <= 1e-11 * w


@pytest.mark.parametrize("state,axis", [("planar_frame", "y"), ("spatial", "x"),
                                        ("spatial", "z")])
def test_rotating_the_whole_arm_changes_no_frequency(state, axis):
    link = Beam.from_section(length=0.7, section=Rectangle(width=0.02, height=0.012),
                             material=MAT)
    arm = [link, Angle(angle_deg=60.0, axis="y"), PointMass(mass=0.1, inertia=1e-5), link]
    if state == "spatial":
        arm.insert(2, Angle(angle_deg=30.0, axis="z"))
    base = natural_frequencies(Chain(arm, left="clamped", right="free", state=state),
                               count=8).omega
    turned = natural_frequencies(Chain([Angle(angle_deg=37.0, axis=axis)] + arm,
                                       left="clamped", right="free", state=state),
                                 count=8).omega
    assert_allclose(turned, base, rtol=1e-12)


def test_spatial_two_link_arm_out_of_plane_closed_loop():
    """The spatial example runs through the complex eigenvalue search too."""
    link = TimoshenkoBeam.from_section(length=0.5, section=Circle(radius=0.02), material=MAT,
                                       kelvin_voigt=1e-5)
    # base joint about z: a clamped base with an elbow-type release about z
    chain = Chain([Joint(controller=Controller.pid(kp=2000.0, kd=20.0), axis="z", to="link"),
                   link, Angle(angle_deg=90.0, axis="x"), Angle(angle_deg=45.0, axis="z"), link,
                   PointMass(mass=1.0, inertia=1e-3)], left="clamped", right="free",
                  state="spatial")
    ev = eigenvalues(chain, region=(-200.0, 1.0, -1.0, 600.0))
    assert ev.winding_number == len(ev.values) > 0


def test_angle_needs_a_frame_state():
    with pytest.raises(ModelError, match="needs state planar_frame"):
        Chain([LINK, Angle(angle_deg=90.0), LINK], left="clamped", right="free",
              state="planar_bending")
    with pytest.raises(ModelError, match="EA"):
        natural_frequencies(Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0),
                                   Angle(angle_deg=90.0), LINK], left="clamped",
                                  right="free"), count=2)


@pytest.mark.parametrize("state,field,flag,factors", [
    ("planar_frame", "EA", "axially_rigid", (1e2, 1e3)),
    ("spatial", "GJ", "torsionally_rigid", (1e2, 1e3)),
])
def test_rigid_options_are_the_stiff_limit(state, field, flag, factors):
    """An axially (torsionally) rigid member is the limit EA (GJ) -> infinity: the error of
    the stiff models falls like 1/factor, so Richardson extrapolation of two of them agrees
    with the rigid option far better than either (stated simplification, exact kinematics)."""
    from dataclasses import replace

    link = Beam.from_section(length=0.8, section=Rectangle(width=0.02, height=0.012),
                             material=MAT)
    arm = lambda b: [b, Angle(angle_deg=90.0), PointMass(mass=0.3, inertia=1e-4), b]  # noqa
    if state == "spatial":
        arm = lambda b: [b, Angle(angle_deg=90.0, axis="z"), PointMass(mass=0.3, inertia=1e-4),  # noqa
                         b]
    f = lambda b: natural_frequencies(Chain(arm(b), left="clamped", right="free",  # noqa
                                            state=state), count=5).omega
    rigid = f(replace(link, **{flag: True}))
    a, b = (f(replace(link, **{field: getattr(link, field) * k})) for k in factors)
    extrap = (factors[1] * b - factors[0] * a) / (factors[1] - factors[0])
    err_b = np.max(np.abs(b / rigid - 1))
    assert np.max(np.abs(extrap / rigid - 1)) < 0.05 * err_b
    assert err_b < 1e-2
