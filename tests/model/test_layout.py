"""The undeformed geometry of chains (``flexdyn.model.layout``).

References: hand-computed coordinates (closed forms: sums of link vectors turned by the
stated angles, right-handed about the stated axes), and -- for the sense of a turn -- a
static compliance ratio of an elbowed frame derived by hand from beam theory, computed
by flexdyn's transfer matrices (which never look at the layout).

Bug caught: a drawing whose turns go the wrong way (the sense of ``angle`` is easy to
flip: a chain's positive angle turns toward -z, structure files' ``direction_deg``
counts toward +z); stations named or placed off by one; a layout that is not JSON.
"""

import json
import math

import numpy as np
import pytest

from flexdyn.analysis import frequency_response
from flexdyn.errors import ModelError
from flexdyn.model import (Angle, Beam, Chain, GroundSpring, Parallel, PointMass, RigidBody,
                           Support, load_model)
from flexdyn.model.layout import Layout, LayoutMember, LayoutNode, LayoutSupport, chain_layout

TOL = 1e-14          # positions are sums of a few products of cos/sin: rounding only


def beam(L=1.0, **kw):
    return Beam(length=L, EI=1.0, mass_per_length=1.0, EA=100.0, **kw)


def spatial_beam(L):
    return Beam(length=L, EI=1.0, mass_per_length=1.0, EA=100.0, GJ=0.8, EI_z=1.2,
                polar_inertia_per_length=0.01)


def pos(lay, name):
    return lay.node(name).position


def test_planar_L_frame_stations_and_frame():
    """Clamped L-frame, 0.8 m then a +90 degree turn then 0.5 m: stations at (0, 0),
    (0.8, 0), (0.8, 0) and (0.8, -0.5) in (x, z); the second member's local x is -z,
    its local z is +x (the frame turned right-handedly about y)."""
    lay = chain_layout(Chain([beam(0.8), Angle(angle_deg=90), beam(0.5)], state="planar_frame"))
    assert [n.name for n in lay.nodes] == ["0", "1", "2", "right"]
    expect = {"0": (0, 0, 0), "1": (0.8, 0, 0), "2": (0.8, 0, 0), "right": (0.8, 0, -0.5)}
    for name, p in expect.items():
        np.testing.assert_allclose(pos(lay, name), p, atol=TOL * 0.8, rtol=0)
    m0, m1 = lay.members
    assert (m0.start, m0.end, m1.start, m1.end) == ("0", "1", "2", "right")
    assert (m0.label, m1.label, m1.kind) == ("elements[0] beam", "elements[2] beam", "beam")
    np.testing.assert_allclose(m0.axes, np.eye(3), atol=TOL)
    np.testing.assert_allclose(m1.axes, [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], atol=TOL)
    assert m1.length == pytest.approx(0.5, abs=TOL)
    assert m1.direction_deg == pytest.approx(-90.0, abs=1e-12)
    assert [(s.node, s.kind) for s in lay.supports] == [("0", "clamped")]
    assert lay.planar and lay.state == "planar_frame"


@pytest.mark.parametrize("a", [90.0, -90.0, 30.0, -60.0, 135.0])
def test_turn_sense_positive_angle_turns_toward_minus_z(a):
    """After ``angle_deg: a`` the next station is at ``L (cos a, 0, -sin a)`` from the
    turn: a +90 turn puts it at z = -L, so with z up a positive angle is clockwise, and
    its direction from +x toward +z is ``-a``."""
    L = 1.3
    lay = chain_layout(Chain([beam(1.0), Angle(angle_deg=a), beam(L)], state="planar_frame"))
    r = math.radians(a)
    np.testing.assert_allclose(pos(lay, "right"), [1.0 + L * math.cos(r), 0.0, -L * math.sin(r)],
                               atol=1e-14, rtol=0)
    assert lay.members[1].direction_deg == pytest.approx(-a, abs=1e-12)


