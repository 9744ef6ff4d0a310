"""Models: elements (one class each), sections and materials, chains, model files."""

from flexdyn.model.chain import BOUNDARY_KINDS, Chain
from flexdyn.model.elements import (Angle, Beam, Element, GroundSpring, Hinge, Member, Pin,
                                    PointMass, RigidBody, Support, TimoshenkoBeam)
from flexdyn.model.files import chain_from_dict, load_model
from flexdyn.model.joints import Controller, Joint
from flexdyn.model.parallel import Parallel

#: every element class by its model-file ``type``
ELEMENT_TYPES = {cls.type_name: cls for cls in (Beam, TimoshenkoBeam, PointMass, RigidBody,
                                                GroundSpring, Hinge, Pin, Support, Joint,
                                                Parallel, Angle)}
from flexdyn.model.sections import Circle, Material, Rectangle, Tube, section_properties

__all__ = ["Chain", "BOUNDARY_KINDS", "Element", "Member", "Beam", "TimoshenkoBeam", "PointMass",
           "RigidBody", "GroundSpring", "Hinge", "Pin", "Support", "ELEMENT_TYPES",
           "load_model", "chain_from_dict", "Material", "Circle", "Rectangle", "Tube",
           "section_properties", "Controller", "Joint", "Parallel", "Angle"]
