"""Requirements: bounds on quantities, and every eigenvalue in a region.

Each study constraint gives one or more *entries* (one per bound), and each entry one or
more *components* for the solver, all in the form ``c >= 0`` scaled by the bound:

* :class:`Bound` -- ``min <= q(x) <= max`` on a scalar quantity: one component per side.
* :class:`RegionConstraint` -- every certified eigenvalue ``s`` in the region (each
  conjugate pair once) satisfies ``zeta(s) >= min_damping_ratio``, ``Re s <=
  max_real_part`` and ``|s| >= min_natural_frequency``. The requirement is on a *set*
  of roots whose members cross, collide and enter or leave the region, so each entry
  hands the solver its ``slots`` worst roots as separate components, ordered by
  violation: where two roots exchange places both are in the linearization, so the
  solver sees the set, not a kink. The reported value is the exact worst over all roots.
  Roots of a near-multiple cluster get the cluster mean's gradient
  (:mod:`flexdyn.optimize.sensitivity`) and are marked in the certificate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Entry", "Bound", "RegionConstraint"]


@dataclass
class Entry:
    """One bound of one requirement at one design (values exact; gradients on demand)."""

    name: str
    value: float
    bound: float
    sense: str                  # "min" (value >= bound) or "max" (value <= bound)
    scale: float
    certificate: dict
    components: np.ndarray      # scaled c >= 0, (slots,)
    grad_fn: object = None      # () -> (slots, n) scaled gradients

    @property
    def violation(self) -> float:
        """``max(0, bound - value)`` for min, ``max(0, value - bound)`` for max (units)."""
        if self.value is None:
            return 0.0
        return max(0.0, (self.bound - self.value) if self.sense == "min"
                   else (self.value - self.bound))

    @property
    def scaled_violation(self) -> float:
        return self.violation / self.scale


def _scale(bound, fallback):
    return abs(bound) if bound != 0 else max(abs(fallback), 1e-300)


@dataclass(frozen=True)
class Bound:
    """``min <= quantity <= max`` (either may be omitted)."""

    quantity: object
    min: float | None = None
    max: float | None = None
    name: str | None = None

    def entries(self, pt, index):
        v, cert = self.quantity.value(pt)
        label = self.name or f"constraints[{index}]: {self.quantity.label}"
        out = []
        for sense, b in (("min", self.min), ("max", self.max)):
            if b is None:
                continue
            sc = _scale(b, v)
            sign = 1.0 if sense == "min" else -1.0
            c = np.array([sign * (v - b) / sc])

            def grad(sign=sign, sc=sc):
                return (sign / sc * self.quantity.gradient(pt))[None, :]
            cert_b = dict(cert)
            gc = getattr(self.quantity, "gradient_certificate", None)
            if gc is not None:
                cert_b["gradient"] = lambda gc=gc: gc(pt)
            out.append(Entry(name=f"{label} {'>=' if sense == 'min' else '<='} {b:g}",
                             value=v, bound=b, sense=sense, scale=sc, certificate=cert_b,
                             components=c, grad_fn=grad))
        return out


_KINDS = (("min_damping_ratio", "damping ratio", "min"),
          ("max_real_part", "real part", "max"),
          ("min_natural_frequency", "natural frequency", "min"))


def _root_values(z):
    a, b = z.real, z.imag
    r = abs(z)
    return {"min_damping_ratio": -a / r if r > 0 else 1.0, "max_real_part": a,
            "min_natural_frequency": r}


def _root_grads(z, dz):
    a, b = z.real, z.imag
    da, db = np.real(dz), np.imag(dz)
    r = abs(z)
    return {"min_damping_ratio": (-b * b * da + a * b * db) / r**3,
            "max_real_part": da, "min_natural_frequency": (a * da + b * db) / r}


@dataclass(frozen=True)
class RegionConstraint:
    """Every certified eigenvalue in ``region`` meets the given bounds."""

    region: tuple
    min_damping_ratio: float | None = None
    max_real_part: float | None = None
    min_natural_frequency: float | None = None
    slots: int = 3
    name: str | None = None

    def entries(self, pt, index):
        ev = pt.eigenvalues(self.region)
        idx = pt.upper_roots(self.region)
        roots = ev.values[idx]
        rtxt = ":".join(f"{v:g}" for v in self.region)
        base = self.name or f"constraints[{index}]: eigenvalues in {rtxt}"
        found = int(ev.values.size)
        edge = self._near_edge(roots)
        out = []
        for key, what, sense in _KINDS:
            b = getattr(self, key)
            if b is None:
                continue
            vals = np.array([_root_values(z)[key] for z in roots])
            sc = _scale(b, 1.0)
            sign = 1.0 if sense == "min" else -1.0
            comp = sign * (vals - b) / sc
            order = np.argsort(comp)[: self.slots]
            if vals.size:
                worst = int(order[0])
                value = float(vals[worst])
                cert = {"method": ev.certificate, "region": list(self.region),
                        "winding_number": int(ev.winding_number), "found": found,
                        "worst_root": [float(roots[worst].real), float(roots[worst].imag)]}
            else:
                worst, value = None, None
                cert = {"method": ev.certificate, "region": list(self.region),
                        "winding_number": int(ev.winding_number), "found": 0,
                        "note": "no eigenvalue in the region: the requirement holds vacuously"}
            if edge:
                cert["roots_near_region_edge"] = edge
            slots = np.ones(self.slots)
            slots[: order.size] = comp[order]
            if order.size:
                slots[order.size:] = comp[order[-1]]

            def grad(order=order, key=key, sign=sign, sc=sc):
                sens = pt.eigenvalue_gradients(self.region)
                G = np.zeros((self.slots, pt.design.n))
                for s_i, j in enumerate(order):
                    G[s_i] = sign / sc * _root_grads(roots[j], sens[j].gradient)[key]
                if order.size:
                    G[order.size:] = G[order.size - 1]
                return G

            def gcert(order=order):
                sens = pt.eigenvalue_gradients(self.region)
                return [{"root": [float(roots[j].real), float(roots[j].imag)],
                         "method": sens[j].method, **sens[j].certificate} for j in order]
            cert["gradient"] = gcert
            out.append(Entry(name=f"{base}: {what} {'>=' if sense == 'min' else '<='} {b:g}",
                             value=value, bound=b, sense=sense, scale=sc, certificate=cert,
                             components=slots if vals.size else np.ones(self.slots),
                             grad_fn=grad))
        return out

    def _near_edge(self, roots):
        """Roots within 2% of the region's size from an edge other than the real axis."""
        x0, x1, y0, y1 = self.region
        wx, wy = x1 - x0, y1 - y0
        near = []
        for z in roots:
            d = min(z.real - x0, x1 - z.real, (y1 - z.imag) * wx / wy)
            if y0 > 0:
                d = min(d, (z.imag - y0) * wx / wy)
            if d < 0.02 * wx:
                near.append([float(z.real), float(z.imag)])
        return near
