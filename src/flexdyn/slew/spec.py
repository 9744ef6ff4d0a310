"""Slew problems from YAML: pydantic (v2) validation -> :class:`SlewProblem`.

Accepted form (issue 6; every number checked finite, nothing evaluated)::

    dynamics: {type: mck, M: [[1,0],[0,1]], C: [[0,0],[0,0]], K: [[1,-1],[-1,1]], B: [[1],[0]]}
    initial: {x: [0, 0], v: [0, 0]}
    final:   {x: [1, 1], v: [0, 0]}
    controls: {lower: [-1], upper: [1]}
    objective: {time: 1.0, effort: 0.0}
    path_constraints:
      - {on: x, row: [1, -1], lower: -0.3, upper: 0.3}

``dynamics.type``: ``chain`` (a flexdyn model file; :mod:`flexdyn.slew.arm_spec`),
``mck`` (``coordinates: physical | modal``), ``rigid_flex`` (the
slew model of thesis eq. 3.9, ``coordinates: physical | modal``), ``linear`` (``A``,
``B``) or ``builtin`` (``model``: ``dgm_elastic``, ``dgm_linearized``,
``dgm_fictitious``, ``dgm_rigid``); optional ``state_units``/``control_units`` (lists of
strings, for figure labels; M-C-K models default to m, m/s and N, the DGM to rad, rad/s
and N m). Endpoint entries are a list (``null`` entries
free) or ``{lower: [...], upper: [...]}``; ``controls`` may add ``rate_lower``/
``rate_upper`` (bounds on du/dt) and ``initial``/``final`` control values (need rate
bounds); ``terminal_zero_flex: true`` adds the
model's zero-flex conditions. ``time: {guess, lower, upper}`` and ``method:
{intervals, degree, refine}`` are optional. A validation error becomes ONE line
naming the file, the item and the field (:class:`~flexdyn.errors.InputError`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import Field, ValidationError

from flexdyn.errors import InputError
from flexdyn.io.schema import Matrix, Real, StrictModel
from flexdyn.io.yamlio import load_yaml

__all__ = ["ProblemFile", "problem_from_dict", "load_problem"]

Num = Real
OptNum = Union[Num, None]
Vector = list[OptNum]
_Strict = StrictModel


class DynamicsSpec(_Strict):
    type: Literal["mck", "rigid_flex", "linear", "builtin"]
    coordinates: Literal["physical", "modal"] = "physical"
    M: Matrix | None = None
    C: Matrix | None = None
    K: Matrix | None = None
    B: Matrix | None = None
    A: Matrix | None = None
    model: Literal["dgm_elastic", "dgm_linearized", "dgm_fictitious", "dgm_rigid"] | None = None
    state_units: list[str] | None = None
    control_units: list[str] | None = None


class BoundSpec(_Strict):
    lower: Vector | OptNum = None
    upper: Vector | OptNum = None


class ControlsSpec(_Strict):
    lower: list[Num]
    upper: list[Num]
    rate_lower: list[Num] | None = None
    rate_upper: list[Num] | None = None
    initial: Vector | None = None
    final: Vector | None = None


class ObjectiveSpec(_Strict):
    time: Num = 1.0
    effort: Num = 0.0


class PathSpec(_Strict):
    on: str
    row: list[Num] | None = None
    entries: list[int] | None = None
    lower: Vector | OptNum = None
    upper: Vector | OptNum = None
    name: str | None = None


class TimeSpecModel(_Strict):
    guess: Num | None = None
    lower: Num = 0.0
    upper: Num | None = None


class MethodSpec(_Strict):
    intervals: Annotated[int, Field(ge=4, le=2000)] = 60
    degree: Annotated[int, Field(ge=1, le=9)] = 3
    refine: bool = True
    transcription: Literal["auto", "shooting", "collocation"] = "auto"


class ProblemFile(_Strict):
    name: str = "slew"
    dynamics: DynamicsSpec
    initial: dict[str, Union[Vector, BoundSpec]]
    final: dict[str, Union[Vector, BoundSpec]]
    terminal_zero_flex: bool = False
    controls: ControlsSpec
    objective: ObjectiveSpec = ObjectiveSpec()
    path_constraints: list[PathSpec] = []
    time: TimeSpecModel = TimeSpecModel()
    method: MethodSpec = MethodSpec()


def _pydantic_to_input_error(err: ValidationError, source: str) -> InputError:
    e = err.errors()[0]
    loc = [x for x in e.get("loc", ()) if not (isinstance(x, str) and x in
                                              ("list[nullable[float]]", "BoundSpec", "float",
                                               "list[float]", "nullable[float]", "none"))]
    parts = []
    for x in loc:
        if isinstance(x, int) and parts:
            parts[-1] += f"[{x}]"
        else:
            parts.append(str(x))
    item = parts[0] if parts else "document"
    fld = ".".join(parts[1:]) if len(parts) > 1 else None
    msg = e.get("msg", "invalid value")
    if "inp" not in msg and "input" in e and not isinstance(e["input"], (dict, list)):
        msg = f"{msg} (got {e['input']!r})"
    return InputError(msg, source=source, item=item, field=fld)


def _unbool_on(data: dict) -> dict:
    """YAML 1.1 reads the key ``on`` as ``True``: give path constraints their ``on`` back."""
    pcs = data.get("path_constraints")
    if isinstance(pcs, list):
        fixed = []
        for pc in pcs:
            if isinstance(pc, dict) and True in pc and "on" not in pc:
                pc = {("on" if k is True else k): v for k, v in pc.items()}
            fixed.append(pc)
        data = dict(data, path_constraints=fixed)
    return data


def _dynamics(spec: DynamicsSpec):
    """The dynamics of ``spec``, with its ``state_units``/``control_units`` if given."""
    from dataclasses import replace

    dyn = _model(spec)
    for fld, size in (("state_units", dyn.n_states), ("control_units", dyn.n_controls)):
        units = getattr(spec, fld)
        if units is not None:
            if len(units) != size:
                raise InputError(f"expected {size} units, got {len(units)}", item="dynamics",
                                 field=fld)
            dyn = replace(dyn, **{fld: tuple(units)})
    return dyn


def _model(spec: DynamicsSpec):
    from flexdyn.slew import dynamics as D
    from flexdyn.slew import gimbal as Gm

    def need(*names):
        for nm in names:
            if getattr(spec, nm) is None:
                raise InputError(f"required for type '{spec.type}'", item="dynamics", field=nm)
        return [getattr(spec, nm) for nm in names]

    if spec.type == "mck":
        M, C, K, B = need("M", "C", "K", "B")
        fn = D.modal_dynamics if spec.coordinates == "modal" else D.mck_dynamics
        return fn(M=M, C=C, K=K, B=B)
    if spec.type == "rigid_flex":
        M, C, K, B = need("M", "C", "K", "B")
        fn = D.modal_rigid_flex_dynamics if spec.coordinates == "modal" else D.rigid_flex_dynamics
        return fn(M=M, C=C, K=K, B=B)
    if spec.type == "linear":
        A, B = need("A", "B")
        return D.LinearDynamics(A=A, B=B)
    (model,) = need("model")
    return {"dgm_elastic": Gm.dgm_elastic, "dgm_linearized": Gm.dgm_linearized,
            "dgm_fictitious": Gm.dgm_modal_fictitious_eliminated,
            "dgm_rigid": Gm.dgm_rigid}[model]()


def _endpoint(dyn, which: str, entries: dict) -> list:
    from flexdyn.slew.problem import group_constraint

    out = []
    for group, value in entries.items():
        try:
            G = dyn.group(group)
        except InputError as exc:
            raise InputError(exc.message, item=which, field=group) from None
        k = G.shape[0]
        if isinstance(value, BoundSpec):
            lo, hi = value.lower, value.upper
        else:
            lo = hi = value
        for side, v in (("lower", lo), ("upper", hi)):
            if isinstance(v, list) and len(v) != k:
                raise InputError(f"expected {k} values for '{group}', got {len(v)}",
                                 item=which, field=f"{group}.{side}" if lo is not hi else group)
        out.append(group_constraint(dyn, on=group, lower=lo, upper=hi,
                                    name=f"{which} {group}"))
    return out


def problem_from_dict(data, *, source: str = "<dict>"):
    """Validate ``data`` (parsed YAML) and build ``(SlewProblem, Collocation)``."""
    from flexdyn.slew.problem import (Objective, SlewProblem, TimeSpec, group_constraint)
    from flexdyn.slew.solve import Collocation

    if not isinstance(data, dict):
        raise InputError("expected a mapping at the top level", source=source, item="document")
    if isinstance(data.get("dynamics"), dict) and data["dynamics"].get("type") == "chain":
        from flexdyn.slew.arm_spec import arm_problem_from_dict   # a model-file arm

        return arm_problem_from_dict(data, source=source)
    data = _unbool_on(data)
    try:
        spec = ProblemFile.model_validate(data)
    except ValidationError as err:
        raise _pydantic_to_input_error(err, source) from None
    try:
        dyn = _dynamics(spec.dynamics)
        initial = _endpoint(dyn, "initial", spec.initial)
        final = _endpoint(dyn, "final", spec.final)
        if spec.terminal_zero_flex:
            if not dyn.flex_groups:
                raise InputError("this model has no flexible coordinates", item="document",
                                 field="terminal_zero_flex")
            final += [group_constraint(dyn, on=g, lower=0, upper=0, name=f"zero terminal flex {g}")
                      for g in dyn.flex_groups]
        m = dyn.n_controls
        for side in ("lower", "upper", "rate_lower", "rate_upper", "initial", "final"):
            if getattr(spec.controls, side) is None:
                continue
            if len(getattr(spec.controls, side)) != m:
                raise InputError(f"expected {m} values (one per control), got "
                                 f"{len(getattr(spec.controls, side))}", item="controls",
                                 field=side)
        path = []
        for i, pc in enumerate(spec.path_constraints):
            try:
                dyn.group(pc.on)
                path.append(group_constraint(dyn, on=pc.on, row=pc.row, entries=pc.entries,
                                             lower=pc.lower, upper=pc.upper,
                                             name=pc.name or f"path_constraints[{i}]"))
            except (InputError, IndexError) as exc:
                msg = exc.message if isinstance(exc, InputError) else "entry out of range"
                fld = exc.field if isinstance(exc, InputError) and exc.field else "on"
                raise InputError(msg, item=f"path_constraints[{i}]", field=fld) from None
        t = spec.time
        prob = SlewProblem(dynamics=dyn, initial=tuple(initial), final=tuple(final),
                           control_lower=spec.controls.lower, control_upper=spec.controls.upper,
                           path=tuple(path),
                           control_rate_lower=spec.controls.rate_lower,
                           control_rate_upper=spec.controls.rate_upper,
                           initial_control=spec.controls.initial,
                           final_control=spec.controls.final,
                           objective=Objective(time=spec.objective.time,
                                               effort=spec.objective.effort),
                           time=TimeSpec(guess=t.guess, lower=t.lower,
                                         upper=np.inf if t.upper is None else t.upper),
                           name=spec.name)
    except InputError as exc:
        raise exc.with_source(source) from None
    mth = spec.method
    if mth.transcription == "shooting" and (prob.dynamics.linear is None or prob.nonlinear_path):
        raise InputError("exact shooting needs linear dynamics", source=source, item="method",
                         field="transcription")
    return prob, Collocation(intervals=mth.intervals, degree=mth.degree, refine=mth.refine,
                             transcription=mth.transcription)


def load_problem(path: str | Path):
    """Read a problem YAML file -> ``(SlewProblem, Collocation)``; errors name the file."""
    return problem_from_dict(load_yaml(path), source=str(path))
