"""Configuration files of ``flexdyn feedforward`` (pydantic v2, strict, no unknown fields).

The plant is the paper's uniform link (``link:``) or any model-file arm::

    arm: {model: arm.yaml, input: "0:M", output: "right:w"}   # optional hub: "0:psi"

(``model`` relative to the configuration file; ``input`` a station couple or
``joint[:K]``; modes from ``design.n_modes``). ``feedback`` is one loop or a list of
loops ``{kind: hub_pd | tip_pd | lqr, kp, kd}`` (default: one ``hub_pd`` with gains from
a rigid-body design; ``{kp, kd}`` without a kind is the paper's tip PD);
``plant: {model: fe | exact, n_elements, damping_ratio, exact_factor}``.

Bad input becomes one :class:`flexdyn.errors.InputError` line naming the file, the
item and the field, e.g. ``link.yaml: design: field 'epsilon': must be a number or
'auto' (got 'big')``. Examples: ``examples/macchelli_link.yaml``,
``examples/book_arm_slew.yaml``.
"""

from __future__ import annotations

import difflib
import math
from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import Field, ValidationError

from flexdyn.errors import InputError
from flexdyn.io.schema import NonNeg, Pos, Real, StrictModel, Unit
from flexdyn.io.yamlio import load_yaml

__all__ = ["FeedforwardConfig", "load_config", "settings_from_config"]

Method = Literal["steering", "steering_zoh", "stable_inversion", "dcp", "zpetc", "feedback"]


_Strict = StrictModel


class LinkSpec(_Strict):
    length: Pos
    E: Pos
    G: Pos
    density: Pos
    width: Pos
    height: Pos
    shear_coefficient: Pos | None = None


class ReferenceSpec(_Strict):
    kind: Literal["polynomial", "cosine", "ramp", "step"] = "polynomial"
    smoothness: Annotated[int, Field(ge=1, le=8)] = 3
    distance: Real
    duration: Pos


class ArmSpec(_Strict):
    model: str
    input: str
    output: str
    hub: str | None = None


class DesignSpec(_Strict):
    n_modes: Annotated[int, Field(ge=1, le=64)] = 4
    form: Literal["paper", "modal", "static"] | None = None
    sampling_time: Pos = 0.005
    discretization: Literal["matched", "zoh"] = "matched"
    infinite_zeros: Literal["minus_one", "all", "none"] = "minus_one"
    epsilon: Union[Literal["auto"], Real] = "auto"
    accuracy: Unit = 1e-6
    k_pre: Annotated[int, Field(ge=1, le=200000)] | None = None
    circle_tol: Unit = 1e-6


class PlantSpec(_Strict):
    model: Literal["fe", "exact"] | None = None
    n_elements: Annotated[int, Field(ge=2, le=2000)] = 100
    damping_ratio: Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False, strict=True)] = 0.0
    exact_factor: Annotated[float, Field(ge=2, le=200, allow_inf_nan=False, strict=True)] = 20.0


class FeedbackSpec(_Strict):
    kind: Literal["hub_pd", "tip_pd", "lqr"] | None = None
    kp: NonNeg | None = None
    kd: NonNeg | None = None


class SimulationSpec(_Strict):
    settle: Pos = 2.0


class FeedforwardConfig(_Strict):
    name: str = "feedforward"
    description: str | None = None
    link: LinkSpec | None = None
    arm: ArmSpec | None = None
    reference: ReferenceSpec
    design: DesignSpec = DesignSpec()
    plant: PlantSpec = PlantSpec()
    feedback: Union[FeedbackSpec, list[FeedbackSpec]] = Field(
        default_factory=lambda: [FeedbackSpec(kind="hub_pd")])
    methods: Annotated[list[Method], Field(min_length=1)] = Field(
        default_factory=lambda: ["steering", "stable_inversion", "dcp", "zpetc", "feedback"])
    simulation: SimulationSpec = SimulationSpec()
    convergence_modes: list[Annotated[int, Field(ge=1, le=256)]] = Field(
        default_factory=lambda: [1, 2, 4, 8, 16, 32])


_SECTIONS = {"link": LinkSpec, "arm": ArmSpec, "reference": ReferenceSpec,
             "design": DesignSpec, "plant": PlantSpec, "feedback": FeedbackSpec,
             "simulation": SimulationSpec}


def _message(err) -> str:
    typ, inp, ctx = err["type"], err.get("input"), err.get("ctx") or {}
    if typ == "missing":
        return "is required"
    if typ in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<",
              "less_than_equal": "<="}[typ]
        return f"must be {op} {next(iter(ctx.values()), '')} (got {inp!r})"
    if typ == "finite_number":
        return f"must be finite (got {inp!r})"
    if typ.startswith(("float", "int")):
        return f"must be {'an integer' if typ.startswith('int') else 'a number'} (got {inp!r})"
    if typ == "literal_error":
        return f"must be one of {ctx.get('expected', '')} (got {inp!r})"
    if typ in ("model_type", "dict_type", "model_attributes_type"):
        return f"must be a mapping (got {type(inp).__name__})"
    if typ == "list_type":
        return f"must be a list (got {type(inp).__name__})"
    if typ == "too_short":
        return "must not be empty"
    if typ in ("string_type",):
        return f"must be a string (got {inp!r})"
    return str(err["msg"])


