"""Cross-sections and materials; Cowper (1966) shear coefficients.

Bending is about the section axis perpendicular to the plane of vibration (x-z):
for a rectangle, ``height`` is the dimension in z.

Shear coefficients ``k`` (Cowper, J. Appl. Mech. 33, 1966, Table 1), with Poisson's
ratio ``nu = E/(2G) - 1``:

* solid circle: ``k = 6(1 + nu) / (7 + 6 nu)``
* rectangle:    ``k = 10(1 + nu) / (12 + 11 nu)``
* tube (hollow circle, ``m = r_inner / r_outer``):
  ``k = 6(1 + nu)(1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2)``
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flexdyn.errors import ModelError

__all__ = ["Material", "Section", "Circle", "Rectangle", "Tube", "SectionProperties",
           "section_properties"]


def _positive(value, name, item):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ModelError(f"must be a positive finite number (got {value!r})", item=item,
                         field=name)
    return float(value)


@dataclass(frozen=True)
class Material:
    """Isotropic material: Young's modulus ``E`` (Pa), shear modulus ``G`` (Pa), density (kg/m^3)."""

    E: float
    G: float
    density: float

    def __post_init__(self):
        for name in ("E", "G", "density"):
            _positive(getattr(self, name), name, "material")

    @property
    def nu(self) -> float:
        """Poisson's ratio ``E/(2G) - 1``."""
        return self.E / (2.0 * self.G) - 1.0


class Section:
    """Base class: ``area``, ``second_moment`` (about y: bending in the x-z plane),
    ``second_moment_z`` (about z), ``torsion_constant`` (Saint-Venant), ``shear_coefficient(nu)``."""

    area: float
    second_moment: float

    @property
    def second_moment_z(self) -> float:
        return self.second_moment

    @property
    def torsion_constant(self) -> float:  # pragma: no cover - overridden
        raise NotImplementedError

    def shear_coefficient(self, nu: float) -> float:  # pragma: no cover - abstract
        raise NotImplementedError


@dataclass(frozen=True)
class Circle(Section):
    """Solid circle of radius ``radius`` (m)."""

    radius: float

    def __post_init__(self):
        _positive(self.radius, "radius", "section")

    @property
    def area(self) -> float:
        return math.pi * self.radius**2

    @property
    def second_moment(self) -> float:
        return math.pi * self.radius**4 / 4.0

    def shear_coefficient(self, nu: float) -> float:
        return 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)

    @property
    def torsion_constant(self) -> float:
        return math.pi * self.radius**4 / 2.0


@dataclass(frozen=True)
class Rectangle(Section):
    """Solid rectangle, ``width`` (y) by ``height`` (z, in the plane of vibration), m."""

    width: float
    height: float

    def __post_init__(self):
        _positive(self.width, "width", "section")
        _positive(self.height, "height", "section")

    @property
    def area(self) -> float:
        return self.width * self.height

    @property
    def second_moment(self) -> float:
        return self.width * self.height**3 / 12.0

    def shear_coefficient(self, nu: float) -> float:
        return 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)

    @property
    def second_moment_z(self) -> float:
        return self.height * self.width**3 / 12.0

    @property
    def torsion_constant(self) -> float:
        """Saint-Venant: ``a b^3/3 [1 - 192/pi^5 (b/a) sum_odd tanh(n pi a / 2b) / n^5]``
        (Timoshenko & Goodier), ``a >= b`` the sides."""
        a, b = max(self.width, self.height), min(self.width, self.height)
        acc = sum(math.tanh(n * math.pi * a / (2 * b)) / n**5 for n in range(1, 40, 2))
        return a * b**3 / 3.0 * (1.0 - 192.0 / math.pi**5 * (b / a) * acc)


@dataclass(frozen=True)
class Tube(Section):
    """Circular tube: ``outer_radius`` and ``wall`` thickness (m), ``0 < wall <= outer_radius``."""

    outer_radius: float
    wall: float

    def __post_init__(self):
        _positive(self.outer_radius, "outer_radius", "section")
        _positive(self.wall, "wall", "section")
        if self.wall > self.outer_radius:
            raise ModelError(f"wall thickness {self.wall} exceeds the outer radius "
                             f"{self.outer_radius}", item="section", field="wall")

    @property
    def inner_radius(self) -> float:
        return self.outer_radius - self.wall

    @property
    def area(self) -> float:
        return math.pi * (self.outer_radius**2 - self.inner_radius**2)

    @property
    def second_moment(self) -> float:
        return math.pi * (self.outer_radius**4 - self.inner_radius**4) / 4.0

    @property
    def torsion_constant(self) -> float:
        return math.pi * (self.outer_radius**4 - self.inner_radius**4) / 2.0

    def shear_coefficient(self, nu: float) -> float:
        m = self.inner_radius / self.outer_radius
        m2 = m * m
        return 6.0 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)


@dataclass(frozen=True)
class SectionProperties:
    """Beam properties derived from a section and a material."""

    EI: float
    kGA: float
    mass_per_length: float
    rotary_inertia_per_length: float
    shear_coefficient: float
    EA: float = 0.0
    GJ: float = 0.0
    EI_z: float = 0.0
    rotary_inertia_per_length_z: float = 0.0
    polar_inertia_per_length: float = 0.0


def section_properties(section: Section, material: Material) -> SectionProperties:
    """``EI = E I``, ``kGA = k G A`` (Cowper ``k``), ``rhoA``, ``rhoI``; for frames and
    spatial chains also ``EA``, ``GJ = G J_t``, ``EI_z`` and ``rho (I_y + I_z)``."""
    k = section.shear_coefficient(material.nu)
    rho = material.density
    return SectionProperties(
        EI=material.E * section.second_moment,
        kGA=k * material.G * section.area,
        mass_per_length=rho * section.area,
        rotary_inertia_per_length=rho * section.second_moment,
        shear_coefficient=k,
        EA=material.E * section.area,
        GJ=material.G * section.torsion_constant,
        EI_z=material.E * section.second_moment_z,
        rotary_inertia_per_length_z=rho * section.second_moment_z,
        polar_inertia_per_length=rho * (section.second_moment + section.second_moment_z),
    )
