"""Model-file schema (pydantic v2) and the conversion of its errors to one line.

Numbers are strict (a quoted ``"1.0"`` or ``true`` is rejected, NaN and infinity
are rejected), unknown fields are errors (typos are caught, with a suggestion).
"""

from __future__ import annotations

import difflib
from typing import Annotated, ClassVar, Literal, Union

from pydantic import Field, ValidationError, model_validator

from flexdyn.errors import ModelError
from flexdyn.io.schema import NonNeg, Pos, Real, StrictModel
from flexdyn.io.yamlio import YAML11_NUMBER

__all__ = ["ModelFile", "validation_error_to_model_error", "yaml11_hint"]

Boundary = Literal["clamped", "free", "pinned", "sliding"]
_Strict = StrictModel


class CircleSpec(_Strict):
    shape: Literal["circle"]
    radius: Pos


class RectangleSpec(_Strict):
    shape: Literal["rectangle"]
    width: Pos
    height: Pos


class TubeSpec(_Strict):
    shape: Literal["tube"]
    outer_radius: Pos
    wall: Pos


SectionSpec = Annotated[Union[CircleSpec, RectangleSpec, TubeSpec], Field(discriminator="shape")]


class MaterialSpec(_Strict):
    E: Pos
    G: Pos
    density: Pos


class _BeamBase(_Strict):
    length: Pos
    EI: Pos | None = None
    mass_per_length: Pos | None = None
    EA: Pos | None = None
    GJ: Pos | None = None
    EI_z: Pos | None = None
    polar_inertia_per_length: Pos | None = None
    axially_rigid: bool = False
    torsionally_rigid: bool = False
    section: SectionSpec | None = None
    material: MaterialSpec | None = None
    kelvin_voigt: NonNeg = 0.0
    damping_per_length: NonNeg = 0.0

    _direct: ClassVar[tuple] = ("EI", "mass_per_length")

    @model_validator(mode="after")
    def _one_description(self):
        direct = [getattr(self, f) is not None for f in self._direct]
        geo = [self.section is not None, self.material is not None]
        if any(direct) and any(geo):
            raise ValueError("give either " + " and ".join(self._direct) +
                             ", or section and material, not both")
        if any(geo) and not all(geo):
            missing = "material" if self.section is not None else "section"
            raise ValueError(f"'{missing}' is required together with "
                             f"'{'section' if missing == 'material' else 'material'}'")
        if not any(geo) and not all(direct):
            missing = [f for f, d in zip(self._direct, direct) if not d]
            raise ValueError(f"missing field '{missing[0]}' (or give section and material)")
        return self


class BeamSpec(_BeamBase):
    type: Literal["beam"]


class TimoshenkoSpec(_BeamBase):
    type: Literal["timoshenko_beam"]
    kGA: Pos | None = None
    rotary_inertia_per_length: NonNeg | None = None
    rotary_inertia_per_length_z: NonNeg | None = None
    shear_coefficient: Pos | None = None

    _direct: ClassVar[tuple] = ("EI", "kGA", "mass_per_length")


class MassSpec(_Strict):
    type: Literal["mass"]
    mass: NonNeg
    inertia: NonNeg | Annotated[list[NonNeg], Field(min_length=3, max_length=3)] = 0.0
    inertia_axes: Annotated[list[Annotated[list[Real], Field(min_length=3, max_length=3)]],
                            Field(min_length=3, max_length=3)] | None = None


class RigidBodySpec(_Strict):
    type: Literal["rigid_body"]
    mass: NonNeg
    inertia_cg: NonNeg = 0.0
    length: NonNeg = 0.0
    cg: Real = 0.0


class GroundSpringSpec(_Strict):
    type: Literal["ground_spring"]
    k: NonNeg = 0.0
    k_rot: NonNeg = 0.0
    c: NonNeg = 0.0
    c_rot: NonNeg = 0.0
    k_axial: NonNeg = 0.0


Axis = Literal["x", "y", "z"]


class HingeSpec(_Strict):
    type: Literal["hinge"]
    k_rot: Pos
    axis: Axis | None = None


class AngleSpec(_Strict):
    type: Literal["angle"]
    angle_deg: Real
    axis: Axis = "y"


class RigidPDSpec(_Strict):
    frequency_hz: Pos
    damping_ratio: Pos


class ControllerSpec(_Strict):
    kp: NonNeg | None = None
    kd: NonNeg | None = None
    ki: NonNeg | None = None
    num: Annotated[list[Real], Field(min_length=1)] | None = None
    den: Annotated[list[Real], Field(min_length=1)] | None = None
    allow_unstable: bool = False
    rigid_pd: RigidPDSpec | None = None

    @model_validator(mode="after")
    def _one_form(self):
        forms = [any(v is not None for v in (self.kp, self.kd, self.ki)),
                 self.num is not None or self.den is not None,
                 self.rigid_pd is not None]
        if sum(forms) != 1:
            raise ValueError("give exactly one of {kp, kd, ki}, {num, den} or {rigid_pd}")
        if forms[1] and (self.num is None or self.den is None):
            raise ValueError("a transfer function needs both 'num' and 'den'")
        return self


