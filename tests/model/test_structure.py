"""Structure models (node-member graphs): geometry, supports, node terms, one-line errors.

References: closed forms solved here with mpmath (simply supported beam and clamped-free
rod of a pinned/roller beam; a cantilever with a tip spring; torsion of a shaft with a
tip inertia), and the chain form of the same model for paths (the chain is swept by its
own meeting sweeps; the structure by the graph's frontal elimination).
"""

from __future__ import annotations

import math
import subprocess
import sys

import mpmath as mp
import numpy as np
import pytest

from flexdyn.analysis import natural_frequencies
from flexdyn.analysis.frf import frequency_response
from flexdyn.analysis.structure import node_response
from flexdyn.errors import ModelError
from flexdyn.model import Angle, Beam, Chain, PointMass
from flexdyn.model.structure import Member, Node, Structure
from flexdyn.model.structure_file import structure_from_dict


@pytest.fixture(autouse=True)
def _thirty_digits():
    """The closed forms below are solved with 30 digits (restored afterwards: the mpmath
    precision is global and other tests' references set their own)."""
    with mp.workdps(30):
        yield


def beam(L, **kw):
    p = dict(EI=1.0, EA=100.0, mass_per_length=1.0)
    p.update(kw)
    return Beam(length=L, **p)


def test_a_chain_written_as_a_path_gives_the_chain_form_frequencies_and_frf():
    """Planar frame L (a 90 degree turn): the chain with an ``angle`` element and the same
    structure with absolute directions (the chain's +90 turn about y points the second
    member along -z: direction -90) agree to 1e-14 (frequencies) and 1e-12 (FRF)."""
    ch = Chain([beam(0.4), beam(0.3), Angle(angle_deg=90.0), beam(0.6)], left="clamped",
               right="free", state="planar_frame")
    st = Structure(nodes=[Node("base"), Node("mid"), Node("elbow"), Node("tip")],
                   members=[Member("base", "mid", (beam(0.4),)),
                            Member("mid", "elbow", (beam(0.3),)),
                            Member("elbow", "tip", (beam(0.6),), direction_deg=-90.0)],
                   supports={"base": "clamped"})
    np.testing.assert_allclose(st.positions["tip"], [0.7, 0.0, -0.6], atol=1e-15)
    f1 = natural_frequencies(ch, count=12)
    f2 = natural_frequencies(st, count=12)
    assert f2.rigid_body_modes == 0
    np.testing.assert_allclose(f2.omega, f1.omega, rtol=1e-14)
    assert np.all((f2.lower <= f1.omega) & (f1.omega <= f2.upper))
    w = np.array([0.7, 3.0, 11.0, 40.0])
    h1 = frequency_response(ch, input="right:V", output="2:w", omega=w).response
    # the chain's tip force V acts along the last member's local z, which the +90 turn
    # about y has made global +x; station 2's w (second member's local z) is global z
    h2 = node_response(st, input="tip:u", output="elbow:w", omega=w).response
    np.testing.assert_allclose(h2, h1, rtol=1e-12)


def test_spatial_path_matches_the_chain_form():
    """A spatial chain turning about z then y, as three nodes with direction vectors."""
    def b(L):
        return Beam(length=L, EI=2.0, EA=300.0, GJ=1.5, EI_z=3.0, mass_per_length=1.2,
                    polar_inertia_per_length=0.01)
    ch = Chain([b(0.7), Angle(angle_deg=90, axis="z"), b(0.5), Angle(angle_deg=90, axis="y"),
                b(0.4)], left="clamped", right="free", state="spatial")
    st = Structure(nodes=[Node("0"), Node("1"), Node("2")], state="spatial",
                   members=[Member("0", "1", (b(0.7),), direction=(1, 0, 0)),
                            Member("1", "2", (b(0.5), Angle(angle_deg=90, axis="y"), b(0.4)),
                                   direction=(0, 1, 0))],
                   supports={"0": "clamped"})
    np.testing.assert_allclose(st.positions["2"], [0.7, 0.5, -0.4], atol=1e-15)
    f1, f2 = natural_frequencies(ch, count=12), natural_frequencies(st, count=12)
    np.testing.assert_allclose(f2.omega, f1.omega, rtol=2e-14)


