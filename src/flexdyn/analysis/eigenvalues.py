"""Certified complex eigenvalues of damped and feedback-controlled chains.

The eigenvalues are the zeros of the entire characteristic function
``F(s) = det K(s) prod det T_uf(s) prod D_Z(s)`` of
:func:`flexdyn.tmm.program.entire_characteristic` (exact dynamic stiffness; the
members' and controllers' poles removed), found in a rectangle of the s-plane by
the argument principle (:func:`flexdyn.roots.complex.roots_in_rectangle`): the
winding number of ``F`` along the boundary equals the number of eigenvalues inside,
each eigenvalue is certified by a sub-rectangle whose winding number is one (or by
a tiny rectangle for a multiple eigenvalue), and the found multiplicities add up to
the boundary's winding number. Unlike a pattern search on ``|d|`` (Book 1976) there
are no false roots, no convergence to the "wrong" root and no missing roots.

Three cases are handled before any contour is drawn:

* an **undamped** chain has its eigenvalues on the imaginary axis, ``s = +-i omega_k``,
  and ``s = 0`` with multiplicity two per rigid-body mode: they come from the certified
  real count (:func:`flexdyn.analysis.frequencies.natural_frequencies`), exactly and with
  multiplicity, instead of from a contour that would run through them;
* a **zero root** of a damped chain (rigid-body modes, integrators) is counted on a small
  square around ``s = 0`` (the count must not change when the square shrinks by 100)
  and divided out, ``F(s) / s^m0``, so the region's search never meets it;
* a region whose boundary passes through (or extremely close to) an eigenvalue is
  enlarged slightly -- by 1e-6 of its size, up to three times -- and the result says so;
  a region holding the Kelvin-Voigt accumulation point ``s = -1/eta`` is refused with
  that reason.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from flexdyn.errors import ConvergenceError, InputError, NumericalError
from flexdyn.roots.complex import roots_in_rectangle, winding_number
from flexdyn.tmm.laplace import Laplace
from flexdyn.tmm.program import entire_characteristic

__all__ = ["eigenvalues", "Eigenvalues", "characteristic_function", "parse_region"]

CERTIFICATE = ("argument principle on the entire characteristic function: the boundary "
               "winding number equals the number of eigenvalues found; each eigenvalue is "
               "isolated in a rectangle of winding number one and refined by the secant method "
               "inside it")
UNDAMPED_CERTIFICATE = ("undamped model: eigenvalues s = +-i omega from the certified "
                        "Wittrick-Williams count (each omega enclosed by certified counts), "
                        "s = 0 with multiplicity two per rigid-body mode")


@dataclass(frozen=True)
class Eigenvalues:
    """Eigenvalues (rad/s, complex) in a region, each certified.

    Attributes
    ----------
    values : ndarray complex
        Ascending by imaginary part, repeated by multiplicity (so ``len(values)`` equals
        ``winding_number`` when the region holds every root it counts).
    multiplicity : ndarray int
        The multiplicity of the eigenvalue each entry belongs to.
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


def parse_region(text, *, what="--region"):
    """``"RE_MIN:RE_MAX:IM_MIN:IM_MAX"`` -> a region tuple of four floats (1/s, rad/s).

    Raises
    ------
    InputError
        naming ``what`` when the text is not four numbers or the rectangle has no area.
    """
    parts = str(text).split(":")
    if len(parts) != 4:
        raise InputError(f"expected RE_MIN:RE_MAX:IM_MIN:IM_MAX, got {text!r}", item=what)
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        raise InputError(f"expected four numbers RE_MIN:RE_MAX:IM_MIN:IM_MAX, got {text!r}",
                         item=what) from None
    if not (vals[0] < vals[1] and vals[2] < vals[3]):
        raise InputError(f"the region {text!r} has no area (need RE_MIN < RE_MAX and "
                         "IM_MIN < IM_MAX)", item=what)
    return vals


