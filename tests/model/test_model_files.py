"""Model files: the documented form loads; bad input gives one line naming the file,
the element and the field (ModelError, exit 2 at the command line)."""

import textwrap

import numpy as np
import pytest
from numpy.testing import assert_allclose

from flexdyn.errors import InputError, ModelError
from flexdyn.io import loads_yaml
from flexdyn.model import (Beam, Chain, Circle, Material, Pin, PointMass, Rectangle, Support,
                           TimoshenkoBeam, Tube, chain_from_dict, load_model, section_properties)

ISSUE_FORM = textwrap.dedent("""\
    name: example
    boundary: {left: clamped, right: free}        # clamped | free | pinned | sliding
    elements:                                     # left to right
      - {type: beam, length: 0.5, EI: 1.0, mass_per_length: 1.0}           # Euler-Bernoulli
      - {type: timoshenko_beam, length: 0.5, EI: 1.0, kGA: 400.0, mass_per_length: 1.0,
         rotary_inertia_per_length: 0.001}
      - {type: mass, mass: 0.3, inertia: 0.01}   # point mass and rotary inertia at a station
      - {type: rigid_body, mass: 4.0, inertia_cg: 0.01, length: 0.2, cg: 0.1}
      - {type: ground_spring, k: 1.0e4, k_rot: 0.0}   # springs from the station to ground
      - {type: hinge, k_rot: 50.0}               # joins two sections: slope jumps by M / k_rot
      - {type: pin}                              # moment-free hinge (k_rot = 0)
      - {type: support}                          # intermediate pinned support
      - {type: beam, length: 0.5, section: {shape: tube, outer_radius: 0.04, wall: 0.004},
         material: {E: 70.0e9, G: 26.0e9, density: 2700}}
    """)


def load(text, name="m.yaml"):
    return chain_from_dict(loads_yaml(text, source=name), source=name)


def test_issue_form_loads():
    chain = load(ISSUE_FORM)
    assert chain.n_elements == 9 and chain.left == "clamped" and chain.right == "free"
    assert [e.type_name for e in chain.elements][:3] == ["beam", "timoshenko_beam", "mass"]
    tube = chain.elements[-1]
    ro, ri = 0.04, 0.036
    assert_allclose(tube.EI, 70e9 * np.pi * (ro**4 - ri**4) / 4, rtol=1e-14)
    assert_allclose(tube.mass_per_length, 2700 * np.pi * (ro**2 - ri**2), rtol=1e-14)


def test_cowper_shear_coefficients():
    """Cowper (1966) at nu = 0.3, three digits as tabulated: circle 0.886, rectangle 0.850."""
    mat = Material(E=2.6, G=1.0, density=1.0)      # nu = 0.3
    assert_allclose(Circle(radius=1.0).shear_coefficient(mat.nu), 0.886, rtol=1e-3)
    assert_allclose(Rectangle(width=1, height=2).shear_coefficient(mat.nu), 0.850, rtol=1e-3)
    # thin tube -> 2(1 + nu)/(4 + 3 nu) (Cowper's thin-walled circular tube)
    assert_allclose(Tube(outer_radius=1.0, wall=1e-6).shear_coefficient(mat.nu),
                    2 * 1.3 / (4 + 0.9), rtol=1e-5)
    p = section_properties(Rectangle(width=0.01, height=0.02), Material(E=2e11, G=8e10,
                                                                         density=7800))
    assert_allclose(p.EI, 2e11 * 0.01 * 0.02**3 / 12)


BAD = [
    ("length: 0.5, EI: 1.0", "length: -0.5, EI: 1.0", "elements[0] (beam): field 'length': must be > 0"),
    ("length: 0.5, EI: 1.0", "length: 0.5, EI: 0.0", "elements[0] (beam): field 'EI': must be > 0"),
    ("length: 0.5, EI: 1.0", "length: 0.5, EI: stiff", "field 'EI': must be a number (got 'stiff')"),
    ("length: 0.5, EI: 1.0", "length: 0.5, EI: .nan", "field 'EI': must be finite"),
    ("length: 0.5, EI: 1.0", "lenght: 0.5, EI: 1.0", "unknown field; did you mean 'length'?"),
    ("{type: beam, length: 0.5, EI: 1.0", "{type: bem, length: 0.5, EI: 1.0", "unknown element type 'bem'"),
    ("kGA: 400.0,", "", "elements[1] (timoshenko_beam): missing field 'kGA'"),
    ("{left: clamped, right: free}", "{left: clamped, right: loose}", "boundary: field 'right': must be one of"),
    ("{type: hinge, k_rot: 50.0}", "{type: hinge}", "elements[5] (hinge): field 'k_rot': is required"),
    ("wall: 0.004", "wall: 0.05", "elements[8] (beam): field 'wall': wall thickness 0.05 exceeds"),
    ("wall: 0.004", "wal: 0.004", "field 'section.wal': unknown field; did you mean 'wall'? "
     "(allowed: outer_radius, shape, wall)"),
    ("density: 2700", "densty: 2700", "field 'material.densty': unknown field; did you mean "
     "'density'? (allowed: E, G, density)"),
]