def _roots(f, guesses):
    return [float(mp.findroot(f, g)) for g in guesses]


def test_pinned_and_roller_supports_give_the_simply_supported_beam():
    """Pinned at a (both translations), roller_z at b (z fixed, free along x): bending
    modes (n pi)^2 sqrt(EI / rhoA) / L^2, axial modes of a fixed-free rod
    (2k - 1) pi / 2 sqrt(EA / rhoA) / L -- closed forms."""
    L, EI, EA, rho = 2.0, 3.0, 500.0, 1.5
    st = Structure(nodes=[Node("a"), Node("b")],
                   members=[Member("a", "b", (Beam(length=L, EI=EI, EA=EA,
                                                   mass_per_length=rho),))],
                   supports={"a": "pinned", "b": "roller_z"})
    f = natural_frequencies(st, count=8)
    bend = [(n * math.pi) ** 2 * math.sqrt(EI / rho) / L**2 for n in range(1, 9)]
    rod = [(2 * k - 1) * math.pi / 2 * math.sqrt(EA / rho) / L for k in range(1, 9)]
    ref = np.sort(bend + rod)[:8]
    np.testing.assert_allclose(f.omega, ref, rtol=1e-13)
    assert np.all((f.lower <= ref * (1 + 1e-15)) & (ref * (1 - 1e-15) <= f.upper))
    # roller_x instead: x fixed at b as well, z free -- a pinned-free beam with a rigid
    # rotation about a (1 rigid-body mode) and fixed-fixed axial modes
    st2 = Structure(nodes=st.nodes, members=st.members,
                    supports={"a": "pinned", "b": "roller_x"})
    assert st2.rigid_body_modes() == 1
    f2 = natural_frequencies(st2, count=3)
    # pinned-free bending: tan(x) = tanh(x) (x = 3.9266, 7.0686, ...), fixed-fixed rod k pi
    xs = [float(mp.findroot(lambda x: mp.sin(x) * mp.cosh(x) - mp.cos(x) * mp.sinh(x), g))
          for g in (3.93, 7.07, 10.21, 13.35)]
    ref2 = np.sort([x**2 * math.sqrt(EI / rho) / L**2 for x in xs] +
                   [k * math.pi * math.sqrt(EA / rho) / L for k in (1, 2, 3)])[:3]
    np.testing.assert_allclose(f2.omega[:3], ref2, rtol=1e-13)


def test_node_spring_gives_the_cantilever_with_a_tip_spring():
    """Clamped-free beam with a spring k on the tip's transverse displacement:
    1 + cos x cosh x - kappa / x^3 (cos x sinh x - sin x cosh x) = 0, x = beta L,
    kappa = k L^3 / EI (the tip-mass equation with M omega^2 -> -k)."""
    L, EI, rho, k = 1.0, 2.0, 0.5, 30.0
    st = Structure(nodes=[Node("root"), Node("tip", springs={"w": k})],
                   members=[Member("root", "tip", (Beam(length=L, EI=EI, EA=1e4,
                                                        mass_per_length=rho),))],
                   supports={"root": "clamped"})
    kap = k * L**3 / EI
    eq = lambda x: 1 + mp.cos(x) * mp.cosh(x) - kap / x**3 * (  # noqa: E731
        mp.cos(x) * mp.sinh(x) - mp.sin(x) * mp.cosh(x))
    xs = _roots(eq, [2.3, 4.8, 7.9])
    ref = [x**2 * math.sqrt(EI / rho) / L**2 for x in xs]
    f = natural_frequencies(st, omega_max=ref[-1] * 1.01)
    bend = [w for w in f.omega if abs(w / ref[0] - 1) < 0.01 or abs(w / ref[1] - 1) < 0.01
            or abs(w / ref[2] - 1) < 0.01]
    np.testing.assert_allclose(bend, ref, rtol=1e-13)