@pytest.mark.parametrize("a", [90.0, 30.0, -60.0])
def test_turn_sense_agrees_with_the_transfer_matrices(a):
    """The layout's sense of a turn is the physics' sense (statics of the elbowed frame).

    Clamped link 1 (length L1) along x, a turn ``a``, link 2 (L2); a static axial force F
    at the tip, along link 2's axis ``e = (e_x, e_z)``. By hand (Euler-Bernoulli, EI, EA):
    the corner moves by ``F (e_x L1 / EA, e_z L1^3 / (3 EI))``; link 2 only translates and
    turns about the corner, the turn moving the tip across e; so
    ``w_corner / u_tip = e_z C / (e_z^2 C + e_x^2 L1/EA + L2/EA)`` with ``C = L1^3/(3 EI)``.
    ``w_corner`` (station 1, global z) and ``u_tip`` (along link 2) come from flexdyn's
    frequency response at a near-static frequency; ``e_z`` from the layout.
    """
    L1, L2, EI, EA = 1.0, 0.7, 1.0, 1.0e3
    chain = Chain([Beam(length=L1, EI=EI, mass_per_length=1.0, EA=EA), Angle(angle_deg=a),
                   Beam(length=L2, EI=EI, mass_per_length=1.0, EA=EA)], state="planar_frame")
    e = chain_layout(chain).members[1].axes[:, 0]
    assert e[2] == pytest.approx(-math.sin(math.radians(a)), abs=1e-14)
    w = frequency_response(chain, input="right:N", output="1:w", omega=[1e-4]).response[0]
    u = frequency_response(chain, input="right:N", output="right:u", omega=[1e-4]).response[0]
    C = L1**3 / (3 * EI)
    expected = e[2] * C / (e[2] ** 2 * C + e[0] ** 2 * L1 / EA + L2 / EA)
    assert (w / u).real == pytest.approx(expected, rel=1e-6)   # omega^2 m L^4/EI ~ 1e-8


def test_spatial_chain_stations_and_frames():
    """Beam 1 m along x; +90 about z (x -> +y): 0.5 m to (1, 0.5, 0); then +90 about the
    new y (= global -x), turning the new x toward minus the new z (= -z): 0.7 m to
    (1, 0.5, -0.7). The last frame: x = -z, y = -x, z = +y (right-handed)."""
    chain = Chain([spatial_beam(1.0), Angle(angle_deg=90, axis="z"), spatial_beam(0.5),
                   Angle(angle_deg=90, axis="y"), spatial_beam(0.7), PointMass(mass=0.3)],
                  state="spatial")
    lay = chain_layout(chain)
    expect = {"0": (0, 0, 0), "1": (1, 0, 0), "2": (1, 0, 0), "3": (1, 0.5, 0),
              "4": (1, 0.5, 0), "5": (1, 0.5, -0.7), "right": (1, 0.5, -0.7)}
    for name, p in expect.items():
        np.testing.assert_allclose(pos(lay, name), p, atol=TOL, rtol=0)
    np.testing.assert_allclose(lay.members[1].axes, [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
                               atol=TOL)
    np.testing.assert_allclose(lay.members[2].axes, [[0, -1, 0], [0, 0, 1], [-1, 0, 0]],
                               atol=TOL)
    for m in lay.members:
        R = m.axes
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=TOL)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=TOL)
    assert not lay.planar
    assert math.isnan(lay.members[1].direction_deg)        # along +y: out of the x-z plane
    assert lay.node("right").mass == 0.3 and lay.node("right").kind == "mass"


def test_point_elements_supports_and_rigid_bodies():
    """Point elements sit at their station (named and labelled there); boundary
    conditions, intermediate supports and ground springs are supports; a rigid body
    with a length is a member."""
    chain = Chain([GroundSpring(k_rot=10.0), beam(0.5), PointMass(mass=3.0, inertia=1.5),
                   Support(), beam(0.5), RigidBody(mass=2.0, length=0.2, cg=0.1)],
                  left="pinned", right="sliding")
    lay = chain_layout(chain)
    assert lay.state == "planar_bending" and lay.planar
    assert [n.name for n in lay.nodes] == ["0", "1", "2", "3", "4", "5", "right"]
    m = lay.node("3")
    assert (m.kind, m.mass, m.label) == ("mass", 3.0, "m=3, J=1.5")
    np.testing.assert_allclose(m.position, [0.5, 0, 0], atol=TOL)
    assert [(s.node, s.kind) for s in lay.supports] == [
        ("0", "pinned"), ("1", "spring"), ("4", "pinned"), ("right", "sliding")]
    assert [(mm.kind, mm.start, mm.end) for mm in lay.members] == [
        ("beam", "1", "2"), ("beam", "4", "5"), ("rigid_body", "5", "right")]
    np.testing.assert_allclose(pos(lay, "right"), [1.2, 0, 0], atol=TOL)
    assert lay.members[2].label == "elements[5] rigid_body m=2"