class JointSpec(_Strict):
    type: Literal["joint"]
    to: Literal["ground", "link"] = "ground"
    axis: Axis | None = None
    controller: ControllerSpec
    motor_inertia: NonNeg = 0.0
    gear_ratio: Pos = 1.0
    shaft_stiffness: Pos | None = None


class ParallelSpec(_Strict):
    type: Literal["parallel"]
    branches: Annotated[list[Annotated[list["ElementSpec"], Field(min_length=1)]],
                        Field(min_length=2)]


class PinSpec(_Strict):
    type: Literal["pin"]
    axis: Axis | None = None


class SupportSpec(_Strict):
    type: Literal["support"]


ElementSpec = Annotated[
    Union[BeamSpec, TimoshenkoSpec, MassSpec, RigidBodySpec, GroundSpringSpec, HingeSpec,
          PinSpec, SupportSpec, JointSpec, ParallelSpec, AngleSpec],
    Field(discriminator="type"),
]


ParallelSpec.model_rebuild()


class BoundarySpec(_Strict):
    left: Boundary
    right: Boundary


class FrequenciesJob(_Strict):
    count: Annotated[int, Field(gt=0, le=100000, strict=True)] | None = None
    omega_max: Pos | None = None


class FrfJob(_Strict):
    input: str = "right:V"
    output: str = "right:w"
    omega: str | None = None   # MIN:MAX:POINTS
    log: bool = True


class ModesJob(_Strict):
    count: Annotated[int, Field(gt=0, le=1000, strict=True)] = 3
    points: Annotated[int, Field(ge=2, le=10000, strict=True)] = 41


class EigenvaluesJob(_Strict):
    region: str                 # RE_MIN:RE_MAX:IM_MIN:IM_MAX


class ImpulseJob(_Strict):
    input: str = "right:V"
    output: str = "right:w"
    t_max: Pos
    step: bool = False


class SweepJob(_Strict):
    param: str                  # PATH=START:STOP:N
    region: str | None = None   # eigenvalues in this region ...
    count: Annotated[int, Field(gt=0, le=1000, strict=True)] | None = None  # ... or frequencies
    label: str | None = None

    @model_validator(mode="after")
    def _one(self):
        if (self.region is None) == (self.count is None):
            raise ValueError("give exactly one of 'region' (eigenvalues) and 'count' "
                             "(natural frequencies)")
        return self


class AnalysesSpec(_Strict):
    frequencies: FrequenciesJob | None = None
    frf: list[FrfJob] | FrfJob | None = None
    modes: ModesJob | None = None
    eigenvalues: EigenvaluesJob | None = None
    impulse: list[ImpulseJob] | ImpulseJob | None = None
    sweep: list[SweepJob] | SweepJob | None = None


class ModelFile(_Strict):
    name: str = "model"
    description: str | None = None
    state: Literal["planar_bending", "planar_frame", "spatial"] | None = None
    boundary: BoundarySpec
    elements: Annotated[list[ElementSpec], Field(min_length=1)]
    analyses: AnalysesSpec | None = None


_ALLOWED_ELEMENT_FIELDS = {
    "beam": sorted(BeamSpec.model_fields), "timoshenko_beam": sorted(TimoshenkoSpec.model_fields),
    "mass": sorted(MassSpec.model_fields), "rigid_body": sorted(RigidBodySpec.model_fields),
    "ground_spring": sorted(GroundSpringSpec.model_fields), "hinge": sorted(HingeSpec.model_fields),
    "pin": ["axis", "type"], "support": ["type"], "joint": sorted(JointSpec.model_fields), "parallel": ["branches", "type"],
    "angle": sorted(AngleSpec.model_fields),
}


_SECTION_SHAPES = {"circle": CircleSpec, "rectangle": RectangleSpec, "tube": TubeSpec}


def yaml11_hint(value) -> str:
    """A hint for a YAML 1.1 number form (``1_000``, ``0x10``, ``1:30``) read as a string.

    Examples
    --------
    >>> yaml11_hint("1_000")
    "; write a plain decimal number (model files follow YAML 1.2: '1_000', '0x10' and '1:30' are not numbers)"
    >>> yaml11_hint("stiff")
    ''
    """
    if isinstance(value, str) and YAML11_NUMBER.match(value.strip()):
        return ("; write a plain decimal number (model files follow YAML 1.2: '1_000', '0x10' "
                "and '1:30' are not numbers)")
    return ""