@pytest.mark.parametrize("old,new,expected", BAD, ids=[b[2][:30] for b in BAD])
def test_bad_input_one_line(old, new, expected):
    text = ISSUE_FORM.replace(old, new, 1)
    assert text != ISSUE_FORM
    with pytest.raises(ModelError) as info:
        load(text)
    msg = str(info.value)
    assert msg.startswith("m.yaml: ") and "\n" not in msg
    assert expected in msg, msg


def test_pin_at_a_free_end():
    with pytest.raises(ModelError, match=r"elements\[1\] \(pin\).*pin at a free end"):
        Chain([Beam(length=1, EI=1, mass_per_length=1), Pin()], left="clamped", right="free")
    with pytest.raises(ModelError, match="pin at a free end"):
        Chain([Pin(), PointMass(mass=1.0), Beam(length=1, EI=1, mass_per_length=1)],
              left="free", right="clamped")
    # at a clamped end a pin is meaningful (it makes the end pinned)
    Chain([Pin(), Beam(length=1, EI=1, mass_per_length=1)], left="clamped", right="free")


def test_two_pins_in_a_row():
    with pytest.raises(ModelError, match="two pins"):
        Chain([Beam(length=1, EI=1, mass_per_length=1), Pin(), Support(), Pin(),
               Beam(length=1, EI=1, mass_per_length=1)], left="clamped", right="free")


def test_python_constructors_validate():
    with pytest.raises(ModelError, match="field 'EI'"):
        Beam(length=1.0, EI=-2.0, mass_per_length=1.0)
    with pytest.raises(ModelError, match="field 'kGA'"):
        TimoshenkoBeam(length=1.0, EI=2.0, kGA=float("inf"), mass_per_length=1.0)
    with pytest.raises(ModelError, match="no elements"):
        Chain([], left="clamped", right="free")


def test_file_errors(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        load_model(tmp_path / "missing.yaml")
    p = tmp_path / "list.yaml"
    p.write_text("- 1\n- 2\n")
    with pytest.raises(ModelError, match="must be a mapping"):
        load_model(p)


EXACT = [
    # a field of another element type is named as such (it used to suggest the look-alike
    # 'polar_inertia_per_length', another quantity)
    ("{type: beam, length: 0.5, EI: 1.0, mass_per_length: 1.0}",
     "{type: beam, length: 0.5, EI: 1.0, mass_per_length: 1.0, rotary_inertia_per_length: 0.1}",
     "m.yaml: elements[0] (beam): field 'rotary_inertia_per_length': unknown field for a beam; "
     "it is a field of timoshenko_beam (allowed here: EA, EI, EI_z, GJ, axially_rigid, "
     "damping_per_length, kelvin_voigt, length, mass_per_length, material, "
     "polar_inertia_per_length, section, torsionally_rigid, type)"),
    # YAML 1.1 number forms are strings in YAML 1.2: refused with a hint
    ("length: 0.5, EI: 1.0,", "length: 0.5, EI: 1_000,",
     "m.yaml: elements[0] (beam): field 'EI': must be a number (got '1_000'); write a plain "
     "decimal number (model files follow YAML 1.2: '1_000', '0x10' and '1:30' are not "
     "numbers)"),
    ("{type: mass, mass: 0.3, inertia: 0.01}", "{type: mass, mass: 0x10, inertia: 0.01}",
     "m.yaml: elements[2] (mass): field 'mass': must be a number (got '0x10'); write a plain "
     "decimal number (model files follow YAML 1.2: '1_000', '0x10' and '1:30' are not "
     "numbers)"),
    ("{type: beam, length: 0.5, EI: 1.0, mass_per_length: 1.0}",
     "{type: beam, length: 0.5, EI: 1.0, mass_per_length: 1.0, axially_rigid: yes}",
     "m.yaml: elements[0] (beam): field 'axially_rigid': must be true or false (got 'yes') "
     "(YAML 1.2: yes, no, on and off are strings)"),
]


@pytest.mark.parametrize("old,new,line", EXACT, ids=[e[2][22:60] for e in EXACT])
def test_bad_input_exact_line(old, new, line):
    text = ISSUE_FORM.replace(old, new, 1)
    assert text != ISSUE_FORM
    with pytest.raises(ModelError) as info:
        load(text)
    assert str(info.value) == line
