"""The edited model of an explorer session: the parsed model file, its editable fields,
edits validated by the model schema, and the YAML written back.

The model is kept as the dictionary the model file parses to (YAML anchors stay shared
objects, so editing ``elements[1].section.outer_radius`` of a model whose tubes share
one ``&tube`` section changes every tube, as ``flexdyn sweep`` does). An edit names one
of the listed fields by its path and gives the text the user typed; the text is read
as a YAML scalar by the same safe loader as model files and the edited model is
validated by the same schema, so a bad value gets exactly the one-line message the
command line prints for a model file containing it. A rejected edit leaves the model
unchanged.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

from flexdyn.errors import InputError

__all__ = ["ModelState", "Field", "UNITS", "MAX_VALUE_CHARS"]

#: units of the numeric fields of model files (SI), by field name
UNITS = {
    "length": "m", "EI": "N m^2", "EI_z": "N m^2", "kGA": "N", "EA": "N", "GJ": "N m^2",
    "mass_per_length": "kg/m", "rotary_inertia_per_length": "kg m",
    "rotary_inertia_per_length_z": "kg m", "polar_inertia_per_length": "kg m",
    "kelvin_voigt": "s", "damping_per_length": "N s/m^2", "shear_coefficient": "-",
    "mass": "kg", "inertia": "kg m^2", "inertia_cg": "kg m^2", "cg": "m",
    "k": "N/m", "k_rot": "N m/rad", "c": "N s/m", "c_rot": "N m s/rad", "k_axial": "N/m",
    "angle_deg": "deg", "motor_inertia": "kg m^2", "gear_ratio": "-",
    "shaft_stiffness": "N m/rad", "kp": "N m/rad", "kd": "N m s/rad", "ki": "N m/(rad s)",
    "frequency_hz": "Hz", "damping_ratio": "-", "num": "-", "den": "-",
    "outer_radius": "m", "wall": "m", "radius": "m", "width": "m", "height": "m",
    "E": "Pa", "G": "Pa", "density": "kg/m^3",
}

#: longest text accepted for one edited value
MAX_VALUE_CHARS = 64

BOUNDARY_CHOICES = ("clamped", "free", "pinned", "sliding")


@dataclass(frozen=True)
class Field:
    """One editable field: its path in the model file, value, unit and kind."""

    path: str
    value: object
    unit: str
    kind: str                  # "number" or "choice"
    element: int | None        # index in ``elements`` (None for the boundary)
    shared_with: str | None = None   # first path of the same YAML-anchored object
    choices: tuple = ()

    def to_dict(self) -> dict:
        out = {"path": self.path, "value": self.value, "unit": self.unit, "kind": self.kind,
               "element": self.element, "label": self.path.rsplit(".", 1)[-1]}
        if self.shared_with:
            out["shared_with"] = self.shared_with
        if self.choices:
            out["choices"] = list(self.choices)
        return out


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _walk(node, path, element, out, seen):
    """Numeric leaves of ``node`` (dicts and lists), depth first, in file order."""
    if isinstance(node, dict):
        first = seen.setdefault(id(node), path)
        shared = first if first != path else None
        for key, v in node.items():
            if key == "type" or not isinstance(key, str):
                continue
            sub = f"{path}.{key}" if path else key
            if _is_number(v):
                out.append(Field(path=sub, value=v, unit=UNITS.get(key, ""), kind="number",
                                 element=element,
                                 shared_with=f"{shared}.{key}" if shared else None))
            elif isinstance(v, (dict, list)):
                _walk(v, sub, element, out, seen)
    elif isinstance(node, list):
        unit = UNITS.get(path.rsplit(".", 1)[-1].split("[")[0], "")
        for i, v in enumerate(node):
            sub = f"{path}[{i}]"
            if _is_number(v):
                out.append(Field(path=sub, value=v, unit=unit, kind="number", element=element))
            elif isinstance(v, (dict, list)):
                _walk(v, sub, element, out, seen)


class ModelState:
    """The model being explored: the last valid model dictionary and its chain.

    Parameters
    ----------
    data : dict
        A parsed model file.
    source : str
        Its name in messages (the path given on the command line).
    """

    def __init__(self, data, *, source: str):
        from flexdyn.model.files import chain_from_dict

        self.source = source
        self.chain = chain_from_dict(data, source=source)
        self.data = data
        self.version = 0

    @classmethod
    def from_file(cls, path) -> "ModelState":
        """Read a model file (safe YAML, schema-validated)."""
        from flexdyn.io.yamlio import load_yaml

        return cls(load_yaml(path), source=str(path))

    @classmethod
    def from_text(cls, text: str, *, source: str) -> "ModelState":
        """Parse uploaded YAML text (safe loader, schema-validated)."""
        from flexdyn.io.yamlio import loads_yaml

        return cls(loads_yaml(text, source=source), source=source)

    def fields(self) -> list:
        """Every editable field: the boundary, then each element's numbers."""
        out = [Field(path=f"boundary.{side}", value=self.data["boundary"][side], unit="",
                     kind="choice", element=None, choices=BOUNDARY_CHOICES)
               for side in ("left", "right")]
        seen = {}
        for i, el in enumerate(self.data["elements"]):
            _walk(el, f"elements[{i}]", i, out, seen)
        return out

    def elements(self) -> list:
        """``[(index, type)]`` of the top-level elements."""
        return [(i, el.get("type")) for i, el in enumerate(self.data["elements"])]

    def edit(self, path: str, text) -> None:
        """Set the field ``path`` from the typed ``text``; validate; keep it if valid.

        Raises
        ------
        InputError
            The message the command line prints for a model file with this value
            (``source: elements[i] (type): field 'f': ...``); the model is unchanged.
        """
        from flexdyn.analysis.sweep import set_path
        from flexdyn.io.yamlio import loads_yaml
        from flexdyn.model.files import chain_from_dict

        known = {f.path: f for f in self.fields()}
        if path not in known:
            raise InputError(f"no editable field {path!r}", source=self.source, item="edit")
        text = str(text)
        if len(text) > MAX_VALUE_CHARS:
            raise InputError(f"a value has at most {MAX_VALUE_CHARS} characters",
                             source=self.source, item="edit", field=path)
        value = loads_yaml(text, source=self.source) if text.strip() else None
        if isinstance(value, (dict, list)):
            raise InputError(f"expected a single value (got {text!r})", source=self.source,
                             item="edit", field=path)
        data = set_path(self.data, path, value)
        chain = chain_from_dict(data, source=self.source)
        self.data, self.chain = data, chain
        self.version += 1

    def set_data(self, data) -> None:
        """Replace the whole model (validated first)."""
        from flexdyn.model.files import chain_from_dict

        chain = chain_from_dict(data, source=self.source)
        self.data, self.chain = copy.deepcopy(data), chain
        self.version += 1

    def to_yaml(self) -> str:
        """The edited model as YAML (anchors kept), verified to load back to the same model."""
        import yaml

        from flexdyn.io.yamlio import loads_yaml
        from flexdyn.model.files import chain_from_dict

        text = (f"# edited in flexdyn explore from {self.source}\n"
                + yaml.safe_dump(self.data, sort_keys=False, default_flow_style=None,
                                 width=100))
        back = loads_yaml(text, source=self.source)
        chain_from_dict(back, source=self.source)
        if back != self.data:   # pragma: no cover - a YAML writer bug would land here
            raise InputError("the model did not survive writing as YAML", source=self.source)
        return text
