"""W. J. Book (1976): the arm design study (Figs. 6-9), reproduced.

The paper's arm: slightly more than 1 m long, 10 kg payload, 4 kg and 8 kg
actuator/valve masses, tubes of outer radius ``r``, a controlled base joint whose PD
gains give an equivalent rigid inertia eigenvalues of magnitude 10 Hz and damping
ratio 1.0. The nine-element model is four distributed beams, one controlled joint
and four rigid masses; the five-element variant smears the 8 kg and 4 kg masses
into the outer link's density. The paper's figure data are missing; every assumed
value is stated in :data:`ASSUMPTIONS` and in ``examples/book_arm_controlled.yaml``.

Findings checked (tests/cases/test_book.py):

1. at r = 0.04 m the dominant pair is oscillatory and the tip impulse response
   overshoots (Fig. 7), unlike the rigid design;
2. as r grows the pair moves left and a real root approaching -2 pi 10 rad/s
   dominates (Fig. 8a);
3. a higher, lightly damped mode moves away from the origin and stays lightly
   damped (Fig. 8b);
4. the damping of the pair peaks at a velocity gain lower than the rigid design's
   (Fig. 8 discussion).
"""

from __future__ import annotations

import copy
import math

import numpy as np

__all__ = ["ASSUMPTIONS", "model_dict", "chain", "dominant", "study", "FIGURE_REGION"]

ASSUMPTIONS = {
    "material": "aluminium E = 70 GPa, G = 26 GPa, density 2700 kg/m^3",
    "tubes": "Timoshenko beams, constant wall 0.004 m (the tube radius r is the design variable)",
    "layout (nine elements)": "base joint | 0.35 m tube | 8 kg actuator | 0.35 m tube | 4 kg "
                              "actuator and valves | 0.20 m tube | 1 kg wrist plate | 0.15 m "
                              "tube | 10 kg payload (rigid, 0.10 m, cg at 0.05 m)",
    "five elements": "base joint | 0.35 m tube | 0.35 m tube carrying the 8 kg and 4 kg "
                     "masses in its density | 0.35 m tube carrying the 1 kg plate | payload",
    "rotary inertias": "actuators as solid cylinders: 8 kg -> 0.0168, 4 kg -> 0.0058 kg m^2; "
                       "plate 0.001; payload 0.0167 kg m^2 about its cg",
    "joint": "base joint to ground at a pinned base, PD torque, no motor inertia, gains "
             "kp = J w^2, kd = 2 zeta w J with w = 2 pi 10 rad/s, zeta = 1, J the rigid "
             "inertia about the joint (recomputed for every r)",
    "structural damping": "Kelvin-Voigt eta = 1e-5 s in the tubes (aluminium, light)",
}

_MATERIAL = {"E": 70.0e9, "G": 26.0e9, "density": 2700}
_ETA = 1.0e-5
_WALL = 0.004
FIGURE_REGION = (-400.0, 10.0, 1.0, 2500.0)


def _tube(length, r, extra_density=0.0):
    d = {"type": "timoshenko_beam", "length": length,
         "section": {"shape": "tube", "outer_radius": r, "wall": _WALL},
         "material": dict(_MATERIAL), "kelvin_voigt": _ETA}
    if extra_density:
        # smeared masses: the equivalent material density for this tube
        area = math.pi * (r**2 - (r - _WALL) ** 2)
        d["material"]["density"] = _MATERIAL["density"] + extra_density / area
    return d


def model_dict(r=0.04, *, five=False, kd_factor=1.0, name=None):
    """The study's model as a model-file dictionary (see ``examples/book_arm_controlled.yaml``)."""
    joint = {"type": "joint", "to": "ground",
             "controller": {"rigid_pd": {"frequency_hz": 10.0, "damping_ratio": 1.0 * kd_factor}}}
    payload = {"type": "rigid_body", "mass": 10.0, "inertia_cg": 0.0167, "length": 0.10,
               "cg": 0.05}
    if five:
        els = [joint, _tube(0.35, r), _tube(0.35, r, extra_density=12.0 / 0.35),
               _tube(0.35, r, extra_density=1.0 / 0.35), payload]
    else:
        els = [joint, _tube(0.35, r), {"type": "mass", "mass": 8.0, "inertia": 0.0168},
               _tube(0.35, r), {"type": "mass", "mass": 4.0, "inertia": 0.0058},
               _tube(0.20, r), {"type": "mass", "mass": 1.0, "inertia": 0.001},
               _tube(0.15, r), payload]
    return {"name": name or f"book_arm_{'5' if five else '9'}el_r{r:g}",
            "boundary": {"left": "pinned", "right": "free"}, "elements": copy.deepcopy(els)}


def chain(r=0.04, *, five=False, kd_factor=1.0):
    """The study's arm as a :class:`flexdyn.model.Chain`.

    ``kd_factor`` scales the rigid design's velocity gain (the damping ratio of the
    equivalent rigid inertia) at fixed proportional gain.
    """
    from flexdyn.model.files import chain_from_dict

    data = model_dict(r, five=five)
    ch = chain_from_dict(data, source="flexdyn.cases.book")
    if kd_factor != 1.0:
        from dataclasses import replace

        from flexdyn.model.joints import Controller

        j = ch.elements[0]
        c = Controller.pid(kp=j.design["kp"], kd=j.design["kd"] * kd_factor)
        ch = ch.with_elements([replace(j, controller=c)] + list(ch.elements[1:]))
    return ch


def dominant(values):
    """The dominant root: the eigenvalue closest to the imaginary axis (slowest decay)."""
    v = np.asarray(values)
    v = v[v.imag >= 0]
    return v[np.argmin(-v.real)]


def study(radii=(0.03, 0.035, 0.04, 0.045, 0.05, 0.06, 0.07, 0.08), *, kd_factors=None,
          region=FIGURE_REGION):
    """Eigenvalues of the nine-element arm against r (and optionally against kd)."""
    from flexdyn.analysis.eigenvalues import eigenvalues

    out = {"radii": list(radii), "eigenvalues": []}
    for r in radii:
        out["eigenvalues"].append(eigenvalues(chain(r), region=region).values)
    if kd_factors is not None:
        out["kd_factors"] = list(kd_factors)
        out["kd_eigenvalues"] = [eigenvalues(chain(0.04, kd_factor=f), region=region).values
                                 for f in kd_factors]
    return out
