"""YAML 1.2 numbers, duplicate keys and one-line errors (dependencies.md, PyYAML trap)."""

import math

import pytest
import yaml

from flexdyn.errors import InputError
from flexdyn.io import load_yaml, loads_yaml, yamlio


@pytest.mark.parametrize(
    "text, expected",
    [("1.0e4", 1.0e4), ("70e9", 70e9), ("1e-5", 1e-5), ("1.0e+4", 1.0e4), ("-2.5", -2.5),
     ("3", 3), (".5", 0.5), ("010", 10), ("+7", 7), ("-.inf", -math.inf), ("1.", 1.0)],
)
def test_numbers_follow_yaml_1_2(text, expected):
    value = loads_yaml(f"x: {text}")["x"]
    assert value == expected
    assert isinstance(value, type(expected))


@pytest.mark.parametrize("text", ["1_000", "1_000.0", "0x10", "0o17", "0b101", "1:30",
                                  "yes", "no", "on", "off", "y"])
def test_yaml_1_1_forms_are_strings(text):
    """YAML 1.1 reads these as 1000, 16, 15, 5, 90 or booleans; YAML 1.2 (and flexdyn)
    as strings, which a number field then refuses. Bug caught: PyYAML's resolvers kept."""
    assert loads_yaml(f"x: {text}")["x"] == text


def test_yaml_1_2_booleans_and_the_key_on():
    d = loads_yaml("a: true\nb: False\non: x\n")
    assert d == {"a": True, "b": False, "on": "x"}


def test_alias_bomb_is_refused_before_it_is_built():
    """A 9-way alias nesting 7 deep expands to 4.8 million items: refused from the node
    graph (one line naming the limit), not after building or validating them."""
    from flexdyn.limits import MAX_YAML_NODES

    lines = ["a0: &a0 [1, 2, 3]"] + [
        f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, 8)]
    with pytest.raises(InputError) as info:
        loads_yaml("\n".join(lines), source="bomb.yaml")
    assert str(info.value) == (
        f"bomb.yaml: the document expands (aliases included) to more than {MAX_YAML_NODES} "
        f"nodes; flexdyn's limit on the size of a YAML document is {MAX_YAML_NODES} nodes")
    small = loads_yaml("\n".join(lines[:3]))           # a few aliases are fine
    assert len(small["a2"]) == 9 and small["a2"][0][0] == [1, 2, 3]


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


def _pure(text):
    return yaml.load(text, Loader=yamlio.FlexdynLoader)


@pytest.mark.skipif(yamlio._FastLoader is None, reason="PyYAML without libyaml")
def test_libyaml_path_loads_every_bundled_file_as_the_pure_python_loader_does():
    """The libyaml-based loader (used first, for speed) must give exactly the documents the
    pure-Python FlexdynLoader gives -- YAML 1.2 numbers and booleans included -- on every
    YAML file shipped in examples/ and docs/."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    files = sorted(root.glob("examples/**/*.yaml")) + sorted(root.glob("docs/**/*.yaml"))
    assert len(files) > 10
    for f in files:
        text = f.read_text(encoding="utf-8")
        fast = yaml.load(text, Loader=yamlio._FastLoader)
        assert fast == _pure(text), f


@pytest.mark.skipif(yamlio._FastLoader is None, reason="PyYAML without libyaml")
def test_libyaml_path_keeps_the_schema_and_duplicate_keys():
    text = "a: 1.0e4\nb: 010\nc: yes\nd: 1_000\ne: .inf\nf: TRUE\ng: 0x10\nh: 1:30\n"
    assert yaml.load(text, Loader=yamlio._FastLoader) == {
        "a": 1.0e4, "b": 10, "c": "yes", "d": "1_000", "e": float("inf"), "f": True,
        "g": "0x10", "h": "1:30"}
    with pytest.raises(yaml.YAMLError, match="duplicate key 'a'"):
        yaml.load("a: 1\na: 2\n", Loader=yamlio._FastLoader)