def characteristic_function(chain, region):
    """``F(s) -> (phase, log|F|)`` for the chain, with the computational form fixed by
    ``region`` (one form for every point of a contour, so the phase is continuous)."""
    x0, x1, y0, y1 = region
    s2max = max(abs(complex(x, y)) ** 2 for x in (x0, x1) for y in (y0, y1))
    prog = chain.program

    def F(s):
        return prog.entire_characteristic(Laplace.from_s(s), s2max=s2max)
    return F


def _check_region(region):
    try:
        x0, x1, y0, y1 = (float(v) for v in region)
    except (TypeError, ValueError):
        raise InputError(f"the region {region!r} must be four numbers RE_MIN, RE_MAX, IM_MIN, "
                         "IM_MAX", item="--region") from None
    if not (np.isfinite([x0, x1, y0, y1]).all() and x1 > x0 and y1 > y0):
        raise InputError(f"the region {region!r} has no area (need RE_MIN < RE_MAX and "
                         "IM_MIN < IM_MAX)", item="--region")
    return x0, x1, y0, y1


def _undamped(chain, region, t0):
    """Eigenvalues of an undamped chain in a closed region, from the certified count."""
    from flexdyn.analysis.frequencies import natural_frequencies

    x0, x1, y0, y1 = region
    vals, mult, boxes = [], [], []
    total = 0
    if x0 <= 0.0 <= x1:
        top = max(abs(y0), abs(y1))
        f = natural_frequencies(chain, omega_max=top * (1.0 + 1e-12)) if top > 0 else None
        r = chain.rigid_body_modes()
        if r and y0 <= 0.0 <= y1:           # repeated by multiplicity, as everywhere
            vals += [0j] * (2 * r)
            mult += [2 * r] * (2 * r)
            boxes += [(0.0, 0.0, 0.0, 0.0)] * (2 * r)
        if f is not None:
            # f repeats each frequency by its multiplicity: one entry per enclosure
            first = np.ones(f.omega.size, dtype=bool)
            first[1:] = (f.lower[1:] != f.lower[:-1]) | (f.upper[1:] != f.upper[:-1])
            for w, lo, hi, m in zip(f.omega[first], f.lower[first], f.upper[first],
                                    f.multiplicity[first]):
                for sgn in (-1.0, 1.0):
                    if y0 <= sgn * w <= y1:
                        b = (0.0, 0.0, min(sgn * lo, sgn * hi), max(sgn * lo, sgn * hi))
                        vals += [complex(0.0, sgn * w)] * int(m)
                        mult += [int(m)] * int(m)
                        boxes += [b] * int(m)
            evals = f.evaluations
        else:
            evals = 0
        total = len(vals)
    else:
        evals = 0
    order = np.lexsort((np.real(vals), np.imag(vals))) if vals else np.zeros(0, int)
    vals = np.array(vals, dtype=complex)[order]
    mult = np.array(mult, dtype=int)[order]
    boxes = tuple(boxes[i] for i in order)
    return Eigenvalues(values=vals, multiplicity=mult, boxes=boxes, winding_number=total,
                       region=region, evaluations=evals, seconds=time.perf_counter() - t0,
                       model_name=chain.name, certificate=UNDAMPED_CERTIFICATE)


def _kelvin_voigt_points(chain):
    etas = set()
    for op in chain.program.ops:
        for p in getattr(op, "fields", ()):
            if getattr(p.field, "eta", 0.0):
                etas.add(p.field.eta)
        for b in getattr(op, "branches", ()):
            for o in b:
                for p in getattr(o, "fields", ()):
                    if getattr(p.field, "eta", 0.0):
                        etas.add(p.field.eta)
    return sorted(-1.0 / e for e in etas)