def test_anisotropic_node_inertia_in_a_spatial_structure():
    """A shaft along x with a tip body whose principal inertias are (Jx, Jy, Jz), axes
    turned about x (so Jx stays on the shaft axis): torsion, theta = sin(k x) with the
    tip condition GJ theta'(L) = Jx omega^2 theta(L), i.e. GJ k cos(k L) = Jx omega^2
    sin(k L), k = omega sqrt(rho_p / GJ) -- and turning the axes about z (mixing x and y)
    changes the spectrum."""
    L, GJ, rp, Jx = 1.0, 4.0, 0.02, 0.05
    c, s = math.cos(0.3), math.sin(0.3)
    axes = ((1, 0, 0), (0, c, s), (0, -s, c))
    shaft = Beam(length=L, EI=50.0, EI_z=60.0, EA=1e4, GJ=GJ, mass_per_length=0.1,
                 polar_inertia_per_length=rp)
    st = Structure(nodes=[Node("root"), Node("tip", inertia=(Jx, 0.2, 0.3), inertia_axes=axes)],
                   members=[Member("root", "tip", (shaft,), direction=(1, 0, 0))],
                   supports={"root": "clamped"}, state="spatial")
    a = math.sqrt(rp / GJ)
    # first root of GJ a cos(a w L) = Jx w sin(a w L), with a w L in (0, pi / 2)
    w1 = float(mp.findroot(lambda w: GJ * a * mp.cos(a * w * L) - Jx * w * mp.sin(a * w * L),
                           (0.1 / (a * L), 1.5 / (a * L)), solver="anderson"))
    assert 0 < a * w1 * L < math.pi / 2
    f = natural_frequencies(st, omega_max=w1 * 1.5)
    assert np.min(np.abs(f.omega / w1 - 1)) < 1e-13
    turned = Structure(nodes=[Node("root"), Node("tip", inertia=(Jx, 0.2, 0.3),
                                                 inertia_axes=((c, s, 0), (-s, c, 0), (0, 0, 1)))],
                       members=st.members, supports=st.supports, state="spatial")
    g = natural_frequencies(turned, omega_max=w1 * 1.5)
    assert np.min(np.abs(g.omega / w1 - 1)) > 1e-3


def test_free_triangle_has_three_rigid_body_modes_and_a_pinned_one_has_one():
    spec = {"name": "tri", "nodes": {"a": {}, "b": {}, "c": {}},
            "members": [{"from": "a", "to": "b", "direction_deg": 0, "elements": [B]},
                        {"from": "b", "to": "c", "direction_deg": 120, "elements": [B]},
                        {"from": "c", "to": "a", "direction_deg": 240, "elements": [B]}]}
    assert structure_from_dict(spec).rigid_body_modes() == 3
    assert structure_from_dict({**spec, "supports": {"a": "pinned"}}).rigid_body_modes() == 1
    assert structure_from_dict({**spec, "supports": {"a": "clamped"}}).rigid_body_modes() == 0


B = {"type": "beam", "length": 1.0, "EI": 1.0, "EA": 100.0, "mass_per_length": 1.0}


def _spec(**kw):
    spec = {"name": "t", "nodes": {"a": {}, "b": {}, "c": {}},
            "members": [{"from": "a", "to": "b", "direction_deg": 0, "elements": [B]},
                        {"from": "b", "to": "c", "direction_deg": 90, "elements": [B]}]}
    spec.update(kw)
    return spec


