"""Design variables, linear links and the map from a design vector to models.

A design ``x`` (physical units, one entry per variable) sets numeric fields of a model
file addressed by the path syntax of :mod:`flexdyn.analysis.sweep`
(``elements[1].section.outer_radius``, ``elements[0].controller.kp``); links set more
fields as linear functions of the variables, ``path = offset + sum_j factor_j * of_j``.
Nothing is evaluated: paths are parsed by :func:`flexdyn.analysis.sweep.set_path`.

YAML anchors. A model file may share one mapping between several elements (the Book
arm's ``section: &tube``), and a path then changes every element that shares it, as in
``flexdyn sweep``. ``anchors: separate`` expands the anchors first (each element gets
its own copy), so each path changes one element only. Two variables or links that
address the same shared field are an input error.

Variants. ``free`` and ``locked`` are the undamped structure of a controlled arm:
damping removed (``kelvin_voigt``, ``damping_per_length``, dampers ``c``, ``c_rot``)
and every controlled joint either free (zero torque: a joint to ground is removed, an
elbow joint becomes a pin) or locked (an elbow joint is removed; a base joint at a
pinned or free left end makes the left end clamped).
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from flexdyn.errors import InputError

__all__ = ["Variable", "Link", "Design", "VARIANTS", "variant_data"]

VARIANTS = ("as_is", "free", "locked")


@dataclass(frozen=True, kw_only=True)
class Variable:
    """A design variable: the model field at ``path``, within ``[lower, upper]``.

    ``start`` defaults to the value in the model file.
    """

    path: str
    lower: float
    upper: float
    start: float | None = None

    def __post_init__(self):
        for name in ("lower", "upper") + (("start",) if self.start is not None else ()):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
                raise InputError(f"must be a finite number (got {v!r})", item=self.path,
                                 field=name)
        if not self.lower < self.upper:
            raise InputError(f"lower ({self.lower:g}) must be below upper ({self.upper:g})",
                             item=self.path, field="lower")
        if self.start is not None and not self.lower <= self.start <= self.upper:
            raise InputError(f"start {self.start:g} is outside [{self.lower:g}, "
                             f"{self.upper:g}]", item=self.path, field="start")


@dataclass(frozen=True, kw_only=True)
class Link:
    """A linear tie ``path = offset + sum_j factor_j * value(of_j)``.

    ``of`` names variables or earlier links (one path or a list, with as many factors).
    """

    path: str
    of: tuple
    factor: tuple = (1.0,)
    offset: float = 0.0

    def __post_init__(self):
        of = (self.of,) if isinstance(self.of, str) else tuple(self.of)
        fac = self.factor
        fac = (fac,) if isinstance(fac, (int, float)) and not isinstance(fac, bool) \
            else tuple(fac)
        if len(fac) != len(of) or not of:
            raise InputError(f"needs one factor per path in 'of' (got {len(fac)} factor(s) "
                             f"for {len(of)} path(s))", item=self.path, field="factor")
        for v in fac + (self.offset,):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
                raise InputError(f"must be a finite number (got {v!r})", item=self.path,
                                 field="factor")
        object.__setattr__(self, "of", of)
        object.__setattr__(self, "factor", tuple(float(f) for f in fac))


def _walk(data, path, what):
    """(parent container, key) addressed by ``path``; errors as :func:`set_path`."""
    from flexdyn.analysis.sweep import _tokens

    try:
        toks = _tokens(path)
    except InputError:
        raise InputError(f"malformed path {path!r}", item=what, field="path") from None
    node, walked = data, ""
    for i, t in enumerate(toks):
        last = i == len(toks) - 1
        if isinstance(t, int):
            if not isinstance(node, list) or t >= len(node):
                raise InputError(f"the path {path!r} does not exist: {walked or 'model'} has "
                                 f"no item [{t}]", item=what, field="path")
            walked += f"[{t}]"
        else:
            if not isinstance(node, dict) or t not in node:
                raise InputError(f"the path {path!r} does not exist: {walked or 'model'} has "
                                 f"no field '{t}'", item=what, field="path")
            walked += ("." if walked else "") + t
        if last:
            v = node[t]
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise InputError(f"the path {path!r} names {type(v).__name__} "
                                 f"{json.dumps(v) if not isinstance(v, (dict, list)) else ''}"
                                 f", not a number".replace("  ", " "), item=what, field="path")
            return node, t
        node = node[t]
    raise AssertionError  # pragma: no cover


def _expand_anchors(data):
    """A copy with every shared (anchored) mapping or list duplicated."""
    return json.loads(json.dumps(data))


def variant_data(data: dict, variant: str) -> dict:
    """The model dictionary of a variant (see the module docstring)."""
    if variant in (None, "as_is"):
        return data
    if variant not in VARIANTS:
        raise InputError(f"unknown variant {variant!r} (expected one of {', '.join(VARIANTS)})",
                         field="variant")
    d = _expand_anchors(data)
    d.pop("analyses", None)
    els = []

    def strip(e):
        e = dict(e)
        for k in ("kelvin_voigt", "damping_per_length", "c", "c_rot"):
            e.pop(k, None)
        if e.get("type") == "parallel":
            e["branches"] = [[strip(x) for x in b] for b in e["branches"]]
        if e.get("type") == "ground_spring" and not any(e.get(k) for k in
                                                        ("k", "k_rot", "k_axial")):
            return None
        return e

    for i, e in enumerate(d.get("elements", [])):
        e = strip(e)
        if e is None:
            continue
        if e.get("type") == "joint":
            to = e.get("to", "ground")
            if variant == "free":
                if to == "link":
                    els.append({"type": "pin", **({"axis": e["axis"]} if e.get("axis") else {})})
                continue
            if to == "link":
                continue
            if els or d.get("boundary", {}).get("left") not in ("pinned", "free"):
                raise InputError("variant 'locked' needs every joint to ground to be the first "
                                 "element at a pinned or free left end", item=f"elements[{i}]",
                                 field="variant")
            d["boundary"]["left"] = "clamped"
            continue
        els.append(e)
    d["elements"] = els
    d["name"] = f"{d.get('name', 'model')}_{variant}"
    return d


@dataclass(eq=False)
class Design:
    """Variables and links over a model dictionary.

    Parameters
    ----------
    model : dict
        The parsed model file.
    variables : sequence of Variable
    links : sequence of Link
    source : str
        Where the model came from (for error messages).
    anchors : {"shared", "separate"}
    """

    model: dict
    variables: tuple
    links: tuple = ()
    source: str = "<model>"
    anchors: str = "shared"
    _cache: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        from flexdyn.model.files import chain_from_dict

        if self.anchors not in ("shared", "separate"):
            raise InputError(f"must be 'shared' or 'separate' (got {self.anchors!r})",
                             item="study", field="anchors")
        self.variables = tuple(self.variables)
        self.links = tuple(self.links)
        if not self.variables:
            raise InputError("the study has no design variables", item="variables")
        self.original_model = self.model
        if self.anchors == "separate":
            self.model = _expand_anchors(self.model)
        self.base_chain = chain_from_dict(self.model, source=self.source)
        seen = {}
        known = set()
        for kind, items in (("variables", self.variables), ("links", self.links)):
            for i, it in enumerate(items):
                what = f"{kind}[{i}]"
                parent, key = _walk(self.model, it.path, what)
                slot = (id(parent), key)
                if it.path in known or slot in seen:
                    other = seen.get(slot, it.path)
                    raise InputError(f"{it.path!r} is the same model field as {other!r}"
                                     + ("" if other == it.path else
                                        " (a YAML anchor shares it; set anchors: separate to "
                                        "make the elements independent)"),
                                     item=what, field="path")
                if kind == "links":
                    for p in it.of:
                        if p not in known:
                            raise InputError(f"{p!r} is not a variable or an earlier link",
                                             item=what, field="of")
                seen[slot] = it.path
                known.add(it.path)
        self.start = np.array([v.start if v.start is not None else
                               float(_walk(self.model, v.path, "variables")[0][
                                   _walk(self.model, v.path, "variables")[1]])
                               for v in self.variables], dtype=float)
        for v, s in zip(self.variables, self.start):
            if not v.lower <= s <= v.upper:
                raise InputError(f"the model's value {s:g} is outside [{v.lower:g}, "
                                 f"{v.upper:g}] (give start:)", item=v.path, field="start")

    # ---------------------------------------------------------------- the map
    @property
    def n(self) -> int:
        return len(self.variables)

    @property
    def lower(self) -> np.ndarray:
        return np.array([v.lower for v in self.variables])

    @property
    def upper(self) -> np.ndarray:
        return np.array([v.upper for v in self.variables])

    @property
    def paths(self) -> list:
        return [v.path for v in self.variables]

    def values(self, x) -> dict:
        """Every addressed field's value: variables, then links in order."""
        x = np.asarray(x, dtype=float)
        out = {v.path: float(xi) for v, xi in zip(self.variables, x)}
        for lk in self.links:
            out[lk.path] = lk.offset + sum(f * out[p] for f, p in zip(lk.factor, lk.of))
        return out

    def model_dict(self, x, variant: str | None = None) -> dict:
        """The model dictionary at ``x`` (a copy; anchors shared as in the file)."""
        data = copy.deepcopy(self.model)
        for path, value in self.values(x).items():
            parent, key = _walk(data, path, path)
            parent[key] = float(value)
        return variant_data(data, variant)

    def chain(self, x, variant: str | None = None):
        """The validated :class:`~flexdyn.model.Chain` at ``x`` (cached)."""
        from flexdyn.model.files import chain_from_dict

        key = (np.asarray(x, dtype=float).tobytes(), variant or "as_is")
        ch = self._cache.get(key)
        if ch is None:
            if len(self._cache) > 256:
                self._cache.clear()
            data = self.model_dict(x, variant)
            try:
                ch = chain_from_dict(data, source=self.source)
            except InputError as exc:
                where = ", ".join(f"{p} = {v:.6g}" for p, v in self.values(x).items())
                raise InputError(f"at {where}: {exc.message}", source=exc.source,
                                 item=exc.item, field=exc.field) from None
            self._cache[key] = ch
        return ch

    def steps(self, x) -> np.ndarray:
        """Difference steps per variable: 1e-3 of the value (or of the range at 0)."""
        x = np.asarray(x, dtype=float)
        rng = self.upper - self.lower
        return 1e-3 * np.where(np.abs(x) > 1e-3 * rng, np.abs(x), rng)

    def stencil(self, x, i, h):
        """Designs ``x + k h e_i`` for ``k = -2, -1, 1, 2`` and the weights of the
        fourth-order central derivative, or a second-order one-sided stencil when the
        model is invalid on one side. Returns ``[(x_k, weight)]`` with weights / h."""
        x = np.asarray(x, dtype=float)

        def pt(k):
            y = x.copy()
            y[i] += k * h
            return y

        def ok(k):
            try:
                self.chain(pt(k))
                return True
            except InputError:
                return False
        if ok(-2) and ok(2):
            return [(pt(-2), 1 / 12 / h), (pt(-1), -8 / 12 / h), (pt(1), 8 / 12 / h),
                    (pt(2), -1 / 12 / h)]
        if ok(2):
            return [(pt(0), -1.5 / h), (pt(1), 2.0 / h), (pt(2), -0.5 / h)]
        if ok(-2):
            return [(pt(0), 1.5 / h), (pt(-1), -2.0 / h), (pt(-2), 0.5 / h)]
        raise InputError(f"the model is invalid within {2 * h:.3g} of {x[i]:.6g} on both "
                         "sides (cannot differentiate)", item=self.variables[i].path)

    def to_yaml(self, x) -> str:
        """The model file at ``x`` (YAML text, loadable by every command)."""
        import yaml

        data = self.model_dict(x)
        src = Path(self.source).name if self.source else "model"
        head = (f"# written by flexdyn optimize from {src}: the design variables and links\n"
                "# set to the optimum (every other field as in the original file)\n")
        if self.anchors == "separate":
            head += ("# anchors expanded (the study's anchors: separate): every element has "
                     "its own\n# section and material, so a sweep path in 'analyses' changes "
                     "one element only\n")
        return head + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)
