"""Certified complex eigenvalues of damped and feedback-controlled chains.

The eigenvalues are the zeros of the entire characteristic function
``F(s) = det K(s) prod det T_uf(s) prod D_Z(s)`` of
:func:`flexdyn.tmm.chainsweep.entire_characteristic` (exact dynamic stiffness; the
members' and controllers' poles removed), found in a rectangle of the s-plane by
the argument principle (:func:`flexdyn.roots.complex.roots_in_rectangle`): the
winding number of ``F`` along the boundary equals the number of eigenvalues inside,
each eigenvalue is certified by a sub-rectangle whose winding number is one (or by
a tiny rectangle for a multiple eigenvalue), and the found multiplicities add up to
the boundary's winding number. Unlike a pattern search on ``|d|`` (Book 1976) there
are no false roots, no convergence to the "wrong" root and no missing roots.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from flexdyn.roots.complex import roots_in_rectangle
from flexdyn.tmm.chainsweep import entire_characteristic
from flexdyn.tmm.laplace import Laplace

__all__ = ["eigenvalues", "Eigenvalues", "characteristic_function"]

CERTIFICATE = ("argument principle on the entire characteristic function: the boundary "
               "winding number equals the number of eigenvalues found; each eigenvalue is "
               "isolated in a rectangle of winding number one and refined by the secant method "
               "inside it")


@dataclass(frozen=True)
class Eigenvalues:
    """Eigenvalues (rad/s, complex) in a region, each certified.

    Attributes
    ----------
    values : ndarray complex
        Ascending by imaginary part, repeated by multiplicity.
    multiplicity : ndarray int
    boxes : tuple
        The certifying rectangle of each value.
    winding_number : int
        Winding number of the characteristic function along the region's boundary.
    region : tuple
        ``(re_min, re_max, im_min, im_max)``.
    evaluations, seconds : int, float
    """

    values: np.ndarray
    multiplicity: np.ndarray
    boxes: tuple
    winding_number: int
    region: tuple
    evaluations: int
    seconds: float
    model_name: str = "model"
    certificate: str = field(default=CERTIFICATE)

    @property
    def wn(self) -> np.ndarray:
        """Natural frequencies ``|s|`` (rad/s)."""
        return np.abs(self.values)

    @property
    def zeta(self) -> np.ndarray:
        """Damping ratios ``-Re s / |s|``."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return -self.values.real / np.abs(self.values)

    def to_dict(self) -> dict:
        return {"eigenvalues": [[float(v.real), float(v.imag)] for v in self.values],
                "winding_number": int(self.winding_number),
                "multiplicity": self.multiplicity.tolist(),
                "certificate": {"method": self.certificate, "region": list(self.region),
                                "function_evaluations": int(self.evaluations),
                                "seconds": self.seconds}}

    def table(self) -> str:
        lines = [f"{self.model_name}: {len(self.values)} eigenvalue(s) in Re [{self.region[0]:g}, "
                 f"{self.region[1]:g}], Im [{self.region[2]:g}, {self.region[3]:g}]; winding "
                 f"number {self.winding_number}",
                 f"{'Re s [1/s]':>20} {'Im s [rad/s]':>20} {'|s| [Hz]':>12} {'zeta':>10} mult"]
        for v, m, z in zip(self.values, self.multiplicity, self.zeta):
            lines.append(f"{v.real:20.12g} {v.imag:20.12g} {abs(v) / (2 * np.pi):12.6g} "
                         f"{z:10.5f} {m:4d}")
        lines.append(f"certified: {self.certificate}")
        return "\n".join(lines)

    def plot(self, **kw):
        from flexdyn.plotting import tmm as P

        return P.eigenvalue_map(self, **kw)

    def _repr_html_(self) -> str:  # Jupyter: tables and inline figures
        return __import__("flexdyn.notebook", fromlist=["repr_html"]).repr_html(self)


def characteristic_function(chain, region):
    """``F(s) -> (phase, log|F|)`` for the chain, with the grouping scale fixed by ``region``."""
    x0, x1, y0, y1 = region
    s2max = max(abs(complex(x, y)) ** 2 for x in (x0, x1) for y in (y0, y1))

    def F(s):
        return entire_characteristic(chain, Laplace.from_s(s), s2max=s2max)
    return F


def eigenvalues(chain, *, region) -> Eigenvalues:
    """Every eigenvalue of the chain in ``region = (re_min, re_max, im_min, im_max)``.

    Examples
    --------
    >>> from flexdyn.model import Beam, Chain
    >>> beam = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0, kelvin_voigt=0.01)],
    ...              left="clamped", right="free")
    >>> ev = eigenvalues(beam, region=(-1.0, 0.0, 1.0, 30.0))
    >>> [complex(round(v.real, 6), round(v.imag, 6)) for v in ev.values]
    [(-0.061812+3.515472j)]
    """
    t = time.perf_counter()
    res = roots_in_rectangle(characteristic_function(chain, region), tuple(region),
                             conjugate_symmetric=True)
    vals, mult, boxes = [], [], []
    for r in res.roots:
        for _ in range(r.multiplicity):
            vals.append(r.value)
            mult.append(r.multiplicity)
            boxes.append(r.box)
    return Eigenvalues(values=np.array(vals, dtype=complex), multiplicity=np.array(mult, int),
                       boxes=tuple(boxes), winding_number=res.winding_number,
                       region=res.region, evaluations=res.evaluations,
                       seconds=time.perf_counter() - t, model_name=chain.name)