def _describe_loc(loc, data):
    """Split a pydantic location into (item, field)."""
    loc = list(loc)
    if not loc:
        return None, None
    if loc[0] == "elements" and len(loc) >= 2 and isinstance(loc[1], int):
        idx = loc[1]
        rest = loc[2:]
        etype = None
        try:
            etype = data["elements"][idx].get("type")
        except (KeyError, IndexError, TypeError, AttributeError):
            pass
        if rest and rest[0] == etype:
            rest = rest[1:]
        # drop discriminator tags of nested unions (section shapes)
        cleaned = []
        for p in rest:
            if p in _SECTION_SHAPES:
                continue
            if isinstance(p, int) and cleaned:
                cleaned[-1] += f"[{p}]"
            else:
                cleaned.append(str(p))
        item = f"elements[{idx}]" + (f" ({etype})" if isinstance(etype, str) else "")
        return item, ".".join(cleaned) or None
    if loc[0] == "analyses":
        return "analyses", ".".join(str(p) for p in loc[1:]) or None
    if len(loc) == 1:
        return None, str(loc[0])
    return str(loc[0]), ".".join(str(p) for p in loc[1:])


def _message(err, field):
    typ = err["type"]
    inp = err.get("input")
    ctx = err.get("ctx") or {}
    if typ == "missing":
        return "is required"
    if typ == "extra_forbidden":
        return "unknown field"
    if typ == "union_tag_invalid":
        tag = ctx.get("tag")
        expected = ctx.get("expected_tags", "")
        disc = ctx.get("discriminator", "'type'").strip("'")
        return f"unknown {('element ' + disc) if disc == 'type' else disc} {tag!r}; expected one of {expected}"
    if typ == "union_tag_not_found":
        disc = ctx.get("discriminator", "'type'").strip("'")
        return f"missing field '{disc}'"
    if typ in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<",
              "less_than_equal": "<="}[typ]
        bound = next(iter(ctx.values()), "")
        return f"must be {op} {bound} (got {inp!r})"
    if typ in ("finite_number",):
        return f"must be finite (got {inp!r})"
    if typ in ("float_type", "float_parsing", "int_type", "int_parsing"):
        kind = "an integer" if typ.startswith("int") else "a number"
        return f"must be {kind} (got {inp!r})" + yaml11_hint(inp)
    if typ in ("bool_type", "bool_parsing"):
        hint = " (YAML 1.2: yes, no, on and off are strings)" if isinstance(inp, str) and \
            inp.lower() in ("yes", "no", "on", "off", "y", "n") else ""
        return f"must be true or false (got {inp!r}){hint}"
    if typ == "literal_error":
        return f"must be one of {ctx.get('expected', '')} (got {inp!r})"
    if typ == "value_error":
        return str(err["msg"]).removeprefix("Value error, ")
    if typ in ("dict_type", "model_type", "model_attributes_type"):
        return f"must be a mapping (got {type(inp).__name__})"
    if typ == "list_type":
        return f"must be a list (got {type(inp).__name__})"
    if typ == "too_short":
        return "must not be empty"
    return str(err["msg"])


def validation_error_to_model_error(exc: ValidationError, data, *, source=None) -> ModelError:
    """The first (most specific) error as a one-line :class:`ModelError`."""
    errors = exc.errors()
    # a misspelt field also makes the right one "missing": report the typo
    extra = [e for e in errors if e["type"] == "extra_forbidden"]
    err = extra[0] if extra else errors[0]
    item, field = _describe_loc(err["loc"], data if isinstance(data, dict) else {})
    message = _message(err, field)
    if err["type"] == "extra_forbidden" and field:
        allowed = None
        if item and item.startswith("elements[") and "." in field:
            # a nested mapping (section, material): list that mapping's fields
            shape = next((p for p in err["loc"] if p in _SECTION_SHAPES), None)
            allowed = sorted(_SECTION_SHAPES[shape].model_fields) if shape else (
                sorted(MaterialSpec.model_fields) if field.startswith("material.") else None)
        elif item and item.startswith("elements["):
            etype = item.split("(")[-1].rstrip(")") if "(" in item else None
            allowed = _ALLOWED_ELEMENT_FIELDS.get(etype)
            owners = [t for t, fields in _ALLOWED_ELEMENT_FIELDS.items()
                      if t != etype and field in fields]
            if allowed and owners:
                # a field of another element type: say so rather than suggest a look-alike
                # (a beam's 'rotary_inertia_per_length' is not 'polar_inertia_per_length')
                message = (f"unknown field for a {etype}; it is a field of "
                           f"{' and '.join(owners)} (allowed here: {', '.join(allowed)})")
                return ModelError(message, source=source, item=item, field=field)
        elif item is None:
            allowed = sorted(ModelFile.model_fields)
        if allowed:
            close = difflib.get_close_matches(field.split(".")[-1], allowed, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            message = f"unknown field{hint} (allowed: {', '.join(allowed)})"
    return ModelError(message, source=source, item=item, field=field)
