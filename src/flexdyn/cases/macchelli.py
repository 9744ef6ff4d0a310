"""The link of Macchelli & Melchiorri (Section 4): both readings of its moduli.

The paper prints ``E = 200e06`` and ``G = 75e06`` (Pa) with ``rho = 7800`` and a square
0.01 m section, ``L = 1 m``, ``k = 0.85`` -- probably meant as steel, ``200e9`` and
``75e9``. The two readings are the same system on time scales ``sqrt(1000) = 31.6``
apart (every frequency scales with ``sqrt(E)``), so what decides between them is what
the paper keeps fixed: ``Ts = 0.005 s`` (Nyquist 628 rad/s) and the PD gains. With
the printed moduli the four modes of ``G~`` lie at 7.1..82 rad/s (``omega_4 Ts = 0.41``);
with steel at 225..2600 rad/s, three of them above the Nyquist frequency.
"""

from __future__ import annotations

from flexdyn.errors import InputError
from flexdyn.feedforward.link import RotatingLink
from flexdyn.feedforward.reference import RestToRest

__all__ = ["READINGS", "PAPER_PD", "macchelli_link", "macchelli_reference",
           "macchelli_settings"]

#: ``reading -> (E, G)`` in Pa.
READINGS = {"printed": (200e6, 75e6), "steel": (200e9, 75e9)}


def macchelli_link(*, reading: str = "printed") -> RotatingLink:
    """The paper's link: L = 1 m, square 0.01 m, rho = 7800, k = 0.85."""
    if reading not in READINGS:
        raise InputError(f"must be one of {', '.join(READINGS)} (got {reading!r})",
                         item="macchelli_link", field="reading")
    E, G = READINGS[reading]
    return RotatingLink.from_section(length=1.0, E=E, G=G, density=7800.0, width=0.01,
                                     height=0.01, shear_coefficient=0.85,
                                     name=f"macchelli-{reading}")


def macchelli_reference(*, time_scale: float = 1.0) -> RestToRest:
    """Our documented reference (the paper gives none): a C^3 (degree 7) rest-to-rest
    tip motion of 0.5 m (about 29 degrees) in ``1.5 time_scale`` s. With
    ``time_scale = 1/sqrt(1000)`` the steel link sees the same dimensionless motion as
    the printed one in 1.5 s."""
    return RestToRest(distance=0.5, duration=1.5 * time_scale, kind="polynomial", smoothness=3)


#: The paper's digital PD on the tip error (Section 5).
PAPER_PD = {"kind": "tip_pd", "kp": 0.55, "kd": 0.001}


def macchelli_settings(*, reading: str = "printed", **overrides):
    """:class:`flexdyn.feedforward.study.StudySettings` of the paper's case (0.5 m in 1.5 s,
    Ts = 0.005 s, N_m = 4) with two loops: the collocated hub PD (stable, default) and the
    paper's tip PD (kp = 0.55, kd = 0.001; unstable when sampled at 5 ms on this link, the
    finding reported by the study); keyword overrides replace fields."""
    from flexdyn.feedforward.study import StudySettings

    kw = dict(link=macchelli_link(reading=reading), reference=macchelli_reference(),
              name=f"macchelli-{reading}", loops=({"kind": "hub_pd"}, PAPER_PD))
    kw.update(overrides)
    return StudySettings(**kw)
