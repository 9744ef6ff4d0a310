"""The explorer's edited model: fields, units, validation identical to model files, YAML."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from flexdyn.errors import InputError
from flexdyn.explore.model_state import ModelState
from flexdyn.explore.protocol import parse_message
from flexdyn.io.yamlio import load_yaml

from .conftest import ROOT, cli_json

ARM = "examples/book_arm.yaml"
CONTROLLED = "examples/book_arm_controlled.yaml"


def _state(path):
    return ModelState(load_yaml(ROOT / path), source=path)


def test_fields_list_every_number_with_its_unit():
    st = _state(ARM)
    fields = {f.path: f for f in st.fields()}
    raw = load_yaml(ROOT / ARM)
    assert fields["elements[0].k_rot"].value == raw["elements"][0]["k_rot"] == 6.28e4
    assert fields["elements[1].section.outer_radius"].value == 0.04
    assert fields["elements[1].material.E"].unit == "Pa"
    assert fields["elements[8].inertia_cg"].unit == "kg m^2"
    assert fields["boundary.left"].kind == "choice" and fields["boundary.left"].value == "pinned"
    # counted by hand in the file: k_rot; 4 tubes x (length, outer_radius, wall, E, G,
    # density); 3 masses x (mass, inertia); the payload's mass, inertia_cg, length, cg
    n_numbers = 1 + 4 * 6 + 3 * 2 + 4
    assert sum(f.kind == "number" for f in fields.values()) == n_numbers


def test_anchored_section_is_shared_and_edited_once():
    st = _state(CONTROLLED)
    f = {x.path: x for x in st.fields()}
    assert f["elements[3].section.outer_radius"].shared_with == \
        "elements[1].section.outer_radius"
    st.edit("elements[1].section.outer_radius", "0.06")
    radii = [el["section"]["outer_radius"] for el in st.data["elements"] if "section" in el]
    assert radii == [0.06] * 4          # all four tubes, as `flexdyn sweep` does


@pytest.mark.parametrize("field,text", [("elements[1].length", "-0.35"),
                                        ("elements[2].mass", "heavy"),
                                        ("elements[1].section.wall", ".nan"),
                                        ("boundary.left", "glued")])
def test_bad_value_gives_the_command_line_message_and_keeps_the_model(tmp_path, field, text):
    st = _state(ARM)
    before = st.data
    with pytest.raises(InputError) as exc:
        st.edit(field, text)
    assert st.data is before and st.version == 0
    # reference: the command line on a model file holding the same value, under the same
    # relative path (the message names the file)
    data = load_yaml(ROOT / ARM)
    node, key = _locate(data, field)
    node[key] = yaml.safe_load(text) if text != ".nan" else float("nan")
    bad = tmp_path / ARM
    bad.parent.mkdir(parents=True)
    bad.write_text(yaml.safe_dump(data, sort_keys=False))
    status, _, err = cli_json("frequencies", ARM, "--count", "2", cwd=tmp_path)
    assert status == 2
    assert err.strip() == f"flexdyn frequencies: error: {exc.value}"


def _locate(data, path):
    import re

    toks = [t for t in re.findall(r"[A-Za-z_]\w*|\[\d+\]", path)]
    node = data
    for t in toks[:-1]:
        node = node[int(t[1:-1])] if t.startswith("[") else node[t]
    return node, toks[-1]


def test_edit_accepts_yaml_numbers_and_rejects_unknown_paths():
    st = _state(ARM)
    st.edit("elements[0].k_rot", "3.0e4")
    assert st.data["elements"][0]["k_rot"] == 30000.0
    assert st.chain.elements[0].k_rot == 30000.0
    with pytest.raises(InputError, match="no editable field"):
        st.edit("elements[0].__class__", "1")
    with pytest.raises(InputError, match="no editable field"):
        st.edit("name", "x")
    with pytest.raises(InputError, match="at most 64 characters"):
        st.edit("elements[0].k_rot", "1" * 65)
    with pytest.raises(InputError, match="a single value"):
        st.edit("elements[0].k_rot", "[1, 2]")


def test_yaml_tags_are_not_constructed(tmp_path, monkeypatch):
    """A value is data: a Python-object tag is a YAML error, nothing runs."""
    st = _state(ARM)
    monkeypatch.chdir(tmp_path)
    marker = tmp_path / "ran"
    text = "!!python/object/apply:os.system ['touch ran']"
    assert len(text) <= 64
    with pytest.raises(InputError, match="not valid YAML"):
        st.edit("elements[0].k_rot", text)
    assert not marker.exists()


def test_saved_yaml_loads_back_to_the_same_model(tmp_path):
    from flexdyn.model import load_model

    st = _state(CONTROLLED)
    st.edit("elements[1].section.outer_radius", "0.045")
    st.edit("elements[2].mass", "9")
    path = tmp_path / "saved.yaml"
    path.write_text(st.to_yaml())
    back = load_yaml(path)
    assert back == st.data
    chain = load_model(path)
    assert [el.mass for el in chain.elements if hasattr(el, "mass") and
            type(el).__name__ == "PointMass"] == [9.0, 4.0, 1.0]
    # the anchor survives: every tube has the new radius
    assert [el["section"]["outer_radius"] for el in back["elements"] if "section" in el] \
        == [0.045] * 4


@pytest.mark.parametrize("text,match", [
    ('{"op": "eval", "code": "1"}', "op"),
    ('{"op": "edit", "path": "elements[0].k_rot", "value": "1", "x": 1}', "Extra inputs"),
    ('{"op": "edit", "path": "elements[0].k_rot; rm", "value": "1"}', "pattern"),
    ('{"op": "search", "region": [0, 1, 2]}', "at least 4"),
    ('{"op": "search", "region": [0, -1, 0, 1]}', "no area"),
    ('{"op": "search", "region": [0, NaN, 0, 1]}', "finite"),
    ('{"op": "sweep", "path": "elements[0].k_rot", "start": 1, "stop": 2, "n": 1000, '
     '"region": [0, 1, 0, 1]}', "less than or equal to 101"),
    ("not json", "not a JSON message"),
])
def test_messages_are_validated(text, match):
    with pytest.raises(InputError, match=match):
        parse_message(text)


def test_valid_messages_parse():
    m = parse_message('{"op": "view", "count": 5, "frf": {"input": "right:V", '
                      '"output": "0:psi", "omega": "1:100:50"}}')
    view = m.apply({"count": 8, "frf": None, "response": None, "modes": 4, "points": 41})
    assert view["count"] == 5 and view["frf"]["output"] == "0:psi" and view["modes"] == 4
    assert Path(ARM).suffix == ".yaml"