@pytest.mark.parametrize("change, message", [
    (dict(members=[{"from": "a", "to": "b", "direction_deg": 0, "elements": [B]},
                   {"from": "b", "to": "c", "direction_deg": 120, "elements": [B]},
                   {"from": "c", "to": "a", "direction_deg": 250, "elements": [B]}]),
     "s.yaml: members[1]: field 'to': the loop closed by this member from 'b' to 'c' does "
     "not close: its end misses node 'c' by 0.174311 m"),
    (dict(members=[{"from": "a", "to": "q", "elements": [B]}]),
     "s.yaml: members[0]: field 'to': unknown node 'q' (nodes: a, b, c)"),
    (dict(members=[{"from": "a", "to": "b", "elements": [B]}]),
     "s.yaml: nodes: field 'c': node 'c' is not connected to node 'a' by members"),
    (dict(supports={"b": "rolling"}),
     "s.yaml: supports: field 'b': must be one of 'clamped', 'pinned', 'sliding', 'free', "
     "'roller_x', 'roller_y' or 'roller_z' (got 'rolling')"),
    (dict(supports={"d": "pinned"}),
     "s.yaml: supports: field 'd': unknown node 'd' (nodes: a, b, c)"),
    (dict(supports={"b": "roller_y"}),
     "s.yaml: supports: field 'b': a roller_y support has no translation along y in a "
     "planar_frame structure"),
    (dict(members=[{"from": "a", "to": "b", "elements": [{**B, "EI": -1.0}]}]),
     "s.yaml: members[0].elements[0] (beam): field 'EI': must be > 0.0 (got -1.0)"),
    (dict(members=[{"from": "a", "to": "b", "directon_deg": 0, "elements": [B]}]),
     "s.yaml: members[0]: field 'directon_deg': unknown field; did you mean "
     "'direction_deg'? (allowed: direction, direction_deg, elements, from, roll_deg, to)"),
    (dict(nodes={"a": {"mas": 1.0}, "b": {}, "c": {}}),
     "s.yaml: nodes.a: field 'mas': unknown field; did you mean 'mass'? (allowed: dampers, "
     "inertia, inertia_axes, mass, springs)"),
    (dict(nodes={"a": {"mass": 1.0, "springs": {"q": 1.0}}, "b": {}, "c": {}}),
     "s.yaml: nodes.a: field 'springs': unknown displacement 'q' for state planar_frame "
     "(expected one of u, w, psi)"),
])
def test_bad_structures_get_one_line_errors(change, message):
    with pytest.raises(ModelError) as exc:
        s = structure_from_dict(_spec(**change), source="s.yaml")
        s.program
    assert str(exc.value) == message