def _zero_multiplicity(F, scale):
    """Multiplicity of ``s = 0`` as a zero of ``F`` (winding on squares around 0 that must
    agree when shrunk by 100)."""
    rho = 1e-6 * scale
    for _ in range(4):
        w = winding_number(F, [(-rho, rho, -rho, rho), (-rho / 100, rho / 100, -rho / 100,
                                                         rho / 100)])
        if w[0] >= 0 and w[0] == w[1]:
            return int(w[0])
        rho /= 100.0
    raise NumericalError("the multiplicity of the eigenvalue at s = 0 could not be "
                         "determined", status="zero-root",
                         advice="move the region away from s = 0")


def eigenvalues(chain, *, region) -> Eigenvalues:
    """Every eigenvalue of the chain in ``region = (re_min, re_max, im_min, im_max)``.

    The region is closed: eigenvalues on its boundary count. See the module docstring
    for undamped chains, zero roots and boundaries through eigenvalues.

    Examples
    --------
    >>> from flexdyn.model import Beam, Chain
    >>> beam = Chain([Beam(length=1.0, EI=1.0, mass_per_length=1.0, kelvin_voigt=0.01)],
    ...              left="clamped", right="free")
    >>> ev = eigenvalues(beam, region=(-1.0, 0.0, 1.0, 30.0))
    >>> [complex(round(v.real, 6), round(v.imag, 6)) for v in ev.values]
    [(-0.061812+3.515472j)]
    """
    t0 = time.perf_counter()
    region = _check_region(region)
    if not chain.damped:
        return _undamped(chain, region, t0)
    x0, x1, y0, y1 = region
    for p in _kelvin_voigt_points(chain):
        if x0 <= p <= x1 and y0 <= 0.0 <= y1:
            raise NumericalError(f"the region contains s = {p:.6g}, where the eigenvalues of "
                                 "Kelvin-Voigt damped members accumulate (s = -1/eta)",
                                 status="accumulation-point",
                                 advice=f"keep RE_MIN above {p:.6g}")
    span = max(x1 - x0, y1 - y0)
    scale = max(span, abs(x0), abs(x1), abs(y0), abs(y1))
    F0 = characteristic_function(chain, region)
    m0 = 0
    if x0 <= 0.0 <= x1 and y0 <= 0.0 <= y1:
        m0 = _zero_multiplicity(F0, scale)

    def F(s):
        ph, la = F0(s)
        if not m0:
            return ph, la
        s = np.asarray(s, dtype=complex)
        with np.errstate(all="ignore"):
            ph = ph * np.exp(-1j * m0 * np.angle(s))
            la = la - m0 * np.log(np.abs(s))
        return ph, la

    box, moved = region, 0
    for attempt in range(4):
        try:
            res = roots_in_rectangle(F, box, conjugate_symmetric=True)
            break
        except ConvergenceError as exc:
            if exc.status != "root-on-boundary" or attempt == 3:
                raise
            g = 1e-6 * span * 4.0**attempt
            box = (box[0] - g, box[1] + g, box[2] - g, box[3] + g)
            moved += 1
    vals, mult, boxes = [], [], []
    for r in res.roots:
        for _ in range(r.multiplicity):
            vals.append(r.value)
            mult.append(r.multiplicity)
            boxes.append(r.box)
    for _ in range(m0):
        vals.append(0j)
        mult.append(m0)
        boxes.append((0.0, 0.0, 0.0, 0.0))
    order = np.lexsort((np.real(vals), np.imag(vals))) if vals else np.zeros(0, int)
    cert = CERTIFICATE
    if m0:
        cert += f"; s = 0 (multiplicity {m0}, counted on a small square) divided out"
    if moved:
        cert += (f"; the region was enlarged by {box[1] - region[1]:.3g} on every side "
                 "because its boundary ran through an eigenvalue")
    return Eigenvalues(values=np.array(vals, dtype=complex)[order],
                       multiplicity=np.array(mult, int)[order],
                       boxes=tuple(boxes[i] for i in order),
                       winding_number=res.winding_number + m0, region=box,
                       evaluations=res.evaluations, seconds=time.perf_counter() - t0,
                       model_name=chain.name, certificate=cert)
