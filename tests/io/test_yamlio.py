"""YAML 1.2 numbers, duplicate keys and one-line errors (dependencies.md, PyYAML trap)."""

import math

import pytest

from flexdyn.errors import InputError
from flexdyn.io import load_yaml, loads_yaml


@pytest.mark.parametrize(
    "text, expected",
    [("1.0e4", 1.0e4), ("70e9", 70e9), ("1e-5", 1e-5), ("1.0e+4", 1.0e4), ("-2.5", -2.5),
     ("3", 3), (".5", 0.5), ("1_000.0", 1000.0)],
)
def test_numbers_follow_yaml_1_2(text, expected):
    value = loads_yaml(f"x: {text}")["x"]
    assert value == expected
    assert isinstance(value, type(expected))


def test_real_strings_stay_strings():
    assert loads_yaml("EI: stiff")["EI"] == "stiff"
    assert loads_yaml("v: 1e")["v"] == "1e"


def test_nan_loads_as_float_for_later_rejection():
    assert math.isnan(loads_yaml("x: .nan")["x"])


def test_duplicate_key_is_an_error():
    with pytest.raises(InputError, match="duplicate key 'a'"):
        loads_yaml("a: 1\na: 2\n", source="m.yaml")


def test_syntax_error_names_file_and_line(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("a: [1, 2\nb: 3\n")
    with pytest.raises(InputError) as info:
        load_yaml(p)
    msg = str(info.value)
    assert str(p) in msg and "line" in msg and "\n" not in msg


def test_missing_file():
    with pytest.raises(InputError, match="file not found"):
        load_yaml("/nonexistent/model.yaml")


def test_unsafe_tags_rejected():
    with pytest.raises(InputError):
        loads_yaml("x: !!python/object/apply:os.system ['echo hi']")
