"""Structure files (nodes, members, supports) -> validated :class:`Structure`.

A structure file has ``nodes:`` and ``members:`` instead of a chain's ``boundary:`` and
``elements:`` (see :mod:`flexdyn.model.structure` for the geometry)::

    name: tri_spacecraft
    state: planar_frame
    nodes:
      hub: {mass: 3.0, inertia: 1.5}
      a: {}
    members:
      - {from: hub, to: a, direction_deg: 0, elements: [{type: beam, length: 1.0, EI: 1.0,
         EA: 100.0, mass_per_length: 1.0}]}
    supports: {}

Errors are one line naming the file, the item (``members[1].elements[0] (beam)``,
``nodes.hub``, ``supports``) and the field.
"""

from __future__ import annotations

import difflib
from typing import Annotated, Literal

from pydantic import Field, ValidationError

from flexdyn.errors import ModelError
from flexdyn.io.schema import NonNeg, Real, StrictModel
from flexdyn.model.schema import AnalysesSpec, ElementSpec, _message
from flexdyn.model.structure import SUPPORT_KINDS, Member, Node, Structure

__all__ = ["StructureFile", "structure_from_dict"]


class NodeSpec(StrictModel):
    mass: NonNeg = 0.0
    inertia: NonNeg | Annotated[list[NonNeg], Field(min_length=3, max_length=3)] = 0.0
    inertia_axes: Annotated[list[Annotated[list[Real], Field(min_length=3, max_length=3)]],
                            Field(min_length=3, max_length=3)] | None = None
    springs: dict[str, NonNeg] = {}
    dampers: dict[str, NonNeg] = {}


class MemberSpec(StrictModel):
    from_: str = Field(alias="from")
    to: str
    direction_deg: Real = 0.0
    direction: Annotated[list[Real], Field(min_length=3, max_length=3)] | None = None
    roll_deg: Real = 0.0
    elements: Annotated[list[ElementSpec], Field(min_length=1)]


class StructureFile(StrictModel):
    name: str = "structure"
    description: str | None = None
    state: Literal["planar_bending", "planar_frame", "spatial"] = "planar_frame"
    nodes: dict[str, NodeSpec | None]
    members: Annotated[list[MemberSpec], Field(min_length=1)]
    supports: dict[str, Literal[SUPPORT_KINDS]] | None = None
    analyses: AnalysesSpec | None = None


def _where(loc, data):
    loc = list(loc)
    if len(loc) >= 2 and loc[0] == "members" and isinstance(loc[1], int):
        i, rest = loc[1], loc[2:]
        if rest and rest[0] == "elements" and len(rest) >= 2 and isinstance(rest[1], int):
            j, rest = rest[1], rest[2:]
            try:
                etype = data["members"][i]["elements"][j].get("type")
            except (KeyError, IndexError, TypeError, AttributeError):
                etype = None
            if rest and rest[0] == etype:
                rest = rest[1:]
            rest = [p for p in rest if p not in ("circle", "rectangle", "tube")]
            item = f"members[{i}].elements[{j}]" + (f" ({etype})" if isinstance(etype, str)
                                                     else "")
            return item, ".".join(str(p) for p in rest) or None
        fld = ".".join(str(p) for p in rest) or None
        return f"members[{i}]", "from" if fld == "from_" else fld
    if len(loc) >= 2 and loc[0] == "nodes":
        return f"nodes.{loc[1]}", ".".join(str(p) for p in loc[2:] if p not in
                                            ("list[...]", "float")) or None
    if loc and loc[0] == "supports":
        return "supports", ".".join(str(p) for p in loc[1:]) or None
    if loc and loc[0] == "analyses":
        return "analyses", ".".join(str(p) for p in loc[1:]) or None
    return None, ".".join(str(p) for p in loc) or None


def structure_from_dict(data, *, source: str | None = None) -> Structure:
    """Validate a parsed structure file (a dict) and build the :class:`Structure`."""
    from flexdyn.model.files import element_from_spec

    try:
        spec = StructureFile.model_validate(data)
    except ValidationError as exc:
        errors = exc.errors()
        extra = [e for e in errors if e["type"] == "extra_forbidden"]
        err = extra[0] if extra else errors[0]
        item, fld = _where(err["loc"], data)
        msg = _message(err, fld)
        if err["type"] == "extra_forbidden" and fld and "." not in fld and (
                item is None or item.startswith("nodes.") or
                (item.startswith("members[") and ".elements[" not in item)):
            spec = StructureFile if item is None else (
                NodeSpec if item.startswith("nodes.") else MemberSpec)
            allowed = sorted(f.alias or n for n, f in spec.model_fields.items())
            close = difflib.get_close_matches(fld, allowed, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            msg = f"unknown field{hint} (allowed: {', '.join(allowed)})"
        raise ModelError(msg, source=source, item=item, field=fld) from None
    nodes = []
    for name, ns in spec.nodes.items():
        ns = ns or NodeSpec()
        inertia = tuple(ns.inertia) if isinstance(ns.inertia, list) else ns.inertia
        axes = tuple(tuple(r) for r in ns.inertia_axes) if ns.inertia_axes else None
        nodes.append(Node(name=str(name), mass=ns.mass, inertia=inertia, inertia_axes=axes,
                          springs=dict(ns.springs), dampers=dict(ns.dampers)))
    members = []
    for i, ms in enumerate(spec.members):
        els = []
        for j, es in enumerate(ms.elements):
            try:
                els.append(element_from_spec(es))
            except ModelError as exc:
                raise ModelError(exc.message, source=source,
                                 item=f"members[{i}].elements[{j}] ({es.type})",
                                 field=exc.field) from None
            if getattr(els[-1], "design", None):
                raise ModelError("rigid_pd gains need a chain model (give kp and kd)",
                                 source=source, item=f"members[{i}].elements[{j}] (joint)",
                                 field="controller")
        if spec.state == "spatial" and ms.direction is None and ms.direction_deg != 0.0:
            raise ModelError("a spatial member takes 'direction' (a vector) and 'roll_deg'",
                             source=source, item=f"members[{i}]", field="direction_deg")
        members.append(Member(start=ms.from_, end=ms.to, elements=tuple(els),
                              direction_deg=ms.direction_deg,
                              direction=tuple(ms.direction) if ms.direction else None,
                              roll_deg=ms.roll_deg))
    analyses = spec.analyses.model_dump(exclude_none=True) if spec.analyses else None
    return Structure(nodes=nodes, members=members, supports=dict(spec.supports or {}),
                     state=spec.state, name=spec.name, source=source, analyses=analyses)
