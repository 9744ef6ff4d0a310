"""Study files: YAML (or a dict) -> validated :class:`~flexdyn.optimize.study.Study`.

Form (every number checked finite, nothing evaluated; paths use the ``sweep`` syntax)::

    model: tube.yaml                 # a model file, relative to this file
    anchors: shared                  # or separate (expand YAML anchors first)
    variables:
      - {path: "elements[0].section.outer_radius", lower: 0.005, upper: 0.1, start: 0.05}
    links:                           # path = offset + factor * of (of may be a list)
      - {path: "elements[0].section.wall", of: "elements[0].section.outer_radius", factor: 0.1}
    objective: {minimize: mass}      # or {maximize: QUANTITY}
    constraints:
      - {frequency: 1, min: 200.0}                         # rad/s; variant: free | locked
      - {eigenvalues: {region: "-400:10:-1:3000"}, min_damping_ratio: 0.5,
         max_real_part: -20.0, min_natural_frequency: 62.8}
      - {static_deflection: {load: "right:V", force: 98.1, output: "right:w"}, max: 1.0e-3}
      - {frf_peak: {input: "right:V", output: "right:w", band: "1:600:400"}, max: 1.0e-4}
      - {slew: {angle: 0.5, torque: 300.0, modes: 1}, max: 0.4}  # input, output: joint
      - {quantity: mass, max: 12.0}
    solver: {method: slsqp, max_iterations: 100, tolerance: 1.0e-10}

QUANTITY: ``mass``, ``member_mass``, ``tip_inertia``, ``{frequency: k, variant: ...}``,
``{field: PATH}``, ``{ratio: [PATH, PATH]}``,
``{settling_time: {region: R}}``, ``{static_deflection: ...}``, ``{frf_peak: ...}``,
``{slew: ...}`` or ``{sum: [{weight: w, of: QUANTITY}, ...]}``. A validation error is
one line naming the file, the item and the field (exit status 2 on the command line).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from flexdyn.errors import InputError

__all__ = ["study_from_dict", "load_study", "parse_region"]

Num = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Pos = Annotated[float, Field(strict=True, allow_inf_nan=False, gt=0)]
Variant = Literal["as_is", "free", "locked"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class VariableSpec(_Strict):
    path: str
    lower: Num
    upper: Num
    start: Num | None = None


class LinkSpec(_Strict):
    path: str
    of: Union[str, list[str]]
    factor: Union[Num, list[Num]] = 1.0
    offset: Num = 0.0


class RegionSpec(_Strict):
    region: Union[str, list[Num]]


class StaticSpec(_Strict):
    load: str
    output: str
    force: Num = 1.0
    variant: Variant | None = None


class FRFSpec(_Strict):
    input: str
    output: str
    band: str
    log: bool = True


class SlewSpec(_Strict):
    angle: Pos
    torque: Pos
    modes: Annotated[int, Field(strict=True, ge=1, le=20)] = 1
    input: str = "joint"
    output: str = "joint"
    variant: Variant | None = None


class SolverSpec(_Strict):
    method: Literal["slsqp", "trust-constr", "ipopt"] = "slsqp"
    max_iterations: Annotated[int, Field(strict=True, ge=1, le=10000)] = 100
    tolerance: Pos = 1e-10
    cluster_tolerance: Pos = 1e-4
    feasibility_tolerance: Pos = 1e-8


class ReportSpec(_Strict):
    step: dict | None = None
    region: Union[str, list[Num], None] = None


class CompareSpec(_Strict):
    sweep: str
    label: str = "baseline sweep"
    chosen: Num | None = None
    tune: list[str] = []


class StudyFile(_Strict):
    name: str | None = None
    model: Union[str, dict]
    anchors: Literal["shared", "separate"] = "shared"
    variables: list[VariableSpec]
    links: list[LinkSpec] = []
    objective: dict
    constraints: list[dict] = []
    solver: SolverSpec = SolverSpec()
    report: ReportSpec = ReportSpec()
    compare: CompareSpec | None = None


def _err(exc: ValidationError, item_prefix=None) -> InputError:
    e = exc.errors()[0]
    loc = [x for x in e.get("loc", ()) if not (isinstance(x, str) and (
        x in ("str", "float", "list[float]", "list[str]", "dict[any,any]", "none", "int",
              "bool") or x.startswith(("function-", "literal["))))]
    parts = []
    for x in loc:
        if isinstance(x, int) and parts:
            parts[-1] += f"[{x}]"
        else:
            parts.append(str(x))
    if item_prefix:
        item, fld = item_prefix, ".".join(parts) or None
    else:
        item = parts[0] if parts else "study"
        fld = ".".join(parts[1:]) or None
    msg = e.get("msg", "invalid value")
    if e["type"] == "extra_forbidden":
        msg = "unknown field"
    elif "input" in e and not isinstance(e["input"], (dict, list)) and e["type"] != "missing":
        msg = f"{msg} (got {e['input']!r})"
    return InputError(msg, item=item, field=fld)


def parse_region(value, *, item, field="region"):
    """``"RE_MIN:RE_MAX:IM_MIN:IM_MAX"`` or a list of four numbers -> tuple."""
    if isinstance(value, str):
        parts = value.split(":")
        try:
            vals = tuple(float(p) for p in parts)
        except ValueError:
            vals = ()
    else:
        vals = tuple(value)
    import math

    if len(vals) != 4 or not all(math.isfinite(v) for v in vals):
        raise InputError(f"expected RE_MIN:RE_MAX:IM_MIN:IM_MAX, got {value!r}", item=item,
                         field=field)
    if not (vals[0] < vals[1] and vals[2] < vals[3]):
        raise InputError(f"the region {value!r} has no area (need RE_MIN < RE_MAX and "
                         "IM_MIN < IM_MAX)", item=item, field=field)
    return vals


def _band(text, item):
    from flexdyn.analysis.frf import omega_grid

    try:
        grid = omega_grid(text, log=False, what=item)
    except InputError as exc:
        raise InputError(exc.message, item=item, field="band") from None
    return (float(grid[0]), float(grid[-1])), int(grid.size)


_QKEYS = ("frequency", "settling_time", "static_deflection", "frf_peak", "slew", "sum",
          "field", "ratio")


def _validate(model, data, item):
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise _err(exc, item) from None


def quantity_from(spec, item):
    """A quantity from its study form (``mass``, ``{frequency: 1}``, ...)."""
    from flexdyn.optimize import quantities as Q

    if spec == "mass":
        return Q.Mass()
    if spec == "tip_inertia":
        return Q.TipInertia()
    if spec == "member_mass":
        return Q.MemberMass()
    if isinstance(spec, str):
        raise InputError(f"unknown quantity {spec!r} (expected mass, tip_inertia or a mapping "
                         f"with one of {', '.join(_QKEYS)})", item=item)
    if not isinstance(spec, dict):
        raise InputError(f"expected a quantity, got {spec!r}", item=item)
    keys = [k for k in spec if k in _QKEYS]
    if len(keys) != 1:
        raise InputError(f"expected exactly one of {', '.join(_QKEYS)} (got "
                         f"{', '.join(map(str, spec)) or 'nothing'})", item=item)
    key = keys[0]
    rest = {k: v for k, v in spec.items() if k != key}
    if key == "frequency":
        k = spec["frequency"]
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise InputError(f"must be a mode number >= 1 (got {k!r})", item=item,
                             field="frequency")
        extra = set(rest) - {"variant", "gradient"}
        if extra:
            raise InputError("unknown field", item=item, field=sorted(extra)[0])
        v = rest.get("variant")
        if v not in (None, "as_is", "free", "locked"):
            raise InputError(f"must be as_is, free or locked (got {v!r})", item=item,
                             field="variant")
        gm = rest.get("gradient", "auto")
        if gm not in ("auto", "energy", "contour"):
            raise InputError(f"must be auto, energy or contour (got {gm!r})", item=item,
                             field="gradient")
        return Q.Frequency(k=k, variant=None if v == "as_is" else v, gradient_method=gm)
    if rest:
        raise InputError("unknown field", item=item, field=sorted(rest)[0])
    body = spec[key]
    if key == "field":
        if not isinstance(body, str):
            raise InputError(f"expected a path (got {body!r})", item=item, field="field")
        return Q.Field(path=body)
    if key == "ratio":
        if not (isinstance(body, list) and len(body) == 2 and all(isinstance(p, str)
                                                                  for p in body)):
            raise InputError(f"expected [NUMERATOR_PATH, DENOMINATOR_PATH] (got {body!r})",
                             item=item, field="ratio")
        return Q.Ratio(numerator=body[0], denominator=body[1])
    if key == "settling_time":
        r = _validate(RegionSpec, body, item)
        return Q.SettlingTime(region=parse_region(r.region, item=item,
                                                  field="settling_time.region"))
    if key == "static_deflection":
        s = _validate(StaticSpec, body, item)
        return Q.StaticDeflection(load=s.load, output=s.output, force=s.force,
                                  variant=None if s.variant in (None, "as_is") else s.variant)
    if key == "frf_peak":
        s = _validate(FRFSpec, body, item)
        band, n = _band(s.band, item)
        return Q.FRFPeak(input=s.input, output=s.output, band=band, points=n, log=s.log)
    if key == "slew":
        s = _validate(SlewSpec, body, item)
        return Q.SlewTime(angle=s.angle, torque=s.torque, modes=s.modes, input=s.input,
                          output=s.output,
                          variant=None if s.variant in (None, "as_is") else s.variant)
    if not isinstance(body, list) or not body:
        raise InputError("expected a non-empty list of {weight, of}", item=item, field="sum")
    terms = []
    for j, t in enumerate(body):
        if not isinstance(t, dict) or set(t) - {"weight", "of"} or "of" not in t:
            raise InputError("expected {weight: number, of: QUANTITY}", item=item,
                             field=f"sum[{j}]")
        w = t.get("weight", 1.0)
        if isinstance(w, bool) or not isinstance(w, (int, float)) or w != w or abs(w) == float("inf"):
            raise InputError(f"must be a finite number (got {w!r})", item=item,
                             field=f"sum[{j}].weight")
        terms.append((float(w), quantity_from(t["of"], f"{item}: sum[{j}]")))
    return Q.WeightedSum(terms=tuple(terms))


def _bound(v, item, fld):
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or v != v or abs(v) == float("inf"):
        raise InputError(f"must be a finite number (got {v!r})", item=item, field=fld)
    return float(v)


def constraint_from(spec, i):
    """A constraint from its study form."""
    from flexdyn.optimize.constraints import Bound, RegionConstraint

    item = f"constraints[{i}]"
    if not isinstance(spec, dict):
        raise InputError(f"expected a mapping, got {spec!r}", item=item)
    name = spec.get("name")
    if name is not None and not isinstance(name, str):
        raise InputError(f"must be a string (got {name!r})", item=item, field="name")
    if "eigenvalues" in spec:
        allowed = {"eigenvalues", "min_damping_ratio", "max_real_part",
                   "min_natural_frequency", "slots", "name"}
        extra = set(spec) - allowed
        if extra:
            raise InputError(f"unknown field (allowed: {', '.join(sorted(allowed))})",
                             item=item, field=sorted(map(str, extra))[0])
        r = _validate(RegionSpec, spec["eigenvalues"], item)
        bounds = {k: _bound(spec.get(k), item, k) for k in
                  ("min_damping_ratio", "max_real_part", "min_natural_frequency")}
        if all(v is None for v in bounds.values()):
            raise InputError("give at least one of min_damping_ratio, max_real_part, "
                             "min_natural_frequency", item=item, field="eigenvalues")
        slots = spec.get("slots", 3)
        if isinstance(slots, bool) or not isinstance(slots, int) or not 1 <= slots <= 50:
            raise InputError(f"must be an integer from 1 to 50 (got {slots!r})", item=item,
                             field="slots")
        return RegionConstraint(region=parse_region(r.region, item=item,
                                                    field="eigenvalues.region"),
                                slots=slots, name=name, **bounds)
    lo, hi = _bound(spec.get("min"), item, "min"), _bound(spec.get("max"), item, "max")
    if lo is None and hi is None:
        raise InputError("give min or max", item=item, field="min")
    if lo is not None and hi is not None and lo > hi:
        raise InputError(f"min ({lo:g}) exceeds max ({hi:g})", item=item, field="min")
    body = {k: v for k, v in spec.items() if k not in ("min", "max", "name")}
    if "quantity" in body:
        if len(body) != 1:
            raise InputError("unknown field", item=item,
                             field=sorted(k for k in body if k != "quantity")[0])
        q = quantity_from(body["quantity"], item)
    else:
        q = quantity_from(body, item)
    return Bound(quantity=q, min=lo, max=hi, name=name)


def study_from_dict(data, *, source: str = "<study>", base_dir: str | Path | None = None):
    """Validate ``data`` (a parsed study file) and build the :class:`Study`."""
    from flexdyn.io.yamlio import load_yaml
    from flexdyn.optimize.design import Design, Link, Variable
    from flexdyn.optimize.study import Objective, Study

    if not isinstance(data, dict):
        raise InputError("expected a mapping at the top level", source=source, item="study")
    try:
        spec = StudyFile.model_validate(data)
    except ValidationError as exc:
        raise _err(exc).with_source(source) from None
    try:
        if isinstance(spec.model, str):
            path = Path(spec.model)
            if not path.is_absolute():
                path = Path(base_dir or ".") / path
            if not path.exists():
                raise InputError(f"model file {str(path)!r} not found", item="model")
            model, msource = load_yaml(path), str(path)
        else:
            model, msource = spec.model, f"{source}: model"
        variables = []
        for i, v in enumerate(spec.variables):
            try:
                variables.append(Variable(path=v.path, lower=v.lower, upper=v.upper,
                                          start=v.start))
            except InputError as exc:
                raise InputError(exc.message, item=f"variables[{i}]", field=exc.field) from None
        links = []
        for i, lk in enumerate(spec.links):
            try:
                links.append(Link(path=lk.path, of=lk.of, factor=lk.factor, offset=lk.offset))
            except InputError as exc:
                raise InputError(exc.message, item=f"links[{i}]", field=exc.field) from None
        design = Design(model=model, variables=variables, links=links, source=msource,
                        anchors=spec.anchors)
        obj = spec.objective
        if set(obj) - {"minimize", "maximize"} or len(obj) != 1:
            raise InputError("expected {minimize: QUANTITY} or {maximize: QUANTITY}",
                             item="objective")
        sense = next(iter(obj))
        objective = Objective(quantity=quantity_from(obj[sense], f"objective: {sense}"),
                              sense=sense)
        constraints = [constraint_from(c, i) for i, c in enumerate(spec.constraints)]
        report = {}
        if spec.report.region is not None:
            report["region"] = parse_region(spec.report.region, item="report")
        if spec.report.step is not None:
            st = spec.report.step
            if set(st) - {"input", "output", "t_max"} or "t_max" not in st:
                raise InputError("expected {input, output, t_max}", item="report", field="step")
            report["step"] = dict(st)
        if spec.compare is not None:
            from flexdyn.analysis.sweep import parse_param

            try:
                path, values = parse_param(spec.compare.sweep)
            except InputError as exc:
                raise InputError(exc.message, item="compare", field="sweep") from None
            report["compare"] = {"path": path, "values": [float(v) for v in values],
                                 "label": spec.compare.label, "chosen": spec.compare.chosen,
                                 "tune": list(spec.compare.tune)}
    except InputError as exc:
        raise exc.with_source(source) from None
    return Study(design=design, objective=objective, constraints=tuple(constraints),
                 method=spec.solver.method, max_iterations=spec.solver.max_iterations,
                 tolerance=spec.solver.tolerance,
                 cluster_tolerance=spec.solver.cluster_tolerance,
                 feasibility_tolerance=spec.solver.feasibility_tolerance,
                 name=spec.name or Path(source).stem, source=source, report=report)


def load_study(path: str | Path):
    """Read a study file (YAML); the model path is relative to the study's directory."""
    from flexdyn.io.yamlio import load_yaml

    return study_from_dict(load_yaml(path), source=str(path), base_dir=Path(path).parent)