def _to_input_error(exc: ValidationError, source: str) -> InputError:
    errors = exc.errors()
    extra = [e for e in errors if e["type"] == "extra_forbidden"]
    err = extra[0] if extra else errors[0]
    loc = [p for p in err["loc"] if p not in ("FeedbackSpec", "list[FeedbackSpec]")]
    # a number-or-'auto' union reports two branches: say what is accepted
    if loc and loc[-1] in ("literal['auto']", "float"):
        loc = loc[:-1]
        err = dict(err, type="eps", msg=f"must be a number or 'auto' (got {err.get('input')!r})")
    item = str(loc[0]) if loc else None
    field = ".".join(str(p) for p in loc[1:]) or None
    if len(loc) == 1 and loc[0] not in _SECTIONS:
        item, field = None, str(loc[0])
    message = _message(err)
    if err["type"] == "extra_forbidden":
        section = _SECTIONS.get(item) if field else None
        allowed = sorted((section or FeedforwardConfig).model_fields)
        name = (field or item or "").split(".")[-1]
        close = difflib.get_close_matches(name, allowed, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        message = f"unknown field{hint} (allowed: {', '.join(allowed)})"
    return InputError(message, source=source, item=item, field=field)


def load_config(path: str | Path) -> FeedforwardConfig:
    """Read and validate a configuration file (one-line :class:`InputError` otherwise)."""
    source = str(path)
    data = load_yaml(path)
    if not isinstance(data, dict):
        raise InputError(f"must be a mapping with link or arm, reference, ... (got "
                         f"{type(data).__name__})", source=source)
    try:
        cfg = FeedforwardConfig.model_validate(data)
    except ValidationError as exc:
        raise _to_input_error(exc, source) from None
    if len(set(cfg.methods)) != len(cfg.methods):
        raise InputError("lists a method twice", source=source, item="methods")
    if (cfg.link is None) == (cfg.arm is None):
        raise InputError("give exactly one of link (the paper's uniform link) and arm "
                         "(a model file)", source=source, item="link")
    from flexdyn.limits import MAX_SIMULATION_SAMPLES, limit_message

    samples = math.ceil((cfg.reference.duration + cfg.simulation.settle)
                        / cfg.design.sampling_time)
    if samples > MAX_SIMULATION_SAMPLES:
        raise InputError("(reference.duration + settle) / design.sampling_time: "
                         + limit_message(samples, limit=MAX_SIMULATION_SAMPLES,
                                         what="the samples of a simulation"),
                         source=source, item="simulation", field="settle")
    return cfg


def _loops(cfg):
    specs = cfg.feedback if isinstance(cfg.feedback, list) else [cfg.feedback]
    out = []
    for f in specs:
        kind = f.kind or ("tip_pd" if f.kp is not None or f.kd is not None else "hub_pd")
        d = {"kind": kind}
        if (f.kp is None) != (f.kd is None):
            raise InputError("give both kp and kd, or neither (rigid-body design)",
                             item="feedback", field="kp" if f.kp is None else "kd")
        if f.kp is not None:
            d.update(kp=f.kp, kd=f.kd)
        out.append(d)
    return tuple(out)


def _arm(cfg, source):
    from flexdyn.feedforward.models import ArmPlant
    from flexdyn.model.files import load_model

    a = cfg.arm
    base = Path(source).parent if source else Path(".")
    path = Path(a.model) if Path(a.model).is_absolute() else base / a.model
    if not path.is_file():
        raise InputError(f"model file {a.model!r} not found (relative to this file)",
                         item="arm", field="model")
    chain = load_model(path)
    return ArmPlant(chain=chain, input=a.input, output=a.output, hub=a.hub, name=chain.name)


def settings_from_config(cfg: FeedforwardConfig, *, source: str | None = None):
    """:class:`flexdyn.feedforward.study.StudySettings` of a validated configuration."""
    from flexdyn.feedforward.link import RotatingLink
    from flexdyn.feedforward.reference import RestToRest
    from flexdyn.feedforward.study import StudySettings

    try:
        ln = cfg.link
        link = arm = None
        if ln is not None:
            link = RotatingLink.from_section(length=ln.length, E=ln.E, G=ln.G,
                                             density=ln.density, width=ln.width,
                                             height=ln.height,
                                             shear_coefficient=ln.shear_coefficient,
                                             name=cfg.name)
        else:
            arm = _arm(cfg, source)
        r = cfg.reference
        ref = RestToRest(distance=r.distance, duration=r.duration, kind=r.kind,
                         smoothness=r.smoothness)
        d = cfg.design
        return StudySettings(link=link, arm=arm, reference=ref, n_modes=d.n_modes, form=d.form,
                             sampling_time=d.sampling_time, discretization=d.discretization,
                             infinite_zeros=d.infinite_zeros, epsilon=d.epsilon,
                             accuracy=d.accuracy, k_pre=d.k_pre, circle_tol=d.circle_tol,
                             plant=cfg.plant.model, n_elements=cfg.plant.n_elements,
                             damping_ratio=cfg.plant.damping_ratio,
                             exact_factor=cfg.plant.exact_factor, loops=_loops(cfg),
                             methods=tuple(cfg.methods),
                             settle=cfg.simulation.settle,
                             convergence_modes=tuple(cfg.convergence_modes), name=cfg.name)
    except InputError as exc:
        raise exc.with_source(source) if source else exc from None
