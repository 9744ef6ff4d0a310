"""Slew problem files on a model file (``dynamics: {type: chain}``): schema -> problem.

::

    dynamics:
      type: chain
      model: ../book_arm.yaml          # a flexdyn model file, relative to this file
      input: "0:M"                     # a station couple (M) or force (V), or joint[:K]
      modes: 3                         # flexible modes kept; rigid-body modes always kept
      static_correction: false
      damping: neglect                 # damped chains: design on the undamped counterpart
    outputs:                           # named outputs: station:quantity, or a weighted sum
      hub: "0:psi"
      tip: "right:w"
      deflection: {"right:w": 1.0, "0:psi": -1.15}
    initial: {rest: true}
    final: {rest: true, outputs: {hub: 1.0}}
    controls: {lower: [-50], upper: [50]}
    objective: {time: 1.0}
    path_constraints:                  # on: output, or elastic (minus the rigid-body part)
      - {on: output, name: deflection, lower: -0.002, upper: 0.002}
    verification: {window: 0.5}       # seconds of residual vibration after t_f

``time`` and ``method`` as in :mod:`flexdyn.slew.spec`. A validation error is one line
naming the file, the item and the field.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import Field, ValidationError

from flexdyn.errors import InputError
from flexdyn.slew.spec import (ControlsSpec, MethodSpec, Num, ObjectiveSpec, TimeSpecModel,
                               _pydantic_to_input_error, _Strict, _unbool_on)

__all__ = ["ArmProblemFile", "arm_problem_from_dict"]


class ChainDynamicsSpec(_Strict):
    type: Literal["chain"]
    model: str
    input: str
    modes: Annotated[int, Field(ge=1, le=200)]
    static_correction: bool = False
    damping: Literal["neglect", "keep"] = "neglect"


class BoundsSpec(_Strict):
    lower: Num | None = None
    upper: Num | None = None


class EndSpec(_Strict):
    rest: bool = True
    outputs: dict[str, Union[Num, BoundsSpec]] = {}


class ArmPathSpec(_Strict):
    on: Literal["output", "elastic"] = "output"
    name: str
    lower: Num | None = None
    upper: Num | None = None


class VerificationSpec(_Strict):
    window: Annotated[float, Field(gt=0, strict=True, allow_inf_nan=False)] | None = None


class ArmProblemFile(_Strict):
    name: str | None = None
    dynamics: ChainDynamicsSpec
    outputs: dict[str, Union[str, dict[str, Num]]]
    initial: EndSpec = EndSpec()
    final: EndSpec
    controls: ControlsSpec
    objective: ObjectiveSpec = ObjectiveSpec()
    path_constraints: list[ArmPathSpec] = []
    time: TimeSpecModel = TimeSpecModel()
    method: MethodSpec = MethodSpec()
    verification: VerificationSpec = VerificationSpec()


def _end(e: EndSpec) -> dict:
    return {"rest": e.rest, "outputs": {k: (v.model_dump() if isinstance(v, BoundsSpec) else v)
                                        for k, v in e.outputs.items()}}


def arm_problem_from_dict(data, *, source: str = "<dict>"):
    """Validate ``data`` and build ``(SlewProblem, Collocation)`` on the model file's arm."""
    from flexdyn.model.files import load_model
    from flexdyn.slew.chain import problem_from_chain
    from flexdyn.slew.solve import Collocation

    data = _unbool_on(data)
    try:
        spec = ArmProblemFile.model_validate(data)
    except ValidationError as err:
        raise _pydantic_to_input_error(err, source) from None
    d = spec.dynamics
    base = Path(source).parent if source and not source.startswith("<") else Path(".")
    model_path = Path(d.model) if Path(d.model).is_absolute() else base / d.model
    if not model_path.is_file():
        raise InputError(f"model file {d.model!r} not found (relative to this file)",
                         source=source, item="dynamics", field="model")
    chain = load_model(model_path)
    try:
        prob = problem_from_chain(
            chain, input=d.input, outputs=dict(spec.outputs), modes=d.modes,
            static_correction=d.static_correction, damping=d.damping,
            initial=_end(spec.initial), final=_end(spec.final),
            controls=spec.controls.model_dump(exclude_none=True),
            objective=spec.objective.model_dump(),
            path_constraints=[p.model_dump() for p in spec.path_constraints],
            time={k: v for k, v in spec.time.model_dump().items() if v is not None},
            name=spec.name or Path(source).stem, window=spec.verification.window)
    except InputError as exc:
        raise exc.with_source(source) from None
    m = spec.method
    return prob, Collocation(intervals=m.intervals, degree=m.degree, refine=m.refine,
                             transcription=m.transcription)
