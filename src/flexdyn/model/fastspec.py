"""A pydantic-free reading of the common model files (a fast path of the schema).

Building the pydantic schema of :mod:`flexdyn.model.schema` costs about 0.1 s at every
start of the command line -- as much as a small analysis. :func:`fast_specs` accepts a
*subset* of what the schema accepts (straight chains of beams, Timoshenko beams, masses,
rigid bodies, ground springs, hinges, pins, supports and angles, without an
``analyses:`` section), applies the same rules (strict numbers, no unknown fields, the
same defaults) and returns the same values as plain namespaces. Anything else, and every
file with an error, returns ``None``: the caller then validates with pydantic, which
gives the one-line error messages. A test checks that the two agree on every example.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

__all__ = ["fast_specs"]

_BOUNDARY = ("clamped", "free", "pinned", "sliding")
_STATES = ("planar_bending", "planar_frame", "spatial")
_AXES = ("x", "y", "z")


class _Reject(Exception):
    """Not for the fast path (the schema decides)."""


def _num(v, kind):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise _Reject
    v = float(v)
    if not math.isfinite(v) or (kind == "pos" and not v > 0) or (kind == "nonneg" and v < 0):
        raise _Reject
    return v


# field: (kind, default); kind "pos", "nonneg", "real", "bool", "axis", "axis?" (None ok),
# "pos?" / "nonneg?" (None ok), "section", "material"
_BEAM = {"length": ("pos", ...), "EI": ("pos?", None), "mass_per_length": ("pos?", None),
         "EA": ("pos?", None), "GJ": ("pos?", None), "EI_z": ("pos?", None),
         "polar_inertia_per_length": ("pos?", None), "axially_rigid": ("bool", False),
         "torsionally_rigid": ("bool", False), "section": ("section", None),
         "material": ("material", None), "kelvin_voigt": ("nonneg", 0.0),
         "damping_per_length": ("nonneg", 0.0)}
_TIMO = dict(_BEAM, kGA=("pos?", None), rotary_inertia_per_length=("nonneg?", None),
             rotary_inertia_per_length_z=("nonneg?", None), shear_coefficient=("pos?", None))
_FIELDS = {
    "beam": _BEAM,
    "timoshenko_beam": _TIMO,
    "mass": {"mass": ("nonneg", ...), "inertia": ("nonneg", 0.0),
             "inertia_axes": ("absent", None)},
    "rigid_body": {"mass": ("nonneg", ...), "inertia_cg": ("nonneg", 0.0),
                   "length": ("nonneg", 0.0), "cg": ("real", 0.0)},
    "ground_spring": {"k": ("nonneg", 0.0), "k_rot": ("nonneg", 0.0), "c": ("nonneg", 0.0),
                      "c_rot": ("nonneg", 0.0), "k_axial": ("nonneg", 0.0)},
    "hinge": {"k_rot": ("pos", ...), "axis": ("axis?", None)},
    "pin": {"axis": ("axis?", None)},
    "support": {},
    "angle": {"angle_deg": ("real", ...), "axis": ("axis", "y")},
}
_SECTIONS = {"circle": ("radius",), "rectangle": ("width", "height"),
             "tube": ("outer_radius", "wall")}


def _value(kind, v):
    if kind == "absent":            # only its default here (anything given: the schema)
        raise _Reject
    if kind.endswith("?"):
        if v is None:
            return None
        kind = kind[:-1]
    if kind in ("pos", "nonneg", "real"):
        return _num(v, kind)
    if kind == "bool":
        if not isinstance(v, bool):
            raise _Reject
        return v
    if kind == "axis":
        if v not in _AXES or not isinstance(v, str):
            raise _Reject
        return v
    if not isinstance(v, dict):
        raise _Reject
    if kind == "section":
        names = _SECTIONS.get(v.get("shape")) if isinstance(v.get("shape"), str) else None
        if names is None or set(v) != {"shape", *names}:
            raise _Reject
        return SimpleNamespace(shape=v["shape"], **{k: _num(v[k], "pos") for k in names})
    if set(v) != {"E", "G", "density"}:            # material
        raise _Reject
    return SimpleNamespace(**{k: _num(v[k], "pos") for k in ("E", "G", "density")})


def _element(d):
    if not isinstance(d, dict) or not isinstance(d.get("type"), str):
        raise _Reject
    fields = _FIELDS.get(d["type"])
    if fields is None or not set(d) - {"type"} <= set(fields):
        raise _Reject
    out = {"type": d["type"]}
    for name, (kind, default) in fields.items():
        if name in d:
            out[name] = _value(kind, d[name])
        elif default is ...:
            raise _Reject
        else:
            out[name] = default
    if d["type"] in ("beam", "timoshenko_beam"):
        # the schema's rule: the direct constants, or section and material, not both
        direct = ("EI", "mass_per_length") + (("kGA",) if d["type"] != "beam" else ())
        given = [out[f] is not None for f in direct]
        geo = [out["section"] is not None, out["material"] is not None]
        if not ((all(given) and not any(geo)) or (all(geo) and not any(given))):
            raise _Reject
    return SimpleNamespace(**out)


# analyses: job -> {field: (kind, default)}; kinds "str", "str?", "bool", "pos?",
# ("int", lo, hi) and ("int?", lo, hi) (lo < x <= hi; lo = 1 means x >= 1... see _job)
_JOBS = {
    "frequencies": {"count": (("int?", 0, 100000), None), "omega_max": ("pos?", None)},
    "frf": {"input": ("str", "right:V"), "output": ("str", "right:w"), "omega": ("str?", None),
            "log": ("bool", True)},
    "modes": {"count": (("int", 0, 1000), 3), "points": (("int", 1, 10000), 41)},
    "eigenvalues": {"region": ("str", ...)},
    "impulse": {"input": ("str", "right:V"), "output": ("str", "right:w"),
                "t_max": ("pos", ...), "step": ("bool", False)},
    "sweep": {"param": ("str", ...), "region": ("str?", None),
              "count": (("int?", 0, 1000), None), "label": ("str?", None)},
}
_LISTS = ("frf", "impulse", "sweep")       # a job or a list of jobs


def _job(name, d):
    if not isinstance(d, dict) or not set(d) <= set(_JOBS[name]):
        raise _Reject
    out = {}
    for f, (kind, default) in _JOBS[name].items():
        if f not in d:
            if default is ...:
                raise _Reject
            v = default
        else:
            v = d[f]
            k = kind[0] if isinstance(kind, tuple) else kind
            if v is None and k.endswith("?"):
                pass
            elif k.startswith("int"):
                if isinstance(v, bool) or not isinstance(v, int) or not kind[1] < v <= kind[2]:
                    raise _Reject
            elif k.startswith("str"):
                if not isinstance(v, str):
                    raise _Reject
            else:
                v = _value(k, v)
        if v is not None:
            out[f] = v                          # model_dump(exclude_none=True)
    if name == "sweep" and ("region" in out) == ("count" in out):
        raise _Reject
    return out


def _analyses(a):
    if not isinstance(a, dict) or not set(a) <= set(_JOBS):
        raise _Reject
    out = {}
    for name, v in a.items():
        if v is None:
            continue
        if name in _LISTS and isinstance(v, list):
            out[name] = [_job(name, j) for j in v]
        else:
            out[name] = _job(name, v)
    return out


def fast_specs(data):
    """``(name, state, left, right, element specs, analyses)`` of a valid common model
    file (``analyses`` as the schema's ``model_dump(exclude_none=True)``, or ``None``), or
    ``None`` (validate with the schema)."""
    if not isinstance(data, dict) or not set(data) <= {"name", "description", "state",
                                                       "boundary", "elements", "analyses"}:
        return None
    try:
        name = data.get("name", "model")
        desc = data.get("description")
        state = data.get("state")
        b = data.get("boundary")
        els = data.get("elements")
        if not isinstance(name, str) or not (desc is None or isinstance(desc, str)):
            raise _Reject
        if state is not None and (not isinstance(state, str) or state not in _STATES):
            raise _Reject
        if not isinstance(b, dict) or set(b) != {"left", "right"} or \
                not all(isinstance(b[k], str) and b[k] in _BOUNDARY for k in b):
            raise _Reject
        if not isinstance(els, list) or not els:
            raise _Reject
        specs = [_element(e) for e in els]
        analyses = _analyses(data["analyses"]) if data.get("analyses") is not None else None
    except _Reject:
        return None
    return name, state, b["left"], b["right"], specs, analyses
