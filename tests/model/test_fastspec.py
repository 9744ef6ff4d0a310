"""The pydantic-free fast path of model files against the schema it mirrors.

Reference: :mod:`flexdyn.model.schema` (pydantic). Every example model file and a set of
edge cases (defaults, explicit nulls, integers for floats, sections) must give the same
specs on both paths; files the fast path refuses (errors, joints, parallel elements,
analyses) go to the schema. Bugs caught: a fast path that accepts what the schema refuses
(a bool or a string for a number, an unknown field, both EI and a section), or that
builds different values (a missing default, an int kept as int).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from flexdyn.io.yamlio import load_yaml
from flexdyn.model.fastspec import fast_specs
from flexdyn.model.schema import ModelFile

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.yaml"))

BEAM = {"type": "beam", "length": 1, "EI": 2.0, "mass_per_length": 3.0}
CASES = [
    {"boundary": {"left": "clamped", "right": "free"}, "elements": [BEAM]},
    {"name": "x", "description": None, "state": "planar_frame",
     "boundary": {"left": "pinned", "right": "sliding"},
     "elements": [dict(BEAM, EA=4, kelvin_voigt=0.01, EI_z=None),
                  {"type": "timoshenko_beam", "length": 0.5,
                   "section": {"shape": "tube", "outer_radius": 0.04, "wall": 0.004},
                   "material": {"E": 70e9, "G": 26e9, "density": 2700}},
                  {"type": "mass", "mass": 1}, {"type": "rigid_body", "mass": 4, "cg": -0.1},
                  {"type": "ground_spring", "k_rot": 5}, {"type": "hinge", "k_rot": 50},
                  {"type": "pin", "axis": "z"}, {"type": "support"},
                  {"type": "angle", "angle_deg": 90}],
     "analyses": {"frequencies": {"count": 3}, "frf": [{"omega": "1:2:3"}, {"log": False}],
                  "modes": {"points": 5}, "eigenvalues": {"region": "-1:1:0:2"},
                  "impulse": {"t_max": 1}, "sweep": [{"param": "p", "count": 2}]}},
]
REFUSED = [
    {"boundary": {"left": "clamped", "right": "free"}, "elements": [BEAM],
     "analyses": {"modes": {"count": True}}},
    {"boundary": {"left": "clamped", "right": "free"}, "elements": [BEAM],
     "analyses": {"sweep": {"param": "p"}}},
    {"boundary": {"left": "clamped", "right": "free"}, "elements": [BEAM],
     "analyses": {"frequencies": {"count": 0}}},
    {"boundary": {"left": "clamped", "right": "free"}, "elements": [dict(BEAM, EI=True)]},
    {"boundary": {"left": "clamped", "right": "free"}, "elements": [dict(BEAM, EI="1")]},
    {"boundary": {"left": "clamped", "right": "free"}, "elements": [dict(BEAM, Ei=1.0)]},
    {"boundary": {"left": "clamped", "right": "free"}, "elements": [dict(BEAM, EI=-1.0)]},
    {"boundary": {"left": "clamped", "right": "free"},
     "elements": [dict(BEAM, section={"shape": "circle", "radius": 0.1})]},
    {"boundary": {"left": "clamped", "right": "fixed"}, "elements": [BEAM]},
    {"boundary": {"left": "clamped", "right": "free"}, "elements": []},
    {"boundary": {"left": "clamped", "right": "free"}, "elements": [BEAM], "extra": 1},
    {"boundary": {"left": "clamped", "right": "free"},
     "elements": [{"type": "mass", "mass": float("nan")}]},
]


def _pydantic(data):
    spec = ModelFile.model_validate(data)
    return (spec.name, spec.state, spec.boundary.left, spec.boundary.right,
            [e.model_dump() for e in spec.elements],
            spec.analyses.model_dump(exclude_none=True) if spec.analyses else None)


def _dump(ns):
    out = {}
    for k, v in vars(ns).items():
        out[k] = _dump(v) if hasattr(v, "__dict__") else v
    return out


def _fast(data):
    f = fast_specs(data)
    return None if f is None else f[:4] + ([_dump(e) for e in f[4]], f[5])


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_examples_agree_with_the_schema(path):
    data = load_yaml(path)
    fast = _fast(data)
    if fast is None:            # joints, parallel elements, analyses: the schema's case
        return
    ref = _pydantic(data)
    assert fast == ref
    assert all(type(x[k]) is type(y[k]) for x, y in zip(fast[4], ref[4]) for k in x
               if x[k] is not None)


@pytest.mark.parametrize("data", CASES)
def test_cases_agree_with_the_schema(data):
    assert _fast(data) == _pydantic(data)


@pytest.mark.parametrize("data", REFUSED)
def test_what_the_fast_path_refuses(data):
    assert fast_specs(data) is None


def test_the_common_examples_take_the_fast_path():
    assert _fast(load_yaml(EXAMPLES[0].parent / "book_arm.yaml")) is not None