def test_parallel_branches_are_drawn_between_the_shared_stations():
    par = Parallel(branches=((beam(0.6),), (beam(0.3), PointMass(mass=1.0), beam(0.3))))
    lay = chain_layout(Chain([beam(0.4), par, PointMass(mass=0.5)]))
    branches = [m for m in lay.members if m.kind == "parallel_branch"]
    assert len(branches) == 2
    for b in branches:
        assert (b.start, b.end, b.index) == ("1", "2", 1)
        np.testing.assert_allclose(b.points[0], [0.4, 0, 0], atol=TOL)
        np.testing.assert_allclose(b.points[-1], [1.0, 0, 0], atol=TOL)
    assert "beam, mass, beam" in branches[1].label
    np.testing.assert_allclose(pos(lay, "right"), [1.0, 0, 0], atol=TOL)


def test_to_dict_is_json_and_matches_the_layout():
    lay = chain_layout(load_model("examples/two_link_arm_90.yaml"))
    d = json.loads(json.dumps(lay.to_dict()))
    assert (d["name"], d["state"]) == ("two_link_arm_90", "planar_frame")
    assert [n["name"] for n in d["nodes"]] == [n.name for n in lay.nodes]
    for n, dn in zip(lay.nodes, d["nodes"]):
        assert dn["position"] == n.position.tolist() and dn["mass"] == n.mass
    m = d["members"][1]
    assert (m["start"], m["end"], m["kind"]) == ("5", "6", "beam")
    np.testing.assert_allclose(m["points"][-1], [0.6, 0, -0.5], atol=1e-15)
    assert m["direction_deg"] == pytest.approx(-90.0)
    assert d["supports"] == [{"node": "0", "kind": "clamped"}]


def test_generic_layout_checks_its_invariants():
    a = LayoutNode(name="a", position=[0, 0, 0])
    b = LayoutNode(name="b", position=[1, 0, 1], mass=2.0, label="m=2")
    m = LayoutMember(index=0, label="members[0]", start="a", end="b",
                     points=[[0, 0, 0], [1, 0, 1]], axes=np.eye(3), kind="rod")
    lay = Layout(name="s", state="planar_frame", nodes=(a, b), members=(m,),
                 supports=(LayoutSupport(node="a", kind="roller_x"),))
    assert m.direction_deg == pytest.approx(45.0)          # from +x toward +z
    assert lay.extent == 1.0 and not a.position.flags.writeable
    with pytest.raises(ModelError, match="unknown node 'c'"):
        Layout(name="s", state="x", nodes=(a,), members=(
            LayoutMember(index=0, label="members[0]", start="a", end="c",
                         points=[[0, 0, 0], [1, 0, 0]], axes=np.eye(3), kind="beam"),))
    with pytest.raises(ModelError, match="used twice"):
        Layout(name="s", state="x", nodes=(a, a), members=())
    with pytest.raises(ModelError, match=r"shape \(3,\)"):
        LayoutNode(name="c", position=[0, 0])
    with pytest.raises(ModelError, match="at least two points"):
        LayoutMember(index=0, label="m", start="a", end="b", points=[[0, 0, 0]],
                     axes=np.eye(3), kind="beam")


def test_plot_planar_and_spatial(tmp_path):
    """The drawing: x-z axes with equal aspect for planar layouts, 3-D for spatial ones;
    one line per member; the file is written."""
    planar = chain_layout(load_model("examples/angle_sign.yaml"))
    fig = planar.plot(path=tmp_path / "p.png")
    ax = fig.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m]", "z [m]")
    assert ax.get_aspect() == 1.0 and ax.get_title() == "angle_sign (planar_frame)"
    assert (tmp_path / "p.png").stat().st_size > 5000
    spatial = chain_layout(load_model("examples/spatial_arm.yaml"))
    fig = spatial.plot()
    assert fig.axes[0].name == "3d"
    import matplotlib.pyplot as plt

    plt.close("all")