def test_cli_bad_structure_exit_2_one_line(tmp_path):
    import yaml

    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(_spec(members=[{"from": "a", "to": "q", "elements": [B]}])))
    r = subprocess.run([sys.executable, "-m", "flexdyn", "frequencies", str(p), "--count", "2"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "unknown node 'q'" in r.stderr
    assert "Traceback" not in r.stderr


def test_anisotropic_point_mass_in_a_spatial_chain():
    """The same shaft as a chain with a ``mass`` element of three principal inertias:
    the torsion closed form above, and the model-file form of the element."""
    from flexdyn.model import chain_from_dict

    L, GJ, rp, Jx = 1.0, 4.0, 0.02, 0.05
    spec = {"name": "shaft", "state": "spatial", "boundary": {"left": "clamped", "right": "free"},
            "elements": [{"type": "beam", "length": L, "EI": 50.0, "EI_z": 60.0, "EA": 1e4,
                          "GJ": GJ, "mass_per_length": 0.1, "polar_inertia_per_length": rp},
                         {"type": "mass", "mass": 0.0, "inertia": [Jx, 0.2, 0.3],
                          "inertia_axes": [[1, 0, 0], [0, 0.6, 0.8], [0, -0.8, 0.6]]}]}
    ch = chain_from_dict(spec)
    a = math.sqrt(rp / GJ)
    w1 = float(mp.findroot(lambda w: GJ * a * mp.cos(a * w * L) - Jx * w * mp.sin(a * w * L),
                           (0.1 / (a * L), 1.5 / (a * L)), solver="anderson"))
    f = natural_frequencies(ch, omega_max=w1 * 1.5)
    assert np.min(np.abs(f.omega / w1 - 1)) < 1e-13
    with pytest.raises(ModelError, match="three orthonormal rows"):
        chain_from_dict({**spec, "elements": [spec["elements"][0], {
            **spec["elements"][1], "inertia_axes": [[1, 0, 0], [0, 1, 0], [0, 1, 0]]}]})


def test_closed_loop_eigenvalues_with_a_controlled_joint_at_a_node():
    """The damped PD-joint arm of tests/analysis/test_damped_reference.py (joint to ground
    behind gear and shaft, Kelvin-Voigt beam, tip mass) written as a structure: a pinned
    base node, one member (joint, beam) and the tip mass as a node. Every eigenvalue is
    a root of the independent reference determinant (tests/reference/mp_chain.py) to
    1e-9 and none is missed (winding number = reference count)."""
    from flexdyn.analysis.eigenvalues import eigenvalues
    from flexdyn.model import Controller, Joint
    from tests.analysis import test_damped_reference as R

    joint = Joint(controller=Controller.pid(kp=R.KP, kd=R.KD), to="ground",
                  motor_inertia=R.JM, gear_ratio=R.N, shaft_stiffness=R.KS)
    arm = Beam(length=R.BL, EI=R.BEI, mass_per_length=R.BRHO, kelvin_voigt=R.BETA)
    st = Structure(nodes=[Node("base"), Node("tip", mass=R.TM, inertia=R.TJ)],
                   members=[Member("base", "tip", (joint, arm))], supports={"base": "pinned"},
                   state="planar_bending")
    ev = eigenvalues(st, region=R.REGION)
    assert len(ev.values) >= 4
    for v in ev.values:
        with mp.workdps(40):
            r = complex(mp.findroot(R._ref, mp.mpc(v), verify=False))
        assert abs(complex(R._ref(r))) < 1e-6 * abs(complex(R._ref(r * (1 + 1e-6))))
        assert abs(r - v) <= 1e-9 * abs(v), (v, r)
    assert round(R._reference_count(R.REGION)) == ev.winding_number == len(ev.values)


def test_planar_bending_path_with_point_elements_matches_the_chain():
    """A planar_bending chain with a mass, a hinge and a ground spring: as a structure the
    mass sits on a node, the hinge and the spring inside members; the chain form's
    frequencies to 1e-14."""
    from flexdyn.model import GroundSpring, Hinge

    b1 = Beam(length=0.5, EI=2.0, mass_per_length=1.0)
    b2 = Beam(length=0.7, EI=1.0, mass_per_length=0.8)
    ch = Chain([b1, PointMass(mass=0.3, inertia=0.01), b2, Hinge(k_rot=5.0), b1,
                GroundSpring(k=40.0)], left="clamped", right="free")
    st = Structure(nodes=[Node("0"), Node("m", mass=0.3, inertia=0.01), Node("tip")],
                   members=[Member("0", "m", (b1,)),
                            Member("m", "tip", (b2, Hinge(k_rot=5.0), b1, GroundSpring(k=40.0)))],
                   supports={"0": "clamped"}, state="planar_bending")
    f1, f2 = natural_frequencies(ch, count=10), natural_frequencies(st, count=10)
    np.testing.assert_allclose(f2.omega, f1.omega, rtol=1e-14)


def test_rigid_member_and_pinned_connection_match_the_chain():
    """A member that is only a rigid body (its end node carried rigidly by the other end's
    coordinates) and a member starting with a pin (a pinned connection at its node)."""
    from flexdyn.model import Pin, RigidBody

    def b(L):
        return beam(L)
    rb = RigidBody(mass=0.5, inertia_cg=0.02, length=0.3, cg=0.1)
    ch = Chain([b(0.6), rb, b(0.5)], left="clamped", right="free", state="planar_frame")
    st = Structure(nodes=[Node("a"), Node("b"), Node("c"), Node("d")],
                   members=[Member("a", "b", (b(0.6),)), Member("b", "c", (rb,)),
                            Member("c", "d", (b(0.5),))], supports={"a": "clamped"})
    np.testing.assert_allclose(natural_frequencies(st, count=8).omega,
                               natural_frequencies(ch, count=8).omega, rtol=1e-14)
    ch = Chain([b(0.6), Pin(), b(0.5), PointMass(mass=0.2)], left="clamped", right="free",
               state="planar_frame")
    st = Structure(nodes=[Node("a"), Node("b"), Node("c", mass=0.2)],
                   members=[Member("a", "b", (b(0.6),)), Member("b", "c", (Pin(), b(0.5)))],
                   supports={"a": "clamped"})
    f1, f2 = natural_frequencies(ch, count=8), natural_frequencies(st, count=8)
    assert f1.rigid_body_modes == f2.rigid_body_modes == 1
    np.testing.assert_allclose(f2.omega, f1.omega, rtol=1e-14)
