"""One pydantic base and one set of number types for every file schema: each file type
refuses a quoted number, a boolean for a number, NaN and an unknown field the same way.

Bug caught: a schema with its own, looser configuration (the M-C-K files accepted
``"2"`` and ``true`` as numbers, being non-strict)."""

import pytest

from flexdyn.errors import InputError
from flexdyn.feedforward.config import FeedforwardConfig
from flexdyn.io import loads_yaml
from flexdyn.io.schema import StrictModel
from flexdyn.lumped.model_file import _ModelFile, mck_from_dict
from flexdyn.model.files import chain_from_dict
from flexdyn.model.schema import ModelFile
from flexdyn.slew.arm_spec import ArmProblemFile
from flexdyn.slew.spec import ProblemFile, problem_from_dict

MODEL = "boundary: {left: clamped, right: free}\nelements:\n" \
        "  - {type: beam, length: 1.0, EI: VALUE, mass_per_length: 1.0}\n"
MCK = "M: [[1.0]]\nK: [[VALUE]]\n"
SLEW = ("dynamics: {type: linear, A: [[0, 1], [0, 0]], B: [[0], [VALUE]]}\n"
        "initial: {x1: [0], x2: [0]}\nfinal: {x1: [1], x2: [0]}\n"
        "controls: {lower: [-1], upper: [1]}\n")

LOADERS = {"model": (MODEL, lambda d: chain_from_dict(d, source="f.yaml")),
           "mck": (MCK, lambda d: mck_from_dict(d, source="f.yaml")),
           "slew": (SLEW, lambda d: problem_from_dict(d, source="f.yaml"))}


def test_every_schema_has_the_one_base():
    for cls in (ModelFile, _ModelFile, ProblemFile, ArmProblemFile, FeedforwardConfig):
        assert issubclass(cls, StrictModel)
        assert cls.model_config["extra"] == "forbid" and cls.model_config["strict"]


@pytest.mark.parametrize("kind", sorted(LOADERS))
def test_valid_file_loads(kind):
    text, load = LOADERS[kind]
    load(loads_yaml(text.replace("VALUE", "2")))


@pytest.mark.parametrize("kind", sorted(LOADERS))
@pytest.mark.parametrize("bad", ['"2"', "true", ".nan", "1_000", "0x10"])
def test_numbers_are_refused_alike(kind, bad):
    text, load = LOADERS[kind]
    with pytest.raises(InputError) as info:
        load(loads_yaml(text.replace("VALUE", bad)))
    assert str(info.value).startswith("f.yaml: ") and "\n" not in str(info.value)


@pytest.mark.parametrize("kind", sorted(LOADERS))
def test_unknown_field_is_refused(kind):
    text, load = LOADERS[kind]
    with pytest.raises(InputError, match="unknown field|extra|not permitted"):
        load(loads_yaml(text.replace("VALUE", "2") + "typo_field: 1\n"))
