"""Flexible-link feed-forward (Macchelli & Melchiorri): modal model of the rotating
Timoshenko link, its discretization and zeros, steering-along-zeros inversion and peers.

Modules (one concept each):

* :mod:`~flexdyn.feedforward.link` -- the pinned-free link, rigid mode (16)-(17);
* :mod:`~flexdyn.feedforward.timoshenko_modal` -- frequency equations (20)/(21), modes
  (22)/(23), shape function (19), coefficients (12)/(13), ``G~(s)`` of (25);
* :mod:`~flexdyn.feedforward.fe_model` -- Timoshenko finite-element virtual prototype;
* :mod:`~flexdyn.feedforward.validation`, :mod:`~flexdyn.feedforward.convergence` --
  cross-checks against the FE and transfer-matrix models;
* :mod:`~flexdyn.feedforward.statespace`, :mod:`~flexdyn.feedforward.zeros`,
  :mod:`~flexdyn.feedforward.discretize` -- state space, Rosenbrock zeros, matched
  pole-zero and ZOH;
* :mod:`~flexdyn.feedforward.diophantine`, :mod:`~flexdyn.feedforward.steering` --
  Sylvester solutions of (26), steering along zeros, the perturbation (27);
* :mod:`~flexdyn.feedforward.inversion` (discrete stable inversion, ZPETC),
  :mod:`~flexdyn.feedforward.dcp` (continuous stable inversion);
* :mod:`~flexdyn.feedforward.models`, :mod:`~flexdyn.feedforward.plant`,
  :mod:`~flexdyn.feedforward.feedback` -- design models of a link or any arm, the exact-arm
  plant, feedback loops and their stability;
* :mod:`~flexdyn.feedforward.reference`, :mod:`~flexdyn.feedforward.simulation`,
  :mod:`~flexdyn.feedforward.metrics`, :mod:`~flexdyn.feedforward.study` (``design``),
  :mod:`~flexdyn.feedforward.config`.
"""

from flexdyn.feedforward.link import RotatingLink
from flexdyn.feedforward.models import ArmPlant
from flexdyn.feedforward.reference import RestToRest
from flexdyn.feedforward.study import design, run_study
from flexdyn.feedforward.timoshenko_modal import LinkModes, link_modes

__all__ = ["RotatingLink", "LinkModes", "link_modes", "ArmPlant", "RestToRest", "design",
           "run_study"]
