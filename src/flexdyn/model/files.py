"""Model files: YAML (safe loading, SI units) -> validated :class:`Chain`.

Errors are one line naming the file, the element (``elements[i]``, 0-based list
index, with its type) and the field, e.g.::

    arm.yaml: elements[2] (beam): field 'EI': must be > 0 (got -1.0)
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

from flexdyn.errors import ModelError
from flexdyn.io.yamlio import load_yaml
from flexdyn.model import elements as E
from flexdyn.model.chain import Chain
from flexdyn.model.joints import Controller, Joint, rigid_pd_joint
from flexdyn.model.parallel import Parallel
from flexdyn.model.sections import Circle, Material, Rectangle, Tube, section_properties

__all__ = ["load_model", "chain_from_dict", "element_from_spec", "file_kind"]


def _section(spec):
    if spec.shape == "circle":
        return Circle(radius=spec.radius)
    if spec.shape == "rectangle":
        return Rectangle(width=spec.width, height=spec.height)
    return Tube(outer_radius=spec.outer_radius, wall=spec.wall)


def element_from_spec(spec) -> E.Element:
    """Build the element object for one validated element spec."""
    t = spec.type
    if t in ("beam", "timoshenko_beam"):
        damping = dict(kelvin_voigt=spec.kelvin_voigt, damping_per_length=spec.damping_per_length,
                       axially_rigid=spec.axially_rigid, torsionally_rigid=spec.torsionally_rigid)
        extra = {k: getattr(spec, k) for k in ("EA", "GJ", "EI_z", "polar_inertia_per_length")
                 if getattr(spec, k) is not None}
        if t == "timoshenko_beam" and spec.rotary_inertia_per_length_z is not None:
            extra["rotary_inertia_per_length_z"] = spec.rotary_inertia_per_length_z
        if spec.section is not None:
            section = _section(spec.section)
            material = Material(E=spec.material.E, G=spec.material.G,
                                density=spec.material.density)
            if t == "beam":
                return E.Beam.from_section(length=spec.length, section=section,
                                           material=material, **damping)
            p = section_properties(section, material)
            k = spec.shear_coefficient or p.shear_coefficient
            return E.TimoshenkoBeam(length=spec.length, EI=p.EI,
                                    kGA=k * material.G * section.area,
                                    mass_per_length=p.mass_per_length,
                                    rotary_inertia_per_length=(
                                        spec.rotary_inertia_per_length
                                        if spec.rotary_inertia_per_length is not None
                                        else p.rotary_inertia_per_length),
                                    EA=p.EA, GJ=p.GJ, EI_z=p.EI_z,
                                    rotary_inertia_per_length_z=p.rotary_inertia_per_length_z,
                                    polar_inertia_per_length=p.polar_inertia_per_length,
                                    **damping)
        if t == "beam":
            return E.Beam(length=spec.length, EI=spec.EI, mass_per_length=spec.mass_per_length,
                          **damping, **extra)
        return E.TimoshenkoBeam(length=spec.length, EI=spec.EI, kGA=spec.kGA,
                                mass_per_length=spec.mass_per_length,
                                rotary_inertia_per_length=spec.rotary_inertia_per_length or 0.0,
                                **damping, **extra)
    if t == "mass":
        return E.PointMass(mass=spec.mass,
                           inertia=tuple(spec.inertia) if isinstance(spec.inertia, list)
                           else spec.inertia,
                           inertia_axes=tuple(tuple(r) for r in spec.inertia_axes)
                           if getattr(spec, "inertia_axes", None) else None)
    if t == "rigid_body":
        return E.RigidBody(mass=spec.mass, inertia_cg=spec.inertia_cg, length=spec.length,
                           cg=spec.cg)
    if t == "ground_spring":
        return E.GroundSpring(k=spec.k, k_rot=spec.k_rot, c=spec.c, c_rot=spec.c_rot,
                              k_axial=spec.k_axial)
    if t == "hinge":
        return E.Hinge(k_rot=spec.k_rot, axis=spec.axis)
    if t == "pin":
        return E.Pin(axis=spec.axis)
    if t == "angle":
        return E.Angle(angle_deg=spec.angle_deg, axis=spec.axis)
    if t == "support":
        return E.Support()
    if t == "parallel":
        return Parallel(branches=tuple(tuple(element_from_spec(e) for e in b)
                                       for b in spec.branches))
    if t == "joint":
        c = spec.controller
        if c.rigid_pd is not None:
            # placeholder gains; set from the rigid inertia once the chain is known
            ctrl = Controller.pid(kp=1.0, kd=1.0)
            design = {"rigid_pd": c.rigid_pd.model_dump()}
        elif c.num is not None:
            ctrl, design = Controller(num=tuple(c.num), den=tuple(c.den),
                                      allow_unstable=c.allow_unstable), None
        else:
            ctrl, design = Controller.pid(kp=c.kp or 0.0, kd=c.kd or 0.0, ki=c.ki or 0.0), None
        return Joint(controller=ctrl, to=spec.to, motor_inertia=spec.motor_inertia,
                     gear_ratio=spec.gear_ratio, axis=spec.axis,
                     shaft_stiffness=spec.shaft_stiffness or float("inf"), design=design)
    raise ModelError(f"unknown element type {t!r}")  # pragma: no cover - schema prevents


def chain_from_dict(data, *, source: str | None = None) -> Chain:
    """Validate a parsed model file (a dict) and build the :class:`Chain`."""
    if not isinstance(data, dict):
        raise ModelError(f"the model file must be a mapping (got {type(data).__name__})",
                         source=source)
    from flexdyn.model.fastspec import fast_specs

    fast = fast_specs(data)         # common files without pydantic (its import is slow)
    if fast is not None:
        name, state, left, right, specs, analyses = fast
        spec = SimpleNamespace(name=name, state=state, elements=specs,
                               boundary=SimpleNamespace(left=left, right=right))
    else:
        from pydantic import ValidationError

        from flexdyn.model.schema import ModelFile, validation_error_to_model_error

        try:
            spec = ModelFile.model_validate(data)
        except ValidationError as exc:
            raise validation_error_to_model_error(exc, data, source=source) from None
    elements = []
    for i, es in enumerate(spec.elements):
        try:
            elements.append(element_from_spec(es))
        except ModelError as exc:
            raise ModelError(exc.message, source=source, item=f"elements[{i}] ({es.type})",
                             field=exc.field) from None
    for i, el in enumerate(elements):
        if getattr(el, "design", None) and "rigid_pd" in el.design:
            elements[i] = rigid_pd_joint(elements, i, **el.design["rigid_pd"])
    if fast is None:
        analyses = spec.analyses.model_dump(exclude_none=True) if spec.analyses else None
    return Chain(elements=elements, left=spec.boundary.left, right=spec.boundary.right,
                 name=spec.name, source=source, analyses=analyses, state=spec.state)


def file_kind(data) -> str | None:
    """What a parsed YAML file describes: ``"chain"`` for a chain model (a mapping with
    ``elements:``), ``"structure"`` for a structure (``nodes:`` and ``members:``),
    ``None`` for any other file (slew problems, design studies, lumped systems, arm
    studies refer to a model but are not one)."""
    if isinstance(data, dict) and "elements" in data:
        return "chain"
    if isinstance(data, dict) and ("nodes" in data or "members" in data):
        return "structure"
    return None


def load_model(path: str | Path):
    """Read a model file (YAML) into a validated :class:`Chain` (or, for a file with
    ``nodes`` and ``members``, a :class:`~flexdyn.model.structure.Structure`).

    Raises
    ------
    ModelError
        One line naming the file, the element and the field.
    """
    data = load_yaml(path)
    if file_kind(data) == "structure":
        # (imported here: structure files are validated by pydantic, whose import costs
        # a chain command about 0.3 s)
        from flexdyn.model.structure_file import structure_from_dict

        return structure_from_dict(data, source=str(path))
    return chain_from_dict(data, source=str(path))
